//! The public solve entry point and its result.

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::interior;
use crate::model::{NQ, NU, PlanarModel};
use crate::settings::{NlpMethod, TrajoptSettings};
use crate::sqp;
use crate::transcription::Transcription;
use jump_data::{JumpGoal, Phase, PlanLimits, SolveStats, SolveStatus};

/// One knot of the optimized planar trajectory.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PlanarKnot {
    /// Time since the start of the jump, s. The phase-switch instants appear twice (once per
    /// phase), with the same state and torque but the contact forces of each phase.
    pub t_s: f64,
    /// Contact phase of this knot.
    pub phase: Phase,
    /// A Hermite-Simpson interval midpoint (half a grid step after the previous knot), not a
    /// grid knot.
    #[serde(default)]
    pub midpoint: bool,
    /// Generalized coordinates `[x, z, pitch, thigh_F, calf_F, thigh_R, calf_R]` (m, rad).
    pub q: [f64; NQ],
    /// Their rates (m/s, rad/s).
    pub qd: [f64; NQ],
    /// Their accelerations (m/s^2, rad/s^2).
    pub qdd: [f64; NQ],
    /// Planar joint torques `[thigh_F, calf_F, thigh_R, calf_R]` (sum of the left and right
    /// motors), N m.
    pub tau_nm: [f64; NU],
    /// Ground reaction force on the front and rear planar foot (world x, z), N; `None` when
    /// not in contact.
    pub force_n: [Option<[f64; 2]>; 2],
}

/// The result of a jump optimization. Non-convergence is reported by `status`, not as an error.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Solution {
    /// The target.
    pub goal: JumpGoal,
    /// Why the solver stopped.
    pub status: SolveStatus,
    /// Iterations, violation (max norm), cost, time.
    pub stats: SolveStats,
    /// The knots (the returned point, whatever the status).
    pub knots: Vec<PlanarKnot>,
    /// Largest |alpha tau_m + beta qd| over the 8 sagittal motors and all knots, V.
    pub peak_voltage_v: f64,
    /// Largest total electrical power of the 8 sagittal motors over the knots, W.
    pub peak_power_w: f64,
    /// Largest distance of a stance foot from its initial position during contact, m (the
    /// O(dt^2) drift of the velocity-level contact constraint).
    pub max_foot_drift_m: f64,
    /// The motor limits and platform margin of the settings it was planned with (written into
    /// the trajectory file).
    pub planned_with: PlanLimits,
}

/// Progress of a solve, reported once per SQP iteration.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SqpProgress {
    /// Iteration index (0-based).
    pub iteration: usize,
    /// Cost at the current point.
    pub cost: f64,
    /// Max-norm of the constraint violation at the current point.
    pub violation_inf: f64,
}

/// Optimize one jump from the cold initial guess (or from `warm_start`).
///
/// # Errors
/// Invalid settings, phase durations off the grid, a goal outside [`crate::GOAL_RANGE`], a warm
/// start of another grid, or a QP set-up failure. Non-convergence is `Ok` with a status.
pub fn solve(
    model: &PlanarModel,
    settings: &TrajoptSettings,
    goal: JumpGoal,
    warm_start: Option<&Solution>,
) -> Result<Solution> {
    solve_with_progress(model, settings, goal, warm_start, &mut |_| {})
}

/// [`solve`] with a callback after every SQP iteration.
///
/// # Errors
/// As [`solve`].
pub fn solve_with_progress(
    model: &PlanarModel,
    settings: &TrajoptSettings,
    goal: JumpGoal,
    warm_start: Option<&Solution>,
    progress: &mut dyn FnMut(SqpProgress),
) -> Result<Solution> {
    on_pool(
        |report| solve_here(model, settings, goal, warm_start, report),
        progress,
    )
}

/// Runs `work` on a thread of rayon's global pool (directly when already on one) and hands its
/// progress reports to `progress` on the calling thread, in order.
///
/// The solvers' parallel parts (knot Hessians and Jacobians, the two halves of the KKT
/// factorization and its solves) are rayon jobs. Started from a thread outside the pool, each
/// of them is injected into the pool and the caller sleeps until it is done: a hand-off and a
/// wake-up per parallel part (about a dozen per iteration), and a third thread contending for
/// two cores. On a pool thread the parts are plain `join`s. Measured on (0.6, 0) and (0.7, 0.1)
/// with two threads, 10 alternations each: median solve 0.92 -> 0.89 of the time.
fn on_pool<R: Send>(
    work: impl FnOnce(&mut dyn FnMut(SqpProgress)) -> R + Send,
    progress: &mut dyn FnMut(SqpProgress),
) -> R {
    if rayon::current_thread_index().is_some() {
        return work(progress);
    }
    enum Msg<R> {
        Progress(SqpProgress),
        Done(R),
    }
    let (tx, rx) = std::sync::mpsc::channel::<Msg<R>>();
    let out = rayon::in_place_scope(|scope| {
        scope.spawn(move |_| {
            let r = work(&mut |p| {
                // the receiver outlives the job (it waits for `Done`)
                let _ = tx.send(Msg::Progress(p));
            });
            let _ = tx.send(Msg::Done(r));
        });
        // the loop ends with `Done`, or when the job dropped its sender without one (it
        // panicked; the scope then resumes that panic)
        while let Ok(msg) = rx.recv() {
            match msg {
                Msg::Progress(p) => progress(p),
                Msg::Done(r) => return Some(r),
            }
        }
        None
    });
    match out {
        Some(r) => r,
        None => unreachable!("rayon resumes the panic of a job that ended without a result"),
    }
}

fn solve_here(
    model: &PlanarModel,
    settings: &TrajoptSettings,
    goal: JumpGoal,
    warm_start: Option<&Solution>,
    progress: &mut dyn FnMut(SqpProgress),
) -> Result<Solution> {
    let tr = Transcription::new(model, settings, goal)?;
    let x0 = match warm_start {
        None => tr.cold_guess(),
        Some(ws) => pack_warm(&tr, ws)?,
    };
    let mut report = |iteration, cost, violation_inf| {
        progress(SqpProgress {
            iteration,
            cost,
            violation_inf,
        });
    };
    let res = match settings.sqp.method {
        NlpMethod::InteriorPoint => interior::run(&tr, x0, &mut report)?,
        _ => sqp::run(&tr, x0, &mut report)?,
    };
    Ok(unpack(&tr, &res.x, res.status, res.stats))
}

fn pack_warm(tr: &Transcription, ws: &Solution) -> Result<Vec<f64>> {
    if ws.knots.len() != tr.knots.len()
        || ws
            .knots
            .iter()
            .zip(&tr.knots)
            .any(|(a, b)| a.phase != b.phase)
    {
        return Err(Error::WarmStartMismatch {
            expected: tr.knots.len(),
            got: ws.knots.len(),
        });
    }
    let mut x = vec![0.0; tr.n];
    let t_end = tr.knots[tr.knots.len() - 1].t_s;
    let dx = tr.q_final[0] - ws.knots[ws.knots.len() - 1].q[0];
    let dz = tr.q_final[1] - ws.knots[ws.knots.len() - 1].q[1];
    for (kn, wk) in tr.knots.iter().zip(&ws.knots) {
        let s = kn.t_s / t_end;
        for i in 0..NQ {
            x[kn.q() + i] = wk.q[i];
            x[kn.v() + i] = wk.qd[i];
            x[kn.a() + i] = wk.qdd[i];
        }
        // shift the trunk path towards the new goal
        x[kn.q()] += s * dx;
        x[kn.q() + 1] += s * dz;
        x[kn.v()] += dx / t_end;
        x[kn.v() + 1] += dz / t_end;
        for j in 0..NU {
            x[kn.tau() + j] = wk.tau_nm[j];
        }
        for leg in 0..2 {
            if let (Some(f), Some(wf)) = (kn.force[leg], wk.force_n[leg]) {
                x[f] = wf[0];
                x[f + 1] = wf[1];
            }
        }
    }
    Ok(x)
}

fn unpack(tr: &Transcription, x: &[f64], status: SolveStatus, stats: SolveStats) -> Solution {
    let alpha = tr.motor.alpha_v_per_nm();
    let beta = tr.motor.beta_v_s_per_rad();
    let mut peak_voltage_v = 0.0f64;
    let mut peak_power_w = 0.0f64;
    let mut max_foot_drift_m = 0.0f64;
    let knots: Vec<PlanarKnot> = tr
        .knots
        .iter()
        .map(|kn| {
            let q: [f64; NQ] = std::array::from_fn(|i| x[kn.q() + i]);
            let qd: [f64; NQ] = std::array::from_fn(|i| x[kn.v() + i]);
            let qdd: [f64; NQ] = std::array::from_fn(|i| x[kn.a() + i]);
            let tau_nm: [f64; NU] = std::array::from_fn(|j| x[kn.tau() + j]);
            let force_n = kn.force.map(|o| o.map(|f| [x[f], x[f + 1]]));
            let mut p = 0.0;
            for j in 0..NU {
                let v = alpha * 0.5 * tau_nm[j] + beta * qd[3 + j];
                peak_voltage_v = peak_voltage_v.max(v.abs());
                p += 2.0 * tr.motor.power_w(0.5 * tau_nm[j], qd[3 + j]);
            }
            for f in force_n.iter().flatten() {
                p += tr.hip_loss(q[2], *f).value_w;
            }
            peak_power_w = peak_power_w.max(p);
            for leg in 0..2 {
                if kn.force[leg].is_some() {
                    let pf = tr.model.contact_position(&q, leg);
                    let p0 = tr.initial_contact_m[leg];
                    max_foot_drift_m = max_foot_drift_m.max((pf[0] - p0[0]).hypot(pf[1] - p0[1]));
                }
            }
            PlanarKnot {
                t_s: kn.t_s,
                phase: kn.phase,
                midpoint: kn.mid,
                q,
                qd,
                qdd,
                tau_nm,
                force_n,
            }
        })
        .collect();
    Solution {
        goal: tr.goal,
        status,
        stats,
        knots,
        peak_voltage_v,
        peak_power_w,
        max_foot_drift_m,
        planned_with: PlanLimits {
            motor: tr.settings.motor,
            voltage_limit: tr.settings.voltage_limit,
            power_limit: tr.settings.power_limit,
            platform_margin_m: tr.settings.platform_margin_m,
        },
    }
}
