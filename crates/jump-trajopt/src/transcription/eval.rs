//! Constraint rows, their exact Jacobian (dual numbers) and the convexified Lagrangian Hessian.

use nalgebra::{DMatrix, SVector};
use num_dual::{Dual2SVec64, DualNum, DualSVec64};

use super::{ClearancePoint, KnotRows, PointKind, Transcription};
use crate::model::{NQ, NU};
use crate::settings::HessianApproximation;

/// Sparse Jacobian values in a fixed order (the pattern is the same at every evaluation).
#[derive(Clone, Debug, Default)]
pub(crate) struct Triplets {
    pub(crate) rows: Vec<usize>,
    pub(crate) cols: Vec<usize>,
    pub(crate) vals: Vec<f64>,
}

impl Triplets {
    fn push(&mut self, r: usize, c: usize, v: f64) {
        self.rows.push(r);
        self.cols.push(c);
        self.vals.push(v);
    }
    fn clear(&mut self) {
        self.rows.clear();
        self.cols.clear();
        self.vals.clear();
    }
}

struct Sink<'a> {
    c: Vec<f64>,
    lo: Vec<f64>,
    up: Vec<f64>,
    jac: Option<&'a mut Triplets>,
}

impl Sink<'_> {
    fn row(&mut self, value: f64, lo: f64, up: f64) -> usize {
        self.c.push(value);
        self.lo.push(lo);
        self.up.push(up);
        self.c.len() - 1
    }
    fn entry(&mut self, r: usize, c: usize, v: f64) {
        if let Some(j) = self.jac.as_deref_mut() {
            j.push(r, c, v);
        }
    }
}

/// Values of one knot's nonlinear rows, generic over the scalar.
struct KnotValues<T> {
    dynamics: [T; NQ],
    contact: [Option<[T; 2]>; 2],
    pin: [Option<[T; 2]>; 2],
    clearance: Vec<T>,
}

/// `vals` as second-order duals over `N` directions: entry `dirs[p]` is direction `off + p`, the
/// other entries are constants.
fn seeded<const N: usize>(vals: &[f64; NQ], dirs: &[usize], off: usize) -> [Dual2SVec64<N>; NQ] {
    std::array::from_fn(|i| match dirs.iter().position(|&d| d == i) {
        Some(p) => Dual2SVec64::from_re(vals[i]).derivative(off + p),
        None => Dual2SVec64::from_re(vals[i]),
    })
}

/// One knot's nonlinear rows with their `(q, qd)` gradients, the mass matrix (the rows'
/// `qdd` gradient) and the contact Jacobians of the feet in contact (their force gradients).
struct KnotGradients {
    values: KnotValues<DualSVec64<14>>,
    mass: [[f64; NQ]; NQ],
    contact_jacobian: [Option<[[f64; NQ]; 2]>; 2],
}

/// [`Transcription::hip_loss`]: W, and its derivatives in (pitch, f_x, f_z).
#[derive(Clone, Copy, Debug)]
pub(crate) struct HipLoss {
    pub(crate) value_w: f64,
    pub(crate) grad: [f64; 3],
    pub(crate) hess: [[f64; 3]; 3],
}

impl Transcription {
    /// Fill the row bounds and the row indices of each knot (called once at construction).
    pub(crate) fn build_rows(&mut self) {
        let x = self.cold_guess();
        let (c, lo, up, rows) = self.rows_impl(&x, None);
        debug_assert_eq!(c.len(), lo.len());
        self.c_lo = lo;
        self.c_up = up;
        for (knot, r) in self.knots.iter_mut().zip(rows) {
            knot.rows = r;
        }
    }

    /// Which rows are nonlinear (dynamics, contact, clearance, power): they get elastic slacks.
    pub(crate) fn nonlinear_rows(&self) -> Vec<bool> {
        let mut e = vec![false; self.m()];
        for kn in &self.knots {
            let r = &kn.rows;
            for i in 0..NQ {
                e[r.dynamics + i] = true;
            }
            for c in r.contact.iter().chain(&r.pin).flatten() {
                e[*c] = true;
                e[c + 1] = true;
            }
            for i in 0..kn.clearance.len() {
                e[r.clearance + i] = true;
            }
            if let Some(p) = r.power {
                e[p] = true;
            }
        }
        e
    }

    /// Constraint values `c(x)`; with `jac`, also the Jacobian entries (fixed order).
    pub(crate) fn constraints(&self, x: &[f64], jac: Option<&mut Triplets>) -> Vec<f64> {
        self.rows_impl(x, jac).0
    }

    fn knot_values<T: DualNum<Primitive = f64> + Copy>(
        &self,
        k: usize,
        q: &[T; NQ],
        v: &[T; NQ],
        x: &[f64],
    ) -> KnotValues<T> {
        self.knot_values_impl(k, q, v, x, true)
    }

    /// [`Self::knot_values`]; without `with_dynamics` the dynamics entries are zero (the
    /// interior point's Hessian gets them from [`crate::PlanarModel::dynamics_dot`]).
    fn knot_values_impl<T: DualNum<Primitive = f64> + Copy>(
        &self,
        k: usize,
        q: &[T; NQ],
        v: &[T; NQ],
        x: &[f64],
        with_dynamics: bool,
    ) -> KnotValues<T> {
        let knot = &self.knots[k];
        let a: [T; NQ] = std::array::from_fn(|i| T::from(x[knot.a() + i]));
        let tau: [T; NU] = std::array::from_fn(|i| T::from(x[knot.tau() + i]));
        let forces = knot
            .force
            .map(|o| o.map(|f| [T::from(x[f]), T::from(x[f + 1])]));
        let dynamics = if with_dynamics {
            self.model.dynamics_residual(q, v, &a, &tau, &forces)
        } else {
            [T::from(0.0); NQ]
        };
        let mut contact = [None, None];
        for leg in 0..2 {
            if knot.force[leg].is_some() {
                let jac = self.model.contact_jacobian(q, leg);
                let mut fv = [T::from(0.0); 2];
                for r in 0..2 {
                    for i in 0..NQ {
                        fv[r] += jac[r][i] * v[i];
                    }
                }
                contact[leg] = Some(fv);
            }
        }
        let pts = self.model.points(q);
        let mut pin = [None, None];
        for leg in 0..2 {
            if knot.pin[leg] && self.settings.pin_liftoff {
                let p0 = self.initial_contact_m[leg];
                let p = self.model.contact_position(q, leg);
                pin[leg] = Some([p[0] - p0[0], p[1] - p0[1]]);
            }
        }
        let clearance = self.clearance_values(k, &pts);
        KnotValues {
            dynamics,
            contact,
            pin,
            clearance,
        }
    }

    /// The clearance rows of knot `k` from the point positions.
    fn clearance_values<T: DualNum<Primitive = f64> + Copy>(
        &self,
        k: usize,
        pts: &crate::model::PointSet<T>,
    ) -> Vec<T> {
        self.knots[k]
            .clearance
            .iter()
            .map(|cp| self.clearance_value(cp, pts))
            .collect()
    }

    /// One clearance row: the point's height over the ground or platform (a smooth step at the
    /// platform edge) less its minimum.
    fn clearance_value<T: DualNum<Primitive = f64> + Copy>(
        &self,
        cp: &ClearancePoint,
        pts: &crate::model::PointSet<T>,
    ) -> T {
        let p = match cp.kind {
            PointKind::Hip => pts.hip[cp.leg],
            PointKind::Knee => pts.knee[cp.leg],
            PointKind::Foot => pts.foot[cp.leg],
        };
        let step = ((p[0] - self.platform_edge_x_m) / self.settings.platform_edge_width_m).tanh()
            * 0.5
            + 0.5;
        p[1] - step * self.goal.z_m - cp.min_height_m
    }

    /// `f(k, q_k, qd_k)` for every knot, in parallel, collected in knot order (so the numbers
    /// do not depend on the thread count).
    fn par_knots<R: Send>(
        &self,
        x: &[f64],
        f: impl Fn(usize, [f64; NQ], [f64; NQ]) -> R + Sync,
    ) -> Vec<R> {
        use rayon::prelude::*;
        (0..self.knots.len())
            .into_par_iter()
            .map(|k| {
                let knot = &self.knots[k];
                let q: [f64; NQ] = std::array::from_fn(|i| x[knot.q() + i]);
                let v: [f64; NQ] = std::array::from_fn(|i| x[knot.v() + i]);
                f(k, q, v)
            })
            .collect()
    }

    fn rows_impl(
        &self,
        x: &[f64],
        jac: Option<&mut Triplets>,
    ) -> (Vec<f64>, Vec<f64>, Vec<f64>, Vec<KnotRows>) {
        let want_jac = jac.is_some();
        let mut sink = Sink {
            c: Vec::new(),
            lo: Vec::new(),
            up: Vec::new(),
            jac,
        };
        if let Some(j) = sink.jac.as_deref_mut() {
            j.clear();
        }
        let mu = self.settings.friction_coefficient;
        let alpha = self.motor.alpha_v_per_nm();
        let beta = self.motor.beta_v_s_per_rad();
        let vbat = self.motor.battery_voltage_v();
        // the knots' nonlinear rows with their (q, qd) gradients, in parallel (collected in knot
        // order, so the numbers do not depend on the thread count)
        let knot_grads: Vec<KnotGradients> = if want_jac {
            self.par_knots(x, |k, q, v| {
                let knot = &self.knots[k];
                let qd: [DualSVec64<14>; NQ] =
                    std::array::from_fn(|i| DualSVec64::from_re(q[i]).derivative(i));
                let vd: [DualSVec64<14>; NQ] =
                    std::array::from_fn(|i| DualSVec64::from_re(v[i]).derivative(NQ + i));
                KnotGradients {
                    values: self.knot_values(k, &qd, &vd, x),
                    mass: self.model.rigid_body_terms(&q, &v).mass,
                    contact_jacobian: std::array::from_fn(|leg| {
                        knot.force[leg].map(|_| self.model.contact_jacobian(&q, leg))
                    }),
                }
            })
        } else {
            Vec::new()
        };
        // without the Jacobian (the line search's trial points), the knots' values alone, also in
        // parallel and in knot order
        let knot_vals: Vec<KnotValues<f64>> = if want_jac {
            Vec::new()
        } else {
            self.par_knots(x, |k, q, v| self.knot_values(k, &q, &v, x))
        };
        let mut all_rows = Vec::with_capacity(self.knots.len());
        for (k, knot) in self.knots.iter().enumerate() {
            let mut rows = KnotRows::default();
            let q: [f64; NQ] = std::array::from_fn(|i| x[knot.q() + i]);
            if want_jac {
                let KnotGradients {
                    values: kv,
                    mass,
                    contact_jacobian,
                } = &knot_grads[k];
                let grad = |d: &DualSVec64<14>| -> SVector<f64, 14> {
                    d.eps.unwrap_generic(nalgebra::Const::<14>, nalgebra::U1)
                };
                // dynamics
                rows.dynamics = sink.c.len();
                for i in 0..NQ {
                    let r = sink.row(kv.dynamics[i].re, 0.0, 0.0);
                    let g = grad(&kv.dynamics[i]);
                    for j in 0..2 * NQ {
                        sink.entry(r, knot.q() + j, g[j]);
                    }
                    for j in 0..NQ {
                        sink.entry(r, knot.a() + j, mass[i][j]);
                    }
                    if i >= 3 {
                        sink.entry(r, knot.tau() + i - 3, -1.0);
                    }
                    for leg in 0..2 {
                        if let (Some(f), Some(jc)) = (knot.force[leg], &contact_jacobian[leg]) {
                            sink.entry(r, f, -jc[0][i]);
                            sink.entry(r, f + 1, -jc[1][i]);
                        }
                    }
                }
                for leg in 0..2 {
                    if let Some(cv) = kv.contact[leg] {
                        rows.contact[leg] = Some(sink.c.len());
                        for d in cv {
                            let r = sink.row(d.re, 0.0, 0.0);
                            let g = grad(&d);
                            for j in 0..2 * NQ {
                                sink.entry(r, knot.q() + j, g[j]);
                            }
                        }
                    }
                }
                for leg in 0..2 {
                    if let Some(pv) = kv.pin[leg] {
                        rows.pin[leg] = Some(sink.c.len());
                        for d in pv {
                            let r = sink.row(d.re, 0.0, 0.0);
                            let g = grad(&d);
                            for j in 0..NQ {
                                sink.entry(r, knot.q() + j, g[j]);
                            }
                        }
                    }
                }
                rows.clearance = sink.c.len();
                for d in &kv.clearance {
                    let r = sink.row(d.re, 0.0, f64::INFINITY);
                    let g = grad(d);
                    for j in 0..NQ {
                        sink.entry(r, knot.q() + j, g[j]);
                    }
                }
            } else {
                let kv = &knot_vals[k];
                rows.dynamics = sink.c.len();
                for &d in &kv.dynamics {
                    sink.row(d, 0.0, 0.0);
                }
                for leg in 0..2 {
                    if let Some(cv) = kv.contact[leg] {
                        rows.contact[leg] = Some(sink.c.len());
                        for d in cv {
                            sink.row(d, 0.0, 0.0);
                        }
                    }
                }
                for leg in 0..2 {
                    if let Some(pv) = kv.pin[leg] {
                        rows.pin[leg] = Some(sink.c.len());
                        for d in pv {
                            sink.row(d, 0.0, 0.0);
                        }
                    }
                }
                rows.clearance = sink.c.len();
                for &d in &kv.clearance {
                    sink.row(d, 0.0, f64::INFINITY);
                }
            }
            // friction cone
            for f in knot.force.iter().flatten() {
                let (fx, fz) = (x[*f], x[f + 1]);
                let r = sink.row(fx - mu * fz, f64::NEG_INFINITY, 0.0);
                sink.entry(r, *f, 1.0);
                sink.entry(r, f + 1, -mu);
                let r = sink.row(-fx - mu * fz, f64::NEG_INFINITY, 0.0);
                sink.entry(r, *f, -1.0);
                sink.entry(r, f + 1, -mu);
            }
            // motor voltage, per motor: each planar joint = two motors sharing its torque
            if self.settings.voltage_limit {
                for j in 0..NU {
                    let (t, w) = (x[knot.tau() + j], x[knot.v() + 3 + j]);
                    let r = sink.row(alpha * 0.5 * t + beta * w, -vbat, vbat);
                    sink.entry(r, knot.tau() + j, 0.5 * alpha);
                    sink.entry(r, knot.v() + 3 + j, beta);
                }
            }
            if self.settings.power_limit {
                let mut p = 0.0;
                let r = sink.c.len();
                let mut grads = [[0.0; 2]; NU];
                for (j, g) in grads.iter_mut().enumerate() {
                    let (t, w) = (x[knot.tau() + j], x[knot.v() + 3 + j]);
                    p += 2.0 * self.motor.power_w(0.5 * t, w);
                    let pg = self.motor.power_gradient(0.5 * t, w);
                    *g = [pg[0], 2.0 * pg[1]];
                }
                let mut hips = [None; 2];
                for leg in 0..2 {
                    if let Some(f) = knot.force[leg] {
                        let h = self.hip_loss(q[2], [x[f], x[f + 1]]);
                        p += h.value_w;
                        hips[leg] = Some((f, h));
                    }
                }
                sink.row(p, f64::NEG_INFINITY, self.motor.battery_power_w());
                rows.power = Some(r);
                for (j, g) in grads.iter().enumerate() {
                    sink.entry(r, knot.tau() + j, g[0]);
                    sink.entry(r, knot.v() + 3 + j, g[1]);
                }
                for (f, h) in hips.into_iter().flatten() {
                    sink.entry(r, knot.q() + 2, h.grad[0]);
                    sink.entry(r, f, h.grad[1]);
                    sink.entry(r, f + 1, h.grad[2]);
                }
            }
            all_rows.push(rows);
        }
        // integration inside phases (trapezoidal, or Hermite-Simpson through the midpoint
        // knot), linking across phase switches
        let h = self.settings.dt_s;
        let kn = &self.knots;
        for k in 0..kn.len() - 1 {
            let k0 = &kn[k];
            if k0.mid {
                continue;
            }
            if kn[k + 1].mid {
                // q_m = (q0 + q1)/2 + h/8 (v0 - v1); q1 = q0 + h/6 (v0 + 4 v_m + v1), and the
                // same for (v, a)
                let (km, k1) = (&kn[k + 1], &kn[k + 2]);
                for (pos, vel) in [(0, NQ), (NQ, 2 * NQ)] {
                    for i in 0..NQ {
                        let (p0, pm, p1) = (k0.off + pos + i, km.off + pos + i, k1.off + pos + i);
                        let (v0, vm, v1) = (k0.off + vel + i, km.off + vel + i, k1.off + vel + i);
                        let val = x[pm] - 0.5 * (x[p0] + x[p1]) - h / 8.0 * (x[v0] - x[v1]);
                        let r = sink.row(val, 0.0, 0.0);
                        sink.entry(r, pm, 1.0);
                        sink.entry(r, p0, -0.5);
                        sink.entry(r, p1, -0.5);
                        sink.entry(r, v0, -h / 8.0);
                        sink.entry(r, v1, h / 8.0);
                        let val = x[p1] - x[p0] - h / 6.0 * (x[v0] + 4.0 * x[vm] + x[v1]);
                        let r = sink.row(val, 0.0, 0.0);
                        sink.entry(r, p1, 1.0);
                        sink.entry(r, p0, -1.0);
                        sink.entry(r, v0, -h / 6.0);
                        sink.entry(r, vm, -4.0 * h / 6.0);
                        sink.entry(r, v1, -h / 6.0);
                    }
                }
                continue;
            }
            let k1 = &kn[k + 1];
            if k0.phase == k1.phase {
                for (pos, vel) in [(k0.q(), k0.v()), (k0.v(), k0.a())] {
                    let (pos1, vel1) = (pos - k0.off + k1.off, vel - k0.off + k1.off);
                    for i in 0..NQ {
                        let val = x[pos1 + i] - x[pos + i] - 0.5 * h * (x[vel + i] + x[vel1 + i]);
                        let r = sink.row(val, 0.0, 0.0);
                        sink.entry(r, pos1 + i, 1.0);
                        sink.entry(r, pos + i, -1.0);
                        sink.entry(r, vel + i, -0.5 * h);
                        sink.entry(r, vel1 + i, -0.5 * h);
                    }
                }
            } else {
                for (a0, a1, len) in [
                    (k0.q(), k1.q(), NQ),
                    (k0.v(), k1.v(), NQ),
                    (k0.tau(), k1.tau(), NU),
                ] {
                    for i in 0..len {
                        let r = sink.row(x[a1 + i] - x[a0 + i], 0.0, 0.0);
                        sink.entry(r, a1 + i, 1.0);
                        sink.entry(r, a0 + i, -1.0);
                    }
                }
            }
        }
        // torque rate between neighbouring knots (linear); the switch copies share one time
        if let Some(rate) = self.settings.torque_rate_limit_nm_per_s {
            for k in 0..kn.len() - 1 {
                let (k0, k1) = (&kn[k], &kn[k + 1]);
                let span = 2.0 * rate * (k1.t_s - k0.t_s);
                if k0.phase != k1.phase || span <= 0.0 {
                    continue;
                }
                for j in 0..NU {
                    let (a, b) = (k0.tau() + j, k1.tau() + j);
                    let r = sink.row(x[b] - x[a], -span, span);
                    sink.entry(r, b, 1.0);
                    sink.entry(r, a, -1.0);
                }
            }
        }
        (sink.c, sink.lo, sink.up, all_rows)
    }

    /// Cost value.
    pub(crate) fn cost(&self, x: &[f64]) -> f64 {
        let w = &self.settings.weights;
        let mut f = 0.0;
        for knot in &self.knots {
            for j in 0..NU {
                f += w.torque_sq * knot.weight_s * x[knot.tau() + j].powi(2);
                f += w.joint_accel_sq * knot.weight_s * x[knot.a() + 3 + j].powi(2);
            }
        }
        let last = &self.knots[self.knots.len() - 1];
        for i in 2..NQ {
            f += w.terminal_rate_sq * x[last.v() + i].powi(2);
        }
        f
    }

    /// Cost gradient.
    pub(crate) fn cost_gradient(&self, x: &[f64]) -> Vec<f64> {
        let w = &self.settings.weights;
        let mut g = vec![0.0; self.n];
        for knot in &self.knots {
            for j in 0..NU {
                let i = knot.tau() + j;
                g[i] = 2.0 * w.torque_sq * knot.weight_s * x[i];
                let ia = knot.a() + 3 + j;
                g[ia] = 2.0 * w.joint_accel_sq * knot.weight_s * x[ia];
            }
        }
        let last = &self.knots[self.knots.len() - 1];
        for i in 2..NQ {
            g[last.v() + i] += 2.0 * w.terminal_rate_sq * x[last.v() + i];
        }
        g
    }

    /// Upper-triangular pattern of the Hessian: a dense block per knot.
    pub(crate) fn hessian_pattern(&self) -> (Vec<usize>, Vec<usize>) {
        let (mut rows, mut cols) = (Vec::new(), Vec::new());
        for knot in &self.knots {
            for j in 0..knot.len() {
                for i in 0..=j {
                    rows.push(knot.off + i);
                    cols.push(knot.off + j);
                }
            }
        }
        (rows, cols)
    }

    /// Values of a PSD approximation (`mode`) of the Lagrangian Hessian `d2f + sum_r y_r d2c_r`
    /// per knot, plus `reg` on the diagonal; same order as [`Self::hessian_pattern`].
    pub(crate) fn hessian_values(
        &self,
        x: &[f64],
        y: &[f64],
        reg: f64,
        mode: HessianApproximation,
    ) -> Vec<f64> {
        self.values_from_blocks(&self.hessian_blocks(x, y, reg, mode))
    }

    /// The per-knot blocks of [`Self::hessian_values`] (a quasi-Newton mode starts from the
    /// projected-states blocks).
    pub(crate) fn hessian_blocks(
        &self,
        x: &[f64],
        y: &[f64],
        reg: f64,
        mode: HessianApproximation,
    ) -> Vec<DMatrix<f64>> {
        use rayon::prelude::*;
        // Independent per knot: in parallel, collected in knot order (the same values on any
        // number of threads).
        self.knots
            .par_iter()
            .enumerate()
            .map(|(k, knot)| {
                let nl = knot.len();
                match mode {
                    HessianApproximation::ProjectedLagrangian => {
                        project_psd(self.lagrangian_block(k, x, y, true), reg)
                    }
                    HessianApproximation::ProjectedStates
                    | HessianApproximation::PartitionedBfgs => {
                        // project the (q, qd) block alone; the cost Hessian is diagonal and PSD
                        let full = self.lagrangian_block(k, x, y, false);
                        let mut hb = self.cost_block(k);
                        let qv = project_psd(full.view((0, 0), (2 * NQ, 2 * NQ)).into_owned(), 0.0);
                        let cost_qv = hb.view((0, 0), (2 * NQ, 2 * NQ)).into_owned();
                        hb.view_mut((0, 0), (2 * NQ, 2 * NQ))
                            .copy_from(&(qv + cost_qv));
                        for i in 0..nl {
                            hb[(i, i)] += reg;
                        }
                        hb
                    }
                    HessianApproximation::CostOnly => {
                        let mut hb = self.cost_block(k);
                        for i in 0..nl {
                            hb[(i, i)] += reg;
                        }
                        hb
                    }
                }
            })
            .collect()
    }

    /// Upper triangles of the knot blocks in [`Self::hessian_pattern`] order.
    pub(crate) fn values_from_blocks(&self, blocks: &[DMatrix<f64>]) -> Vec<f64> {
        let mut vals = Vec::new();
        for hb in blocks {
            for j in 0..hb.ncols() {
                for i in 0..=j {
                    vals.push(hb[(i, j)]);
                }
            }
        }
        vals
    }

    /// Adds the `(q, qd)` block of `lam^T dyn + mu^T (J qd) + nu^T clearance` at a knot without
    /// pinned feet to `hb`, share by share (see [`crate::model::LagrangianParts`]): none of it is
    /// curved in the base position except the clearance rows in `x` (the platform edge), and
    /// the trunk's and each leg's terms are curved only in the trunk angle and rate and that
    /// leg's joints. So each leg's share takes second-order duals over 6 directions, the
    /// clearance rows over 4, instead of all 14 (a 6 x 6 block holds 36 second derivatives
    /// against 196).
    #[allow(clippy::too_many_arguments)]
    fn lean_state_hessian(
        &self,
        k: usize,
        q: &[f64; NQ],
        v: &[f64; NQ],
        a: &[f64; NQ],
        lam: &[f64; NQ],
        forces: &[Option<[f64; 2]>; 2],
        y: &[f64],
        hb: &mut DMatrix<f64>,
    ) {
        use crate::model::LagrangianParts;
        let knot = &self.knots[k];
        let rows = &knot.rows;
        let mult = rows.contact.map(|o| o.map(|r| [y[r], y[r + 1]]));
        for leg in 0..2 {
            let (jt, jc) = (3 + 2 * leg, 4 + 2 * leg);
            let dirs = [2, jt, jc];
            let parts = LagrangianParts {
                trunk: leg == 0,
                legs: [leg == 0, leg == 1],
            };
            let (l, _) = self.model.lagrangian_terms(
                &seeded(q, &dirs, 0),
                &seeded(v, &dirs, 3),
                a,
                lam,
                forces,
                &mult,
                parts,
            );
            let h =
                l.v2.unwrap_generic(nalgebra::Const::<6>, nalgebra::Const::<6>);
            let idx = [2, jt, jc, NQ + 2, NQ + jt, NQ + jc];
            for (r, &ir) in idx.iter().enumerate() {
                for (c, &ic) in idx.iter().enumerate() {
                    hb[(ir, ic)] += h[(r, c)];
                }
            }
            // clearance rows of this leg's points: heights are linear in z, curved in x (the
            // platform edge step), the trunk angle and the leg's joints
            if knot.clearance.iter().all(|cp| cp.leg != leg) {
                continue;
            }
            let cdirs = [0, 2, jt, jc];
            let pts = self.model.points(&seeded::<4>(q, &cdirs, 0));
            let mut lc = Dual2SVec64::<4>::from_re(0.0);
            for (i, cp) in knot.clearance.iter().enumerate() {
                if cp.leg == leg {
                    lc += self.clearance_value(cp, &pts) * y[rows.clearance + i];
                }
            }
            let h = lc
                .v2
                .unwrap_generic(nalgebra::Const::<4>, nalgebra::Const::<4>);
            for (r, &ir) in cdirs.iter().enumerate() {
                for (c, &ic) in cdirs.iter().enumerate() {
                    hb[(ir, ic)] += h[(r, c)];
                }
            }
        }
    }

    /// The exact (unconvexified) Lagrangian Hessian block of knot `k` over its local variables.
    /// With `cross`, the bilinear (q, qdd) and (q, f) terms and the battery-power curvature are
    /// included; without, the block holds the (q, qd) second derivatives of the constraint rows
    /// (plus the cost).
    pub(crate) fn lagrangian_block(
        &self,
        k: usize,
        x: &[f64],
        y: &[f64],
        cross: bool,
    ) -> DMatrix<f64> {
        {
            let knot = &self.knots[k];
            let nl = knot.len();
            let mut hb = DMatrix::<f64>::zeros(nl, nl);
            let q: [f64; NQ] = std::array::from_fn(|i| x[knot.q() + i]);
            let v: [f64; NQ] = std::array::from_fn(|i| x[knot.v() + i]);
            let rows = &knot.rows;
            let lam: [f64; NQ] = std::array::from_fn(|i| y[rows.dynamics + i]);
            let a: [f64; NQ] = std::array::from_fn(|i| x[knot.a() + i]);
            let forces = knot.force.map(|o| o.map(|f| [x[f], x[f + 1]]));
            if rows.pin.iter().all(Option::is_none) {
                self.lean_state_hessian(k, &q, &v, &a, &lam, &forces, y, &mut hb);
            } else {
                // (q, v) block of lam^T dyn + mu^T (J v) + nu^T clearance + pins
                let qd: [Dual2SVec64<14>; NQ] =
                    std::array::from_fn(|i| Dual2SVec64::from_re(q[i]).derivative(i));
                let vd: [Dual2SVec64<14>; NQ] =
                    std::array::from_fn(|i| Dual2SVec64::from_re(v[i]).derivative(NQ + i));
                // the dynamics part through the cheaper scalar `lam^T (M a + h - J^T f)`
                let kv = self.knot_values_impl(k, &qd, &vd, x, false);
                let mut l = self.model.dynamics_dot(&qd, &vd, &a, &lam, &forces);
                for leg in 0..2 {
                    if let (Some(cv), Some(r)) = (kv.contact[leg], rows.contact[leg]) {
                        l += cv[0] * y[r] + cv[1] * y[r + 1];
                    }
                }
                for leg in 0..2 {
                    if let (Some(pv), Some(r)) = (kv.pin[leg], rows.pin[leg]) {
                        l += pv[0] * y[r] + pv[1] * y[r + 1];
                    }
                }
                for (i, d) in kv.clearance.iter().enumerate() {
                    l += *d * y[rows.clearance + i];
                }
                let h2 =
                    l.v2.unwrap_generic(nalgebra::Const::<14>, nalgebra::Const::<14>);
                for i in 0..2 * NQ {
                    for j in 0..2 * NQ {
                        hb[(i, j)] += h2[(i, j)];
                    }
                }
            }
            if !cross {
                return hb + self.cost_block(k);
            }
            // cross terms d2/dq da (M(q) lam) and d2/dq df (-J_c(q) lam)
            let q7: [DualSVec64<7>; NQ] =
                std::array::from_fn(|i| DualSVec64::from_re(q[i]).derivative(i));
            let rb = self
                .model
                .rigid_body_terms(&q7, &[DualSVec64::from_re(0.0); NQ]);
            let g7 = |d: &DualSVec64<7>| d.eps.unwrap_generic(nalgebra::Const::<7>, nalgebra::U1);
            for j in 0..NQ {
                let mut ml = DualSVec64::<7>::from_re(0.0);
                for i in 0..NQ {
                    ml += rb.mass[j][i] * lam[i];
                }
                let g = g7(&ml);
                for i in 0..NQ {
                    hb[(i, 2 * NQ + j)] += g[i];
                    hb[(2 * NQ + j, i)] += g[i];
                }
            }
            for leg in 0..2 {
                if let Some(f) = knot.force[leg] {
                    let jc = self.model.contact_jacobian(&q7, leg);
                    let lf = f - knot.off;
                    for r in 0..2 {
                        let mut jl = DualSVec64::<7>::from_re(0.0);
                        for i in 0..NQ {
                            jl += jc[r][i] * lam[i];
                        }
                        let g = g7(&jl);
                        for i in 0..NQ {
                            hb[(i, lf + r)] -= g[i];
                            hb[(lf + r, i)] -= g[i];
                        }
                    }
                }
            }
            // battery power (quadratic in tau and qd; Hessian from its exact gradient)
            if let Some(r) = rows.power {
                let pi = y[r];
                for j in 0..NU {
                    let (t, wv) = (x[knot.tau() + j], x[knot.v() + 3 + j]);
                    let g0 = self.motor.power_gradient(0.5 * t, wv);
                    let gt = self.motor.power_gradient(0.5 * t + 1.0, wv);
                    let gw = self.motor.power_gradient(0.5 * t, wv + 1.0);
                    // P_total_j(t, w) = 2 P(t/2, w)
                    let ptt = 0.5 * (gt[0] - g0[0]);
                    let ptw = gw[0] - g0[0];
                    let pww = 2.0 * (gw[1] - g0[1]);
                    let (it, iw) = (3 * NQ + j, NQ + 3 + j);
                    hb[(it, it)] += pi * ptt;
                    hb[(it, iw)] += pi * ptw;
                    hb[(iw, it)] += pi * ptw;
                    hb[(iw, iw)] += pi * pww;
                }
                for leg in 0..2 {
                    if let Some(f) = knot.force[leg] {
                        let h = self.hip_loss(q[2], [x[f], x[f + 1]]);
                        let idx = [2, f - knot.off, f + 1 - knot.off];
                        for a in 0..3 {
                            for b in 0..3 {
                                hb[(idx[a], idx[b])] += pi * h.hess[a][b];
                            }
                        }
                    }
                }
            }
            hb + self.cost_block(k)
        }
    }

    /// Winding loss of the two hip abduction motors of a planar foot in contact, with its
    /// gradient and Hessian in (pitch, f_x, f_z). The planar model has no hip joint, but each
    /// foot sits `d` = [`PlanarModel::foot_lateral_offset_m`] beside its hip axis, so the hip
    /// holds `d` times the leg's share (half) of the pair force's trunk-z component
    /// `u = sin(pitch) f_x + cos(pitch) f_z` (the torque `JumpTrajectory` feeds forward). At zero
    /// hip speed a motor draws only `P(tau, 0)`, quadratic in `tau`, so the pair draws
    /// `k u^2` with `k = 2 P(d / 2, 0)`.
    ///
    /// [`PlanarModel::foot_lateral_offset_m`]: crate::PlanarModel::foot_lateral_offset_m
    pub(crate) fn hip_loss(&self, pitch: f64, force: [f64; 2]) -> HipLoss {
        let k = 2.0
            * self
                .motor
                .power_w(0.5 * self.model.foot_lateral_offset_m, 0.0);
        let (s, c) = pitch.sin_cos();
        let [fx, fz] = force;
        let u = s * fx + c * fz;
        let w = c * fx - s * fz; // du/dpitch
        HipLoss {
            value_w: k * u * u,
            grad: [2.0 * k * u * w, 2.0 * k * u * s, 2.0 * k * u * c],
            hess: [
                [
                    2.0 * k * (w * w - u * u),
                    2.0 * k * (w * s + u * c),
                    2.0 * k * (w * c - u * s),
                ],
                [2.0 * k * (w * s + u * c), 2.0 * k * s * s, 2.0 * k * s * c],
                [2.0 * k * (w * c - u * s), 2.0 * k * s * c, 2.0 * k * c * c],
            ],
        }
    }

    /// The cost Hessian block of knot `k` (diagonal).
    pub(crate) fn cost_block(&self, k: usize) -> DMatrix<f64> {
        let w = &self.settings.weights;
        let knot = &self.knots[k];
        let mut hb = DMatrix::<f64>::zeros(knot.len(), knot.len());
        for j in 0..NU {
            hb[(3 * NQ + j, 3 * NQ + j)] += 2.0 * w.torque_sq * knot.weight_s;
            hb[(2 * NQ + 3 + j, 2 * NQ + 3 + j)] += 2.0 * w.joint_accel_sq * knot.weight_s;
        }
        if k == self.knots.len() - 1 {
            for i in 2..NQ {
                hb[(NQ + i, NQ + i)] += 2.0 * w.terminal_rate_sq;
            }
        }
        hb
    }
}

/// Symmetrize, clip negative eigenvalues at 0, add `reg` to the diagonal.
fn project_psd(h: DMatrix<f64>, reg: f64) -> DMatrix<f64> {
    let n = h.nrows();
    let sym = (&h + h.transpose()) * 0.5;
    let eig = sym.clone().symmetric_eigen();
    let mut out = if eig.eigenvalues.iter().all(|&l| l >= 0.0) {
        sym
    } else {
        let d = DMatrix::from_diagonal(&eig.eigenvalues.map(|l| l.max(0.0)));
        &eig.eigenvectors * d * eig.eigenvectors.transpose()
    };
    for i in 0..n {
        out[(i, i)] += reg;
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::PlanarModel;
    use crate::settings::TrajoptSettings;
    use jump_data::JumpGoal;

    fn problem(power: bool) -> Transcription {
        // the torque-rate rows ride along so the Jacobian test covers them
        let s = TrajoptSettings {
            power_limit: power,
            torque_rate_limit_nm_per_s: power.then_some(2000.0),
            ..TrajoptSettings::default()
        };
        Transcription::new(&PlanarModel::a1(), &s, JumpGoal { x_m: 0.6, z_m: 0.2 }).unwrap()
    }

    fn perturbed(tr: &Transcription) -> Vec<f64> {
        let mut x = tr.cold_guess();
        for (i, xi) in x.iter_mut().enumerate() {
            *xi += 0.05 * ((i as f64) * 0.37).sin();
        }
        for i in 0..tr.n {
            if i % 29 == 5 {
                x[i] += 3.0;
            }
        }
        x
    }

    /// With lift-off unloading the normal force is fixed at zero at lift-off, and then so is the
    /// tangential one (the friction cone leaves it no room; left free, an interior point's
    /// slacks of the two cone rows have none either and their multipliers diverge).
    #[test]
    fn a_force_unloaded_to_zero_fixes_its_friction_too() {
        let s = TrajoptSettings {
            liftoff_unload_n_per_s: Some(20_000.0),
            ..TrajoptSettings::default()
        };
        let tr =
            Transcription::new(&PlanarModel::a1(), &s, JumpGoal { x_m: 0.8, z_m: 0.2 }).unwrap();
        let mut unloaded = 0;
        for knot in &tr.knots {
            for f in knot.force.iter().flatten() {
                if tr.x_up[f + 1] <= 0.0 {
                    unloaded += 1;
                    assert_eq!((tr.x_lo[*f], tr.x_up[*f]), (0.0, 0.0));
                } else {
                    assert!(tr.x_lo[*f] < tr.x_up[*f]);
                }
            }
        }
        // each foot's lift-off knot (front at the end of double contact, rear at take-off)
        assert!(unloaded >= 2, "{unloaded}");
    }

    #[test]
    fn sizes_and_bounds_are_consistent() {
        let tr = problem(true);
        assert_eq!(tr.knots.len(), 101 + 61 + 81);
        let c = tr.constraints(&tr.cold_guess(), None);
        assert_eq!(c.len(), tr.m());
        assert!(tr.c_lo.iter().zip(&tr.c_up).all(|(l, u)| l <= u));
    }

    /// One two-sided row per joint and pair of neighbouring knots of a phase (grid knot to
    /// midpoint to grid knot), none between the two copies of a switch knot; each reads
    /// `tau_{k+1} - tau_k` against `2 * rate * (t_{k+1} - t_k)`.
    #[test]
    fn torque_rate_rows_bound_neighbouring_torques() {
        let rate = 2000.0;
        let with = problem(true);
        let without = Transcription::new(
            &PlanarModel::a1(),
            &TrajoptSettings::default(),
            JumpGoal { x_m: 0.6, z_m: 0.2 },
        )
        .unwrap();
        // 50 + 30 + 40 intervals on the 10 ms grid, each split at its midpoint
        let pairs = 2 * (50 + 30 + 40);
        assert_eq!(with.m(), without.m() + pairs * NU);
        let mut x = with.cold_guess();
        let k = 30; // a grid knot of the double-contact phase, its midpoint follows
        assert!(!with.knots[k].mid && with.knots[k + 1].mid);
        x[with.knots[k].tau() + 2] = 15.0;
        x[with.knots[k + 1].tau() + 2] = -10.0;
        let c = with.constraints(&x, None);
        let first = with.m() - pairs * NU;
        let hit: Vec<usize> = (first..with.m())
            .filter(|&r| (c[r] + 25.0).abs() < 1e-12)
            .collect();
        assert_eq!(hit.len(), 1, "one row reads the -25 N m step");
        let span = 2.0 * rate * 0.005;
        assert!((with.c_up[hit[0]] - span).abs() < 1e-9);
        assert!((with.c_lo[hit[0]] + span).abs() < 1e-9);
        // 2 * 2000 N m/s over the 5 ms to the midpoint: 20 N m, so the step violates it
        assert!(c[hit[0]] < with.c_lo[hit[0]]);
    }

    /// The hip loss is the winding loss of two motors that hold the moment of their leg's half
    /// of the pair force about the hip axis, computed here as a cross product in the trunk frame.
    #[test]
    fn hip_loss_is_two_motors_holding_the_force_moment() {
        let tr = problem(true);
        let d = tr.model.foot_lateral_offset_m;
        assert!((d - 0.0838).abs() < 1e-12);
        for (pitch, fx, fz) in [(0.0, 0.0, 150.0), (-0.7, 60.0, 180.0), (0.4, -30.0, 90.0)] {
            let world_from_trunk = nalgebra::Rotation3::from_euler_angles(0.0, pitch, 0.0);
            let f_leg =
                world_from_trunk.transpose() * nalgebra::Vector3::new(0.5 * fx, 0.0, 0.5 * fz);
            let moment = nalgebra::Vector3::new(0.0, d, 0.0).cross(&f_leg).x;
            let want = 2.0 * tr.motor.power_w(moment, 0.0);
            let got = tr.hip_loss(pitch, [fx, fz]).value_w;
            assert!((got - want).abs() < 1e-9 * want, "{got} vs {want}");
        }
        // 150 N on one pair: 6.3 N m and 5.9 A per hip, 12.2 W each (R = 0.348 Ohm)
        let w = tr.hip_loss(0.0, [0.0, 150.0]).value_w;
        assert!((24.0..24.8).contains(&w), "{w}");
    }

    /// Every Jacobian entry against central differences of the constraint values.
    #[test]
    fn constraint_jacobian_matches_finite_differences() {
        let tr = problem(true);
        let x = perturbed(&tr);
        let mut jac = Triplets::default();
        let c0 = tr.constraints(&x, Some(&mut jac));
        let mut dense = std::collections::HashMap::new();
        for ((r, c), v) in jac.rows.iter().zip(&jac.cols).zip(&jac.vals) {
            *dense.entry((*r, *c)).or_insert(0.0) += v;
        }
        // check a spread of columns (all variables of a few knots)
        let cols: Vec<usize> = [0usize, 80, 101, 120, 170, 242]
            .iter()
            .flat_map(|&k| {
                let kn = &tr.knots[k];
                kn.off..kn.off + kn.len()
            })
            .collect();
        let h = 1e-6;
        for &col in &cols {
            let mut xp = x.clone();
            let mut xm = x.clone();
            xp[col] += h;
            xm[col] -= h;
            let (cp, cm) = (tr.constraints(&xp, None), tr.constraints(&xm, None));
            for r in 0..c0.len() {
                let fd = (cp[r] - cm[r]) / (2.0 * h);
                let an = dense.get(&(r, col)).copied().unwrap_or(0.0);
                assert!(
                    (fd - an).abs() <= 1e-5 * (1.0 + fd.abs()),
                    "row {r} col {col}: analytic {an}, fd {fd}"
                );
            }
        }
    }

    /// The Hessian of y^T c against finite differences of the Jacobian-transpose product (before
    /// convexification: checked on a knot where the block is PSD is not guaranteed, so compare the
    /// raw second derivatives through a directional test on a convex combination).
    #[test]
    fn lagrangian_hessian_matches_finite_differences_when_convex() {
        let tr = problem(true);
        let x = perturbed(&tr);
        // multipliers: only the cost (y = 0) gives a PSD Hessian, which must equal the exact one
        let y = vec![0.0; tr.m()];
        let vals = tr.hessian_values(&x, &y, 0.0, HessianApproximation::ProjectedLagrangian);
        let (rows, cols) = tr.hessian_pattern();
        let g0 = tr.cost_gradient(&x);
        let last = &tr.knots[tr.knots.len() - 1];
        for col in [tr.knots[3].tau() + 1, last.v() + 4] {
            let mut xp = x.clone();
            xp[col] += 1e-3;
            let g1 = tr.cost_gradient(&xp);
            let k = rows
                .iter()
                .zip(&cols)
                .position(|(&r, &c)| r == col && c == col)
                .unwrap();
            assert!((vals[k] - (g1[col] - g0[col]) / 1e-3).abs() < 1e-8);
        }
        // with multipliers: the projected block is PSD and equals the raw one where that is PSD
        let y: Vec<f64> = (0..tr.m()).map(|i| ((i as f64) * 0.7).cos()).collect();
        let vals = tr.hessian_values(&x, &y, 0.0, HessianApproximation::ProjectedLagrangian);
        assert!(vals.iter().all(|v| v.is_finite()));
        // raw (q,v) second derivative of the Lagrangian by finite differences of J^T y, knot 60
        let kn = &tr.knots[60];
        let jty = |x: &[f64]| -> Vec<f64> {
            let mut jac = Triplets::default();
            tr.constraints(x, Some(&mut jac));
            let mut g = vec![0.0; tr.n];
            for ((r, c), v) in jac.rows.iter().zip(&jac.cols).zip(&jac.vals) {
                g[*c] += y[*r] * v;
            }
            g
        };
        let raw = raw_block(&tr, &x, &y, 60);
        let g0 = jty(&x);
        for j in 0..kn.len() {
            let mut xp = x.clone();
            xp[kn.off + j] += 1e-6;
            let g1 = jty(&xp);
            for i in 0..kn.len() {
                let fd = (g1[kn.off + i] - g0[kn.off + i]) / 1e-6;
                assert!(
                    (fd - raw[(i, j)]).abs() <= 2e-3 * (1.0 + fd.abs()),
                    "({i},{j}): {} vs fd {fd}",
                    raw[(i, j)]
                );
            }
        }
    }

    /// The lean (q, qd) Hessian (lever arms, `lagrangian_terms`) equals the one of the full
    /// constraint rows (`knot_values`: `dynamics_residual`, point Jacobians) at knots of every
    /// phase, midpoints included.
    #[test]
    fn lean_lagrangian_hessian_matches_the_full_rows() {
        let tr = problem(true);
        let x = perturbed(&tr);
        let y: Vec<f64> = (0..tr.m()).map(|i| ((i as f64) * 0.7).cos()).collect();
        for k in [0usize, 3, 60, 100, 101, 120, 161, 162, 170, 242] {
            let kn = &tr.knots[k];
            let rows = &kn.rows;
            let q: [f64; NQ] = std::array::from_fn(|i| x[kn.q() + i]);
            let v: [f64; NQ] = std::array::from_fn(|i| x[kn.v() + i]);
            let qd: [Dual2SVec64<14>; NQ] =
                std::array::from_fn(|i| Dual2SVec64::from_re(q[i]).derivative(i));
            let vd: [Dual2SVec64<14>; NQ] =
                std::array::from_fn(|i| Dual2SVec64::from_re(v[i]).derivative(NQ + i));
            let kv = tr.knot_values(k, &qd, &vd, &x);
            let mut l = Dual2SVec64::<14>::from_re(0.0);
            for i in 0..NQ {
                l += kv.dynamics[i] * y[rows.dynamics + i];
            }
            for leg in 0..2 {
                if let (Some(cv), Some(r)) = (kv.contact[leg], rows.contact[leg]) {
                    l += cv[0] * y[r] + cv[1] * y[r + 1];
                }
            }
            for (i, d) in kv.clearance.iter().enumerate() {
                l += *d * y[rows.clearance + i];
            }
            let want =
                l.v2.unwrap_generic(nalgebra::Const::<14>, nalgebra::Const::<14>);
            let got = tr.lagrangian_block(k, &x, &y, false) - tr.cost_block(k);
            for i in 0..2 * NQ {
                for j in 0..2 * NQ {
                    assert!(
                        (got[(i, j)] - want[(i, j)]).abs() <= 1e-9 * (1.0 + want[(i, j)].abs()),
                        "knot {k} ({i},{j}): {} vs {}",
                        got[(i, j)],
                        want[(i, j)]
                    );
                }
            }
        }
    }

    fn raw_block(tr: &Transcription, x: &[f64], y: &[f64], k: usize) -> DMatrix<f64> {
        let kn = &tr.knots[k];
        let mut m = tr.lagrangian_block(k, x, y, true);
        for j in 0..NU {
            m[(3 * NQ + j, 3 * NQ + j)] -= 2.0 * tr.settings.weights.torque_sq * kn.weight_s;
        }
        m
    }
}
