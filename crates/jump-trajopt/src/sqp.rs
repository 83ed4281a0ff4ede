//! Sequential quadratic programming with an l1 merit function and backtracking line search.
//!
//! Each iteration: evaluate `c(x)`, its exact Jacobian and the convexified Lagrangian Hessian at
//! the current multipliers; solve the QP (clarabel, via [`crate::qp`]); raise the penalty so that
//! `rho >= 1.1 max|y|`; backtrack on `phi(x) = f(x) + rho |viol(x)|_1` with an Armijo test. If the
//! full step is rejected, one second-order correction (the same QP with the constraint values at
//! the trial point) is tried before backtracking, to avoid the Maratos effect.
//! Bounds and linear rows are satisfied by every QP step, so they stay satisfied.
//! The nonlinear rows are elastic in the QP (l1 slacks priced at `rho`), so every QP is feasible;
//! `rho` grows x10 while the QP keeps a slack, and a slack that survives `max_penalty` for five
//! iterations gives [`SolveStatus::Infeasible`]. Without convergence, the lowest-cost iterate whose
//! violation is below `violation_tol` is returned (status `MaxIterations`/`Stalled`).

use std::time::Instant;

use crate::error::Result;
use crate::qp::{QpOutcome, QpSolver};
use crate::transcription::Transcription;
use crate::transcription::eval::Triplets;

/// Why the solver stopped.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
#[non_exhaustive]
pub enum SolveStatus {
    /// Constraint violation below `violation_tol` and step below `step_tol`.
    Converged,
    /// The iteration limit was reached first.
    MaxIterations,
    /// A linearization was infeasible and the violation could not be reduced: the goal is most
    /// likely not reachable with these limits.
    Infeasible,
    /// The line search found no acceptable step (or the QP solver failed numerically).
    Stalled,
}

/// Per-solve statistics.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SolveStats {
    /// SQP iterations performed.
    pub iterations: usize,
    /// Interior-point iterations of all QPs.
    pub qp_iterations: u64,
    /// Max-norm (infinity norm) of the constraint violation at the returned point, in the rows'
    /// natural units (N and N m for dynamics rows, m/s for contact, m for clearance, V, W, rad,
    /// rad/s for the integration rows).
    pub violation_inf: f64,
    /// Cost at the returned point.
    pub cost: f64,
    /// Wall-clock time of the solve, s.
    pub solve_time_s: f64,
}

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

pub(crate) fn run(
    tr: &Transcription,
    x0: Vec<f64>,
    progress: &mut dyn FnMut(usize, f64, f64),
) -> Result<SqpResult> {
    let start = Instant::now();
    let s = &tr.settings.sqp;
    let mut x = x0;
    tr.clamp_to_bounds(&mut x);
    let mut jac = Triplets::default();
    let mut c = tr.constraints(&x, Some(&mut jac));
    let (hr, hc) = tr.hessian_pattern();
    let elastic = tr.nonlinear_rows();
    let mut qp = QpSolver::new(
        tr.n, &elastic, &tr.c_lo, &tr.c_up, &tr.x_lo, &tr.x_up, &jac.rows, &jac.cols, &hr, &hc,
    )?;
    let mut y = vec![0.0; tr.m()];
    let mut rho = s.initial_penalty;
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

        let h = tr.hessian_values(&x, &y, reg);
        let step = match qp.solve(&x, &c, &jac.vals, &h, &g, rho)? {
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
        if viol_inf <= s.violation_tol && dnorm <= s.step_tol * (1.0 + xnorm) {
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
        let merit = |f: f64, v1: f64| f + rho * v1;
        let phi0 = merit(f, viol_one);
        let gd: f64 = g.iter().zip(d).map(|(a, b)| a * b).sum();
        let dphi = gd - rho * (viol_one - step.slack_l1);
        // full step, then second-order correction, then backtracking
        let trial = |alpha: f64, dir: &[f64]| -> Vec<f64> {
            let mut xt: Vec<f64> = x.iter().zip(dir).map(|(a, b)| a + alpha * b).collect();
            tr.clamp_to_bounds(&mut xt);
            xt
        };
        let eval_merit = |xt: &[f64]| -> (f64, Vec<f64>) {
            let ct = tr.constraints(xt, None);
            let (_, v1) = violation(&ct, &tr.c_lo, &tr.c_up);
            (merit(tr.cost(xt), v1), ct)
        };
        let mut accepted: Option<Vec<f64>> = None;
        let mut full_step = false;
        let xt = trial(1.0, d);
        let (phit, ct) = eval_merit(&xt);
        if phit <= phi0 + s.armijo * dphi.min(0.0) {
            accepted = Some(xt);
            full_step = true;
        } else {
            // second-order correction: same QP with c(x + d) - J d as the constraint values
            let mut jd = vec![0.0; tr.m()];
            for ((&r, &col), &v) in jac.rows.iter().zip(&jac.cols).zip(&jac.vals) {
                jd[r] += v * d[col];
            }
            let c_soc: Vec<f64> = ct.iter().zip(&jd).map(|(a, b)| a - b).collect();
            if let QpOutcome::Solved(soc) = qp.solve(&x, &c_soc, &jac.vals, &h, &g, rho)? {
                qp_iterations += u64::from(soc.iterations);
                let xs = trial(1.0, &soc.d);
                let (phis, _) = eval_merit(&xs);
                if phis <= phi0 + s.armijo * dphi.min(0.0) {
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
                slack = step.slack_inf,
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
        reg = if full_step {
            (reg / 4.0).max(s.min_regularization)
        } else {
            (reg * 10.0).min(1e3)
        };
        x = xn;
        y = step.y;
        c = tr.constraints(&x, Some(&mut jac));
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
    };
    Ok(SqpResult { x, status, stats })
}
