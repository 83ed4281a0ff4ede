//! Sequential quadratic programming with an l1 merit function and backtracking line search.
//!
//! Each iteration: evaluate `c(x)`, its exact Jacobian and a positive semi-definite Hessian
//! approximation ([`crate::HessianApproximation`], default: the exact (q, qd) block of the
//! Lagrangian per knot projected on the PSD cone, the bilinear `M(q) qdd` / `J_c^T f` cross terms
//! left out, plus the exact cost Hessian and a `1e-7` diagonal); solve the QP (clarabel, via
//! [`crate::qp`]: the own interior-point method, warm-started from the previous QP's multipliers,
//! or clarabel); globalize on `phi(x) = f(x) + nu |viol(x)|_1`.
//!
//! * **Penalties.** The elastic QP prices slacks at `rho` (raised x10 while the QP keeps a slack;
//!   a slack that survives `max_penalty` for five iterations gives [`SolveStatus::Infeasible`]).
//!   The merit penalty `nu` follows the multipliers (Powell's rule `nu = max(1.5 |y|, (nu +
//!   |y|)/2)`), so it may decrease: with a fixed `nu = rho = 100` the merit was dominated by
//!   second-order violation changes and rejected most full steps.
//! * **Plain QP.** While the previous QP needed no slack, the QP is solved without the elastic
//!   columns (a smaller KKT system); an infeasible or failed plain QP falls back to the elastic one,
//!   which is then used for the next `PLAIN_RETRY_AFTER` (5) iterations (the plain linearization
//!   of the contact rows is often inconsistent at the 1e-6 level, and a failed plain QP costs a
//!   whole extra solve).
//! * **Line search.** Full step, then one second-order correction (the same QP with `c(x + d) -
//!   J d`), both accepted against the largest merit of the last `nonmonotone_memory` iterates
//!   (a watchdog against the Maratos effect), then monotone Armijo backtracking. The acceptance
//!   turns monotone (for good) once the predicted relative decrease falls below
//!   `10 optimality_tol`, after `MONOTONE_AFTER` (40) iterations, or when the violation stalls
//!   near feasibility (at most 1e-3 and not halved over 10 iterations), so the violation
//!   converges: with the watchdog alone the platform jumps hover at 1e-5.
//! * **Termination.** [`SolveStatus::Converged`] when the violation (max norm) is below
//!   `violation_tol` and either the step is below `step_tol` or the cost decrease the QP model
//!   predicts, `-(g^T d + d^T P d / 2)`, is below `optimality_tol (1 + |f|)`.
//!
//! Bounds and linear rows are satisfied by every full QP step. Without convergence, the
//! lowest-cost iterate whose violation is below `violation_tol` is returned (status
//! `MaxIterations`/`Stalled`).

use std::time::Instant;

use crate::error::Result;
use crate::qp::{QpOutcome, QpSolver};
use crate::settings::HessianApproximation;
use crate::transcription::Transcription;
use crate::transcription::eval::Triplets;
use jump_data::{SolveStats, SolveStatus, SolveTiming};

/// After a failed plain QP, the elastic QP is used for this many iterations before the plain
/// one is tried again (a failed plain QP costs a whole extra QP solve).
const PLAIN_RETRY_AFTER: usize = 5;

/// The non-monotone watchdog turns monotone after this many iterations...
const MONOTONE_AFTER: usize = 40;
/// ... or when the violation (max norm, at most [`STALL_BELOW`]) is not below [`STALL_RATIO`]
/// times its value `STALL_WINDOW` iterations earlier.
const STALL_WINDOW: usize = 10;
/// See [`STALL_WINDOW`].
const STALL_RATIO: f64 = 0.5;
/// The stall test applies only near feasibility (violation below this, natural units).
const STALL_BELOW: f64 = 1e-3;

pub(crate) struct SqpResult {
    pub(crate) x: Vec<f64>,
    pub(crate) status: SolveStatus,
    pub(crate) stats: SolveStats,
}

/// Max-norm and 1-norm of the violation of `lo <= c <= up`.
pub(crate) fn violation(c: &[f64], lo: &[f64], up: &[f64]) -> (f64, f64) {
    let mut inf = 0.0f64;
    let mut one = 0.0;
    for ((&ci, &l), &u) in c.iter().zip(lo).zip(up) {
        let v = (l - ci).max(ci - u).max(0.0);
        inf = inf.max(v);
        one += v;
    }
    (inf, one)
}

/// `grad f(x) + J(x)^T y` (the Jacobian in `jac`, evaluated at `x`).
fn lagrangian_gradient(tr: &Transcription, x: &[f64], jac: &Triplets, y: &[f64]) -> Vec<f64> {
    let mut g = tr.cost_gradient(x);
    for ((&r, &c), &v) in jac.rows.iter().zip(&jac.cols).zip(&jac.vals) {
        g[c] += v * y[r];
    }
    g
}

/// Powell-damped BFGS update of `b` with step `s` and gradient change `g` (keeps `b` positive
/// definite; skipped for negligible steps).
fn damped_bfgs_update(
    b: &mut nalgebra::DMatrix<f64>,
    s: &nalgebra::DVector<f64>,
    g: &nalgebra::DVector<f64>,
) {
    let bs = &*b * s;
    let sbs = s.dot(&bs);
    if sbs <= 1e-16 * (1.0 + s.norm_squared()) {
        return;
    }
    let sg = s.dot(g);
    let theta = if sg >= 0.2 * sbs {
        1.0
    } else {
        0.8 * sbs / (sbs - sg)
    };
    let r = g * theta + &bs * (1.0 - theta);
    let sr = s.dot(&r);
    if sr <= 0.0 {
        return;
    }
    *b += &r * r.transpose() / sr - &bs * bs.transpose() / sbs;
}

/// `d^T P d` for the upper triangle of `P` given as (rows, cols, values).
fn quad_form(rows: &[usize], cols: &[usize], vals: &[f64], d: &[f64]) -> f64 {
    rows.iter()
        .zip(cols)
        .zip(vals)
        .map(|((&i, &j), &v)| {
            if i == j {
                v * d[i] * d[i]
            } else {
                2.0 * v * d[i] * d[j]
            }
        })
        .sum()
}

pub(crate) fn run(
    tr: &Transcription,
    x0: Vec<f64>,
    progress: &mut dyn FnMut(usize, f64, f64),
) -> Result<SqpResult> {
    let start = Instant::now();
    let s = &tr.settings.sqp;
    let mut x = x0;
    tr.clamp_to_bounds(&mut x);
    let mut timing = SolveTiming::default();
    let mut jac = Triplets::default();
    let t = Instant::now();
    let mut c = tr.constraints(&x, Some(&mut jac));
    timing.jacobian_s += t.elapsed().as_secs_f64();
    let (hr, hc) = tr.hessian_pattern();
    let elastic = tr.nonlinear_rows();
    let backend = tr.settings.qp.backend;
    let mut qp = QpSolver::new(
        tr.n, &elastic, &tr.c_lo, &tr.c_up, &tr.x_lo, &tr.x_up, &jac.rows, &jac.cols, &hr, &hc,
        backend,
    )?;
    // the same QP without elastic slacks (a third smaller KKT system), used while the
    // linearizations stay consistent; an infeasible or failed plain QP falls back to the elastic
    let mut plain = QpSolver::new(
        tr.n,
        &vec![false; tr.m()],
        &tr.c_lo,
        &tr.c_up,
        &tr.x_lo,
        &tr.x_up,
        &jac.rows,
        &jac.cols,
        &hr,
        &hc,
        backend,
    )?;
    let mut use_plain = false;
    let mut plain_blocked = 0usize;
    let mut y = vec![0.0; tr.m()];
    let mut rho = s.initial_penalty;
    let mut nu: Option<f64> = None;
    let mut recent: Vec<(f64, f64)> = Vec::new();
    let mut monotone = false;
    let mut viol_history: Vec<f64> = Vec::new();
    let mut bfgs: Option<Vec<nalgebra::DMatrix<f64>>> = None;
    let mut stuck = 0usize;
    // adaptive proximal regularization (Levenberg-Marquardt style): grows when the line search
    // has to cut the step, shrinks after full steps
    let mut reg = s.hessian_regularization;
    // best point with violation below tolerance (lowest cost), returned if the iteration ends
    // without convergence at a worse point
    let mut best: Option<(f64, Vec<f64>)> = None;
    let mut qp_iterations = 0u64;
    let mut status = SolveStatus::MaxIterations;
    let mut iterations = 0;
    for it in 0..s.max_iterations {
        iterations = it + 1;
        let f = tr.cost(&x);
        let g = tr.cost_gradient(&x);
        let (viol_inf, viol_one) = violation(&c, &tr.c_lo, &tr.c_up);
        progress(it, f, viol_inf);
        if viol_inf <= s.violation_tol && best.as_ref().is_none_or(|(bf, _)| f < *bf) {
            best = Some((f, x.clone()));
        }

        let t = Instant::now();
        let h = if s.hessian == HessianApproximation::PartitionedBfgs {
            if bfgs.is_none() && it > 0 {
                bfgs = Some(tr.hessian_blocks(&x, &y, 0.0, HessianApproximation::ProjectedStates));
            }
            match bfgs.as_ref() {
                Some(b) => {
                    let mut v = tr.values_from_blocks(b);
                    for (i, (&r, &cc)) in hr.iter().zip(&hc).enumerate() {
                        if r == cc {
                            v[i] += reg;
                        }
                    }
                    v
                }
                None => tr.hessian_values(&x, &y, reg, HessianApproximation::ProjectedStates),
            }
        } else {
            tr.hessian_values(&x, &y, reg, s.hessian)
        };
        timing.hessian_s += t.elapsed().as_secs_f64();
        let t = Instant::now();
        let mut solved = if use_plain {
            plain.solve(&x, &c, &jac.vals, &h, &g, rho)?
        } else {
            QpOutcome::Failed("not tried".into())
        };
        let plain_step = matches!(solved, QpOutcome::Solved(_));
        if use_plain && !plain_step {
            // an inconsistent (or failed) plain QP: stay with the elastic one for a while
            plain_blocked = PLAIN_RETRY_AFTER;
        }
        if !plain_step {
            solved = qp.solve(&x, &c, &jac.vals, &h, &g, rho)?;
        }
        timing.qp_s += t.elapsed().as_secs_f64();
        let step = match solved {
            QpOutcome::Solved(step) => step,
            QpOutcome::Infeasible => {
                tracing::debug!(it, viol_inf, "QP linearization infeasible");
                status = SolveStatus::Infeasible;
                break;
            }
            QpOutcome::Failed(st) => {
                tracing::debug!(it, ?st, "QP solver failed");
                status = SolveStatus::Stalled;
                break;
            }
        };
        qp_iterations += u64::from(step.iterations);
        let d = &step.d;
        let xnorm = x.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let dnorm = d.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        // decrease of the cost the QP model predicts: -(g^T d + 1/2 d^T P d)
        let gd: f64 = g.iter().zip(d).map(|(a, b)| a * b).sum();
        let dpd = quad_form(&hr, &hc, &h, d);
        let model_decrease = -(gd + 0.5 * dpd);
        if viol_inf <= s.violation_tol
            && (dnorm <= s.step_tol * (1.0 + xnorm)
                || model_decrease.abs() <= s.optimality_tol * (1.0 + f.abs()))
        {
            status = SolveStatus::Converged;
            break;
        }
        // the linearization keeps a violation: the goal may be out of reach
        if step.slack_inf > s.violation_tol && step.slack_inf > 0.5 * viol_inf {
            if rho >= s.max_penalty {
                stuck += 1;
                if stuck >= 5 {
                    status = SolveStatus::Infeasible;
                    break;
                }
            }
        } else {
            stuck = 0;
        }
        // merit penalty: just above the multipliers (Powell's rule, may decrease), so the
        // line search is not dominated by second-order violation changes (the Maratos effect);
        // capped by the elastic price rho, which bounds the QP multipliers anyway
        let ymax = step.y.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let nu_v = match nu {
            None => 1.5 * ymax,
            Some(prev) => (1.5 * ymax).max(0.5 * (prev + ymax)),
        }
        .clamp(1e-6, s.max_penalty);
        nu = Some(nu_v);
        if plain_step {
            // the plain QP's multipliers are not capped by the elastic price: keep it above them
            rho = rho.max(2.0 * ymax).min(s.max_penalty);
        }
        let merit = |f: f64, v1: f64| f + nu_v * v1;
        let phi0 = merit(f, viol_one);
        // non-monotone reference for full (and corrected) steps: the largest merit of the last
        // `nonmonotone_memory` iterates, evaluated with the current penalty (a watchdog against
        // the Maratos effect; backtracking stays monotone)
        if model_decrease.abs() <= 10.0 * s.optimality_tol * (1.0 + f.abs()) {
            monotone = true;
        }
        // ... or after MONOTONE_AFTER iterations, or when the violation stalls: the watchdog
        // lets the violation hover at 1e-5 on the platform jumps, a monotone search
        // converges them
        viol_history.push(viol_inf);
        if !monotone
            && (it >= MONOTONE_AFTER
                || (it >= STALL_WINDOW
                    && viol_inf > s.violation_tol
                    && viol_inf <= STALL_BELOW
                    && viol_inf > STALL_RATIO * viol_history[it - STALL_WINDOW]))
        {
            tracing::debug!(it, viol_inf, "line search turns monotone");
            monotone = true;
        }
        recent.push((f, viol_one));
        let memory = if monotone {
            1
        } else {
            s.nonmonotone_memory.max(1)
        };
        while recent.len() > memory {
            recent.remove(0);
        }
        let phi_ref = recent
            .iter()
            .map(|&(fr, vr)| merit(fr, vr))
            .fold(phi0, f64::max);
        let dphi = gd - nu_v * (viol_one - step.slack_l1);
        // full step, then second-order correction, then backtracking
        let trial = |alpha: f64, dir: &[f64]| -> Vec<f64> {
            let mut xt: Vec<f64> = x.iter().zip(dir).map(|(a, b)| a + alpha * b).collect();
            tr.clamp_to_bounds(&mut xt);
            xt
        };
        let eval_merit = |xt: &[f64]| -> (f64, Vec<f64>) {
            let ct = tr.constraints(xt, None);
            let (_, v1) = violation(&ct, &tr.c_lo, &tr.c_up);
            tracing::trace!(
                df = tr.cost(xt) - f,
                dviol = nu_v * (v1 - viol_one),
                "merit trial"
            );
            (merit(tr.cost(xt), v1), ct)
        };
        let t_ls = Instant::now();
        let mut accepted: Option<Vec<f64>> = None;
        let mut full_step = false;
        let xt = trial(1.0, d);
        let (phit, ct) = eval_merit(&xt);
        if phit <= phi_ref + s.armijo * dphi.min(0.0) {
            accepted = Some(xt);
            full_step = true;
        } else {
            // second-order correction: same QP with c(x + d) - J d as the constraint values
            let mut jd = vec![0.0; tr.m()];
            for ((&r, &col), &v) in jac.rows.iter().zip(&jac.cols).zip(&jac.vals) {
                jd[r] += v * d[col];
            }
            let c_soc: Vec<f64> = ct.iter().zip(&jd).map(|(a, b)| a - b).collect();
            let t = Instant::now();
            let solver = if plain_step { &mut plain } else { &mut qp };
            let soc_out = solver.solve(&x, &c_soc, &jac.vals, &h, &g, rho)?;
            timing.qp_s += t.elapsed().as_secs_f64();
            if let QpOutcome::Solved(soc) = soc_out {
                qp_iterations += u64::from(soc.iterations);
                let xs = trial(1.0, &soc.d);
                let (phis, _) = eval_merit(&xs);
                tracing::trace!(it, phi0, phit, phis, dphi, "second-order correction");
                if phis <= phi_ref + s.armijo * dphi.min(0.0) {
                    accepted = Some(xs);
                    full_step = true;
                }
            }
            if accepted.is_none() {
                let mut alpha = 0.5;
                while alpha >= s.min_step {
                    let xt = trial(alpha, d);
                    let (phit, _) = eval_merit(&xt);
                    if phit <= phi0 + s.armijo * alpha * dphi.min(0.0) {
                        accepted = Some(xt);
                        break;
                    }
                    alpha *= 0.5;
                }
            }
        }
        timing.line_search_s += t_ls.elapsed().as_secs_f64();
        if let Some(xa) = accepted.as_ref() {
            let moved = xa
                .iter()
                .zip(&x)
                .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
            tracing::debug!(
                it,
                f,
                viol_inf,
                dnorm,
                alpha = moved / dnorm.max(1e-300),
                rho,
                nu = nu_v,
                slack = step.slack_inf,
                model_decrease,
                monotone,
                qp_its = step.iterations,
                t = start.elapsed().as_secs_f64(),
                "sqp step"
            );
        }
        let Some(xn) = accepted else {
            tracing::debug!(it, viol_inf, "line search failed");
            status = SolveStatus::Stalled;
            break;
        };
        if step.slack_inf > s.violation_tol && step.slack_inf > 0.1 * viol_inf {
            rho = (rho * 10.0).min(s.max_penalty);
        }
        plain_blocked = plain_blocked.saturating_sub(1);
        use_plain = s.plain_qp && step.slack_inf <= s.violation_tol && plain_blocked == 0;
        reg = if full_step {
            (reg / 4.0).max(s.min_regularization)
        } else {
            (reg * 10.0).min(1e3)
        };
        let x_old = std::mem::replace(&mut x, xn);
        y = step.y;
        let t = Instant::now();
        // Lagrangian gradient at the old point with the new multipliers (old Jacobian)
        let lag_old = bfgs
            .as_ref()
            .map(|_| lagrangian_gradient(tr, &x_old, &jac, &y));
        c = tr.constraints(&x, Some(&mut jac));
        timing.jacobian_s += t.elapsed().as_secs_f64();
        if let (Some(b), Some(l0)) = (bfgs.as_mut(), lag_old) {
            let t = Instant::now();
            let l1 = lagrangian_gradient(tr, &x, &jac, &y);
            for (k, kn) in tr.knots.iter().enumerate() {
                let r = kn.off..kn.off + kn.len();
                let sv =
                    nalgebra::DVector::from_iterator(kn.len(), r.clone().map(|i| x[i] - x_old[i]));
                let gv = nalgebra::DVector::from_iterator(kn.len(), r.map(|i| l1[i] - l0[i]));
                damped_bfgs_update(&mut b[k], &sv, &gv);
            }
            timing.hessian_s += t.elapsed().as_secs_f64();
        }
    }
    let (mut viol_inf, _) = violation(&tr.constraints(&x, None), &tr.c_lo, &tr.c_up);
    if status != SolveStatus::Converged
        && status != SolveStatus::Infeasible
        && let Some((bf, bx)) = best
        && (viol_inf > s.violation_tol || bf < tr.cost(&x))
    {
        x = bx;
        viol_inf = violation(&tr.constraints(&x, None), &tr.c_lo, &tr.c_up).0;
    }
    let stats = SolveStats {
        iterations,
        qp_iterations,
        violation_inf: viol_inf,
        cost: tr.cost(&x),
        solve_time_s: start.elapsed().as_secs_f64(),
        timing,
    };
    Ok(SqpResult { x, status, stats })
}
