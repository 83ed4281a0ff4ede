//! Fitting effect parameters to the fit windows: a grid scan over each new parameter's bounds
//! (robust to the non-smooth effects: friction, limits, slip) refined by golden-section search
//! in the neighbouring grid cells, then bounded Levenberg-Marquardt
//! with forward-difference Jacobians on all parameters (log-scaled ones in log space), and a
//! cluster-robust (sandwich, one cluster per window) covariance for the confidence intervals.
//! [`noise_std_errors`] gives a second, noise-propagated covariance (the meat from simulated
//! sensor-noise realizations) that stays honest when the evidence sits in a few windows.

use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};
use sim_mujoco::SceneSettings;

use crate::compare::{NUM_CHANNELS, Prepared, WindowResidual, total_cost};
use crate::effects::{EffectKind, Effects};
use crate::error::Result;

/// Tunables of the fit.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct FitSettings {
    /// Grid points scanned over a new parameter's bounds.
    pub grid_points: usize,
    /// Golden-section iterations refining each grid-scanned parameter.
    pub golden_iterations: usize,
    /// Levenberg-Marquardt iterations at most.
    pub max_iterations: usize,
    /// Stop when an accepted step lowers the cost by less than this fraction.
    pub rel_tolerance: f64,
    /// Per greedy round, only this many candidates (the best by fit cost after the grid scan)
    /// get the golden section; 0 = all.
    pub golden_top: usize,
    /// Per greedy round, only this many candidates (the best by fit cost after the grid scan
    /// and golden section) are refined by Levenberg-Marquardt; 0 = all.
    pub refine_top: usize,
}

impl Default for FitSettings {
    fn default() -> Self {
        Self {
            grid_points: 7,
            golden_iterations: 9,
            max_iterations: 4,
            rel_tolerance: 1.0e-3,
            golden_top: 5,
            refine_top: 3,
        }
    }
}

/// A fitted set of parameters.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Fit {
    /// The effects fitted, in parameter order.
    pub kinds: Vec<EffectKind>,
    /// Fitted values (the effects' units).
    pub values: Vec<f64>,
    /// Standard errors (cluster-robust; `NaN` if the curvature is singular).
    pub std_errors: Vec<f64>,
    /// Cost on the fit windows at the values.
    pub fit_cost: f64,
    /// Number of model evaluations (each simulates every fit window).
    pub evaluations: usize,
}

impl Fit {
    /// 95 % confidence interval of parameter `i`, clipped to its bounds.
    pub fn ci95(&self, i: usize) -> [f64; 2] {
        let [lo, hi] = self.kinds[i].info().bounds;
        let h = 1.96 * self.std_errors[i];
        if !h.is_finite() {
            return [lo, hi];
        }
        [(self.values[i] - h).max(lo), (self.values[i] + h).min(hi)]
    }

    /// The effects of this fit on top of `base`.
    pub fn effects(&self, base: &Effects) -> Effects {
        apply(base, &self.kinds, &self.values)
    }
}

fn apply(base: &Effects, kinds: &[EffectKind], values: &[f64]) -> Effects {
    let mut e = base.clone();
    for (k, v) in kinds.iter().zip(values) {
        e.set(*k, *v);
    }
    e
}

/// Internal coordinates: log for log-scaled parameters.
fn to_u(k: EffectKind, v: f64) -> f64 {
    if k.info().log_scale { v.ln() } else { v }
}
fn from_u(k: EffectKind, u: f64) -> f64 {
    let [lo, hi] = k.info().bounds;
    let v = if k.info().log_scale { u.exp() } else { u };
    v.clamp(lo, hi)
}
fn u_bounds(k: EffectKind) -> [f64; 2] {
    let [lo, hi] = k.info().bounds;
    [to_u(k, lo), to_u(k, hi)]
}

struct Problem<'a> {
    prep: &'a Prepared,
    scene: &'a SceneSettings,
    base: &'a Effects,
    kinds: &'a [EffectKind],
    fit_windows: Vec<usize>,
    evaluations: usize,
}

impl Problem<'_> {
    fn eval(&mut self, u: &[f64]) -> Result<Vec<WindowResidual>> {
        self.evaluations += 1;
        let values: Vec<f64> = self
            .kinds
            .iter()
            .zip(u)
            .map(|(&k, &x)| from_u(k, x))
            .collect();
        let plant = self
            .prep
            .plant(self.scene, &apply(self.base, self.kinds, &values))?;
        self.prep.simulate(&plant, &self.fit_windows)
    }
}

fn flatten(rs: &[WindowResidual]) -> DVector<f64> {
    DVector::from_iterator(
        rs.iter().map(|w| w.samples.len() * NUM_CHANNELS).sum(),
        rs.iter()
            .flat_map(|w| w.samples.iter().flat_map(|s| s.iter().copied())),
    )
}

/// Fits `kinds` (on top of `base`) to the fit windows of `prep`. `start` gives initial values
/// for the first parameters (e.g. an effect already identified); the others are grid-scanned.
///
/// # Errors
/// Simulator errors building a scene.
pub fn fit(
    prep: &Prepared,
    scene: &SceneSettings,
    base: &Effects,
    kinds: &[EffectKind],
    start: &[f64],
    settings: &FitSettings,
) -> Result<Fit> {
    let mut pb = Problem {
        prep,
        scene,
        base,
        kinds,
        fit_windows: prep.window_indices(false),
        evaluations: 0,
    };
    let p = kinds.len();
    let mut u: Vec<f64> = kinds
        .iter()
        .enumerate()
        .map(|(i, &k)| {
            start.get(i).map(|&v| to_u(k, v)).unwrap_or_else(|| {
                let [a, b] = u_bounds(k);
                0.5 * (a + b)
            })
        })
        .collect();
    // Grid scan of each parameter without a start value, the others held.
    let mut best_rs = None;
    for i in start.len().min(p)..p {
        let [a, b] = u_bounds(kinds[i]);
        let n = settings.grid_points.max(2);
        let mut best = (f64::INFINITY, u[i]);
        for g in 0..n {
            let x = a + (b - a) * (g as f64 + 0.5) / n as f64;
            let mut trial = u.clone();
            trial[i] = x;
            let rs = pb.eval(&trial)?;
            let c = total_cost(&rs);
            if c < best.0 {
                best = (c, x);
                best_rs = Some(rs);
            }
        }
        u[i] = best.1;
        if settings.golden_iterations == 0 {
            continue;
        }
        // Golden-section refinement inside the neighbouring grid cells.
        let cell = (b - a) / n as f64;
        let (mut lo, mut hi) = ((best.1 - cell).max(a), (best.1 + cell).min(b));
        let phi = 0.5 * (5.0_f64.sqrt() - 1.0);
        let mut x1 = hi - phi * (hi - lo);
        let mut x2 = lo + phi * (hi - lo);
        let eval_at = |x: f64, pb: &mut Problem<'_>| -> Result<(f64, Vec<WindowResidual>)> {
            let mut trial = u.clone();
            trial[i] = x;
            let rs = pb.eval(&trial)?;
            Ok((total_cost(&rs), rs))
        };
        let (mut f1, mut r1) = eval_at(x1, &mut pb)?;
        let (mut f2, mut r2) = eval_at(x2, &mut pb)?;
        for _ in 0..settings.golden_iterations {
            if f1 < f2 {
                hi = x2;
                (x2, f2, r2) = (x1, f1, r1);
                x1 = hi - phi * (hi - lo);
                (f1, r1) = eval_at(x1, &mut pb)?;
            } else {
                lo = x1;
                (x1, f1, r1) = (x2, f2, r2);
                x2 = lo + phi * (hi - lo);
                (f2, r2) = eval_at(x2, &mut pb)?;
            }
        }
        for (x, f, r) in [(x1, f1, r1), (x2, f2, r2)] {
            if f < best.0 {
                best = (f, x);
                best_rs = Some(r);
            }
        }
        u[i] = best.1;
    }
    let mut rs = match best_rs {
        Some(rs) => rs,
        None => pb.eval(&u)?,
    };
    let mut r = flatten(&rs);
    let mut cost = r.norm_squared();
    let mut lambda = 1.0e-2;
    let mut jac = DMatrix::zeros(r.len(), p);
    let mut have_jac = false;
    for _ in 0..settings.max_iterations {
        jac = jacobian(&mut pb, &u, &r)?;
        have_jac = true;
        let jtj = jac.transpose() * &jac;
        let jtr = jac.transpose() * &r;
        let mut improved = false;
        for _ in 0..4 {
            let mut a = jtj.clone();
            for d in 0..p {
                a[(d, d)] += lambda * jtj[(d, d)].max(1e-12);
            }
            let Some(delta) = a.lu().solve(&(-&jtr)) else {
                lambda *= 10.0;
                continue;
            };
            let trial: Vec<f64> = (0..p)
                .map(|i| {
                    let [lo, hi] = u_bounds(kinds[i]);
                    (u[i] + delta[i]).clamp(lo, hi)
                })
                .collect();
            let trs = pb.eval(&trial)?;
            let tr = flatten(&trs);
            let tc = tr.norm_squared();
            if tc < cost {
                let rel = (cost - tc) / cost.max(1e-300);
                u = trial;
                rs = trs;
                r = tr;
                cost = tc;
                lambda = (lambda / 3.0).max(1e-6);
                improved = rel > settings.rel_tolerance;
                break;
            }
            lambda *= 4.0;
        }
        if !improved {
            break;
        }
    }
    // Cluster-robust covariance in u, mapped to the parameter units.
    let mut std_errors = vec![f64::NAN; p];
    if have_jac {
        let jtj = jac.transpose() * &jac;
        if let Some(inv) = jtj.clone().try_inverse() {
            let mut meat = DMatrix::zeros(p, p);
            let mut row = 0;
            for w in &rs {
                let n = w.samples.len() * NUM_CHANNELS;
                let jw = jac.rows(row, n);
                let rw = r.rows(row, n);
                let g = jw.transpose() * rw;
                meat += &g * g.transpose();
                row += n;
            }
            let cov = &inv * meat * &inv;
            for i in 0..p {
                let v = from_u(kinds[i], u[i]);
                let dv_du = if kinds[i].info().log_scale { v } else { 1.0 };
                std_errors[i] = cov[(i, i)].max(0.0).sqrt() * dv_du;
            }
        }
    }
    Ok(Fit {
        kinds: kinds.to_vec(),
        values: kinds.iter().zip(&u).map(|(&k, &x)| from_u(k, x)).collect(),
        std_errors,
        fit_cost: cost,
        evaluations: pb.evaluations,
    })
}

/// Golden-section refinement of the **last** parameter of `fit` that is not a companion (the
/// payload's mass, not its position; the others held) inside the
/// grid cells next to its value (the grid of `settings.grid_points` over its bounds), as
/// [`fit`] does after its grid scan; for a fit made with `golden_iterations = 0`. Keeps the
/// old value if nothing better is found.
///
/// # Errors
/// Simulator errors building a scene.
pub fn golden_refine(
    prep: &Prepared,
    scene: &SceneSettings,
    base: &Effects,
    fit: &Fit,
    settings: &FitSettings,
) -> Result<Fit> {
    let kinds = &fit.kinds;
    // The candidate's own parameter: the last one that is not a companion (the payload's mass,
    // not its position).
    let Some(i) = kinds.iter().rposition(|k| !k.is_companion()) else {
        return Ok(fit.clone());
    };
    let mut pb = Problem {
        prep,
        scene,
        base,
        kinds,
        fit_windows: prep.window_indices(false),
        evaluations: 0,
    };
    let u: Vec<f64> = kinds
        .iter()
        .zip(&fit.values)
        .map(|(&k, &v)| to_u(k, v))
        .collect();
    let [a, b] = u_bounds(kinds[i]);
    let cell = (b - a) / settings.grid_points.max(2) as f64;
    let (mut lo, mut hi) = ((u[i] - cell).max(a), (u[i] + cell).min(b));
    let phi = 0.5 * (5.0_f64.sqrt() - 1.0);
    let mut eval_at = |x: f64| -> Result<f64> {
        let mut trial = u.clone();
        trial[i] = x;
        Ok(total_cost(&pb.eval(&trial)?))
    };
    let mut best = (fit.fit_cost, u[i]);
    let mut x1 = hi - phi * (hi - lo);
    let mut x2 = lo + phi * (hi - lo);
    let mut f1 = eval_at(x1)?;
    let mut f2 = eval_at(x2)?;
    for _ in 0..settings.golden_iterations {
        if f1 < f2 {
            hi = x2;
            (x2, f2) = (x1, f1);
            x1 = hi - phi * (hi - lo);
            f1 = eval_at(x1)?;
        } else {
            lo = x1;
            (x1, f1) = (x2, f2);
            x2 = lo + phi * (hi - lo);
            f2 = eval_at(x2)?;
        }
    }
    for (x, f) in [(x1, f1), (x2, f2)] {
        if f < best.0 {
            best = (f, x);
        }
    }
    let mut out = fit.clone();
    out.values[i] = from_u(kinds[i], best.1);
    out.fit_cost = best.0;
    out.evaluations = pb.evaluations;
    Ok(out)
}

/// Forward-difference Jacobian of the flattened residual at `u` (stepping inward at a bound);
/// `r` is the residual at `u`. A column whose perturbed run has a different length (an
/// instability) stays zero.
fn jacobian(pb: &mut Problem<'_>, u: &[f64], r: &DVector<f64>) -> Result<DMatrix<f64>> {
    let p = u.len();
    let mut jac = DMatrix::zeros(r.len(), p);
    for i in 0..p {
        let [a, b] = u_bounds(pb.kinds[i]);
        let h0 = 0.003 * (b - a);
        let h = if u[i] + h0 <= b { h0 } else { -h0 };
        let mut t = u.to_vec();
        t[i] += h;
        let ri = flatten(&pb.eval(&t)?);
        if ri.len() != r.len() {
            continue;
        }
        jac.set_column(i, &((ri - r) / h));
    }
    Ok(jac)
}

/// Noise-propagated standard errors of `fit` (parameter units) and the model evaluations they
/// took: `(J'J)^-1 M (J'J)^-1` with `J` the Jacobian on the fit windows at the fitted values and
/// `M = sum over windows of E[g g']`, `g = J_w' e_w` the window's score for a noise-only residual
/// `e_w` (start state and measurements perturbed by the estimated sensor noise, as for the noise
/// floor; `realizations` of them, windows independent). Unlike the cluster-robust covariance
/// this does not collapse when one or two windows hold all the evidence (their scores cancel at
/// the optimum), and it keeps the residual's autocorrelation inside a window. `NaN` where the
/// curvature is singular.
///
/// # Errors
/// Simulator errors building a scene.
pub fn noise_std_errors(
    prep: &Prepared,
    scene: &SceneSettings,
    base: &Effects,
    fit: &Fit,
    realizations: usize,
    seed: u64,
) -> Result<(Vec<f64>, usize)> {
    let kinds = &fit.kinds;
    let p = kinds.len();
    let mut pb = Problem {
        prep,
        scene,
        base,
        kinds,
        fit_windows: prep.window_indices(false),
        evaluations: 0,
    };
    let u: Vec<f64> = kinds
        .iter()
        .zip(&fit.values)
        .map(|(&k, &v)| to_u(k, v))
        .collect();
    let rs = pb.eval(&u)?;
    let r = flatten(&rs);
    let jac = jacobian(&mut pb, &u, &r)?;
    let mut evaluations = pb.evaluations;
    let mut std_errors = vec![f64::NAN; p];
    let Some(inv) = (jac.transpose() * &jac).try_inverse() else {
        return Ok((std_errors, evaluations));
    };
    let plant = prep.plant(scene, &fit.effects(base))?;
    let n = realizations.max(2);
    let mut meat = DMatrix::zeros(p, p);
    let mut offsets = Vec::with_capacity(rs.len());
    let mut row = 0;
    for w in &rs {
        offsets.push((row, w.samples.len()));
        row += w.samples.len() * NUM_CHANNELS;
    }
    for k in 0..n {
        let runs = prep.noise_residuals(
            &plant,
            seed.wrapping_add(2_000_003 * k as u64),
            &pb.fit_windows,
        )?;
        evaluations += 2;
        for (run, &(row, len)) in runs.iter().zip(&offsets) {
            if run.len() != len {
                continue;
            }
            let e = DVector::from_iterator(
                len * NUM_CHANNELS,
                run.iter().flat_map(|x| x.iter().copied()),
            );
            let g = jac.rows(row, len * NUM_CHANNELS).transpose() * e;
            meat += &g * g.transpose() / n as f64;
        }
    }
    let cov = &inv * meat * &inv;
    for i in 0..p {
        let v = fit.values[i];
        let dv_du = if kinds[i].info().log_scale { v } else { 1.0 };
        std_errors[i] = cov[(i, i)].max(0.0).sqrt() * dv_du;
    }
    Ok((std_errors, evaluations))
}
