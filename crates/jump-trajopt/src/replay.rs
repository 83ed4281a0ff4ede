//! Replay of the optimized torques through the planar dynamics with RK4.
//!
//! The feed-forward torques are interpolated as the transcription assumes (linearly between
//! trapezoidal knots; quadratically through start, midpoint and end of a Hermite-Simpson
//! interval) and integrated open loop with classical RK4 at `dt_s` (1 ms or finer).
//! During contact phases the contact forces come from the constrained dynamics
//! `[M -J^T; J 0] [qdd; f] = [S tau - h; -Jdot qd - 2 w J qd - w^2 (p - p0)]` (Baumgarte
//! stabilization, `w = 50 rad/s`, `p0` the initial foot position), so the stance feet stay put.

use nalgebra::{DMatrix, DVector};

use crate::model::{NQ, NU, PlanarModel};
use crate::solution::Solution;

/// Outcome of a replay.
#[derive(Clone, Debug, PartialEq)]
pub struct ReplayReport {
    /// Trunk (x, z, pitch) at the end of the replay (touchdown time), m, m, rad.
    pub final_trunk: [f64; 3],
    /// Trunk (x, z, pitch) of the optimized touchdown knot.
    pub planned_trunk: [f64; 3],
    /// Distance between the replayed and the planned trunk position at touchdown, m.
    pub landing_error_m: f64,
    /// Pitch difference at touchdown, rad.
    pub pitch_error_rad: f64,
    /// Largest trunk position deviation from the plan at any knot, m.
    pub max_path_error_m: f64,
    /// Trunk position deviation at take-off (end of rear contact), m.
    pub takeoff_error_m: f64,
}

fn accel(
    model: &PlanarModel,
    q: &[f64; NQ],
    v: &[f64; NQ],
    tau: &[f64; NU],
    contacts: [bool; 2],
    feet0: &[[f64; 2]; 2],
) -> [f64; NQ] {
    let rb = model.rigid_body_terms(q, v);
    let legs: Vec<usize> = (0..2).filter(|&l| contacts[l]).collect();
    let nc = 2 * legs.len();
    let n = NQ + nc;
    let mut a = DMatrix::<f64>::zeros(n, n);
    let mut b = DVector::<f64>::zeros(n);
    for i in 0..NQ {
        for j in 0..NQ {
            a[(i, j)] = rb.mass[i][j];
        }
        b[i] = -rb.bias[i];
    }
    for j in 0..NU {
        b[3 + j] += tau[j];
    }
    let w = 50.0;
    for (c, &leg) in legs.iter().enumerate() {
        let kin = model.contact_kin(q, v, leg);
        for r in 0..2 {
            let row = NQ + 2 * c + r;
            let mut jv = 0.0;
            for i in 0..NQ {
                a[(row, i)] = kin.jac[r][i];
                a[(i, row)] = -kin.jac[r][i];
                jv += kin.jac[r][i] * v[i];
            }
            b[row] = -kin.bias_acc[r] - 2.0 * w * jv - w * w * (kin.pos[r] - feet0[leg][r]);
        }
    }
    let sol = a.lu().solve(&b).unwrap_or_else(|| DVector::zeros(n));
    std::array::from_fn(|i| sol[i])
}

/// Joint PD feedback added to the feed-forward torques during a replay (planar joints, so the
/// gains of one A1 joint doubled; the paper's "high" gains are 300 N m/rad, 3 N m s/rad per
/// joint).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ReplayFeedback {
    /// Proportional gain per planar joint, N m/rad.
    pub kp_nm_per_rad: f64,
    /// Derivative gain per planar joint, N m s/rad.
    pub kd_nm_s_per_rad: f64,
}

/// Replay `sol`'s torques open loop with RK4 at `dt_s`.
pub fn replay(model: &PlanarModel, sol: &Solution, dt_s: f64) -> ReplayReport {
    replay_with_feedback(model, sol, dt_s, None, 0.0)
}

/// Replay with optional joint PD feedback on the planned joint angles/speeds (linearly
/// interpolated) and an initial pitch perturbation `pitch_perturbation_rad` (to measure how much
/// the open-loop dynamics amplify errors).
pub fn replay_with_feedback(
    model: &PlanarModel,
    sol: &Solution,
    dt_s: f64,
    feedback: Option<ReplayFeedback>,
    pitch_perturbation_rad: f64,
) -> ReplayReport {
    run(model, sol, dt_s, feedback, pitch_perturbation_rad, false).0
}

/// Local defect of the transcription per phase (double contact, rear contact, flight): each
/// interval is integrated with RK4 from its planned start knot, and the largest difference of
/// pitch or joint angle at its end from the planned end knot is reported, rad. This is the
/// discretization error of the collocation, without open-loop accumulation.
pub fn local_defects_rad(model: &PlanarModel, sol: &Solution, dt_s: f64) -> [f64; 3] {
    run(model, sol, dt_s, None, 0.0, true).1
}

fn run(
    model: &PlanarModel,
    sol: &Solution,
    dt_s: f64,
    feedback: Option<ReplayFeedback>,
    pitch_perturbation_rad: f64,
    restart: bool,
) -> (ReplayReport, [f64; 3]) {
    let mut defects = [0.0f64; 3];
    let knots = &sol.knots;
    let first = &knots[0];
    let feet0 = [
        model.contact_position(&first.q, 0),
        model.contact_position(&first.q, 1),
    ];
    let mut q = first.q;
    q[2] += pitch_perturbation_rad;
    let mut v = first.qd;
    let mut max_path_error_m = 0.0f64;
    let mut takeoff_error_m = 0.0;
    let mut next = 0;
    while next + 1 < knots.len() {
        // one grid interval: start knot, Hermite-Simpson midpoint (if any), end knot
        let k0 = &knots[next];
        let (km, k1) = if knots[next + 1].midpoint && next + 2 < knots.len() {
            next += 2;
            (Some(&knots[next - 1]), &knots[next])
        } else {
            next += 1;
            (None, &knots[next])
        };
        let span = k1.t_s - k0.t_s;
        if span <= 0.0 {
            continue; // phase-switch copy
        }
        let contacts = k0.phase.contacts();
        if restart {
            q = k0.q;
            v = k0.qd;
        }
        let steps = (span / dt_s).round().max(1.0) as usize;
        let h = span / steps as f64;
        let tau_at = |s: f64, q: &[f64; NQ], v: &[f64; NQ]| -> [f64; NU] {
            std::array::from_fn(|j| {
                let ff = match km {
                    // quadratic through the three collocation points (Hermite-Simpson)
                    Some(m) => {
                        2.0 * (s - 0.5) * (s - 1.0) * k0.tau_nm[j]
                            - 4.0 * s * (s - 1.0) * m.tau_nm[j]
                            + 2.0 * s * (s - 0.5) * k1.tau_nm[j]
                    }
                    None => k0.tau_nm[j] + s * (k1.tau_nm[j] - k0.tau_nm[j]),
                };
                feedback.map_or(ff, |fb| {
                    let i = 3 + j;
                    let qd = hermite(k0.q[i], k0.qd[i], k1.q[i], k1.qd[i], span, s);
                    let vd = hermite(k0.qd[i], k0.qdd[i], k1.qd[i], k1.qdd[i], span, s);
                    ff + fb.kp_nm_per_rad * (qd - q[i]) + fb.kd_nm_s_per_rad * (vd - v[i])
                })
            })
        };
        for i in 0..steps {
            let s0 = i as f64 / steps as f64;
            let sm = (i as f64 + 0.5) / steps as f64;
            let s1 = (i as f64 + 1.0) / steps as f64;
            let f = |q: &[f64; NQ], v: &[f64; NQ], s: f64| {
                accel(model, q, v, &tau_at(s, q, v), contacts, &feet0)
            };
            let add = |x: &[f64; NQ], d: &[f64; NQ], c: f64| -> [f64; NQ] {
                std::array::from_fn(|j| x[j] + c * d[j])
            };
            let a1 = f(&q, &v, s0);
            let (q2, v2) = (add(&q, &v, 0.5 * h), add(&v, &a1, 0.5 * h));
            let a2 = f(&q2, &v2, sm);
            let (q3, v3) = (add(&q, &v2, 0.5 * h), add(&v, &a2, 0.5 * h));
            let a3 = f(&q3, &v3, sm);
            let (q4, v4) = (add(&q, &v3, h), add(&v, &a3, h));
            let a4 = f(&q4, &v4, s1);
            for j in 0..NQ {
                q[j] += h / 6.0 * (v[j] + 2.0 * v2[j] + 2.0 * v3[j] + v4[j]);
                v[j] += h / 6.0 * (a1[j] + 2.0 * a2[j] + 2.0 * a3[j] + a4[j]);
            }
        }
        let pi = crate::Phase::ALL
            .iter()
            .position(|p| *p == k0.phase)
            .unwrap_or(0);
        for j in 2..NQ {
            defects[pi] = defects[pi].max((q[j] - k1.q[j]).abs());
        }
        let err = (q[0] - k1.q[0]).hypot(q[1] - k1.q[1]);
        max_path_error_m = max_path_error_m.max(err);
        if k0.phase == crate::Phase::RearContact && k1.phase == crate::Phase::RearContact {
            takeoff_error_m = err;
        }
    }
    let last = &knots[knots.len() - 1];
    let report = ReplayReport {
        final_trunk: [q[0], q[1], q[2]],
        planned_trunk: [last.q[0], last.q[1], last.q[2]],
        landing_error_m: (q[0] - last.q[0]).hypot(q[1] - last.q[1]),
        pitch_error_rad: (q[2] - last.q[2]).abs(),
        max_path_error_m,
        takeoff_error_m,
    };
    (report, defects)
}

/// Cubic Hermite interpolation on `[0, span]` at fraction `s` from values `p0, p1` and slopes
/// `m0, m1`.
pub(crate) fn hermite(p0: f64, m0: f64, p1: f64, m1: f64, span: f64, s: f64) -> f64 {
    let (s2, s3) = (s * s, s * s * s);
    (2.0 * s3 - 3.0 * s2 + 1.0) * p0
        + (s3 - 2.0 * s2 + s) * span * m0
        + (-2.0 * s3 + 3.0 * s2) * p1
        + (s3 - s2) * span * m1
}
