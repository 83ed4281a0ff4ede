//! Direct-collocation transcription of the three-phase jump.
//!
//! # Discretization
//! Each phase `p` has `N_p + 1` knots on the `dt` grid; the last knot of a phase and the first
//! knot of the next one are two copies of the same instant, linked by `q`, `qd`, `tau` equality
//! (so the contact force and the acceleration may jump at the switch, as they do physically).
//! With Hermite-Simpson collocation (the default) every interval also has a midpoint knot.
//! Every knot carries `q, qd, qdd` (7 each), `tau` (4) and the forces of the feet in contact
//! (world x, z; 2 per foot); dynamics, contact, clearance and motor rows hold at every knot,
//! midpoints included.
//!
//! * **Dynamics** at every knot, in inverse-dynamics form:
//!   `M(q) qdd + h(q, qd) - S tau - sum_c J_c(q)^T f_c = 0`.
//! * **Integration: Hermite-Simpson** (separated form, default) between grid knots `0, 1` with
//!   midpoint knot `m`: `q_m = (q_0 + q_1)/2 + dt/8 (qd_0 - qd_1)`,
//!   `q_1 = q_0 + dt/6 (qd_0 + 4 qd_m + qd_1)`, and the same for `(qd, qdd)`; all rows are linear
//!   because `qdd` is a variable. Fourth order: the open-loop replay of the (0.6, 0) plan lands
//!   0.4 mm off (trapezoidal: 11 cm). **Trapezoidal** (`collocation = "trapezoidal"`):
//!   `q+ = q + dt/2 (qd + qd+)` and `qd+ = qd + dt/2 (qdd + qdd+)`, second order; its local
//!   defect in flight reaches 1e-2 rad per interval. Both are time-symmetric, so the flight
//!   conserves momentum (implicit Euler does not: see the issue).
//! * **Contact: velocity level.** A foot in contact has zero velocity `J_c(q) qd = 0` at every knot
//!   of its contact phases; its position is fixed only through the initial configuration. Fixing
//!   both the position and the velocity at every knot would over-constrain the trapezoidal rule
//!   (it forces the O(dt^2) curvature terms to vanish and freezes the robot); with the velocity form
//!   the stance foot drifts only by O(dt^2) (reported as `max_foot_drift_m`, about 0.3 mm).
//!   Pinning the foot back to its initial position at lift-off (setting `pin_liftoff`) turned out
//!   to over-constrain the problem just the same (the drift's sensitivity to the motion is
//!   O(dt^2), so the linearizations become inconsistent), so it is off by default; instead the
//!   swing-foot clearance allows `swing_foot_tolerance_m` (2 mm) below the ground.
//! * Friction cone `|f_x| <= mu f_z`, minimum normal forces (bounds), joint position / speed /
//!   torque bounds, the motor voltage `|alpha tau_m + beta qd| <= V_bat` per motor (linear), the
//!   optional battery power `sum P_i <= P_bat` (nonlinear), an optional pitch bound, and clearance
//!   rows: hips, knees (always) and swing feet above the ground or, past the platform edge, the
//!   platform (a tanh-smoothed step).
//! * Boundary: the initial crouch (feet on the ground, zero velocity) is fixed; the touchdown knot
//!   has the trunk at the goal, zero pitch and the landing joint angles (so both feet touch the
//!   platform).
//! * Cost: `w_tau sum_k w_k |tau_k|^2 + w_term |qd_N[2..]|^2` with Simpson (or trapezoidal)
//!   quadrature weights.

pub(crate) mod eval;

use crate::error::{Error, Result};
use crate::model::{FOOT_FRONT, FOOT_REAR, NQ, NU, PlanarModel};
use crate::motor::MotorConstants;
use crate::settings::{Collocation, TrajoptSettings};
use jump_data::{JumpGoal, Phase};

/// Range of goals this optimizer accepts (`solve` returns [`Error::GoalOutOfRange`] outside).
pub const GOAL_RANGE: &str = "0 <= x <= 1.2 m, 0 <= z <= 0.6 m";

/// Checks `goal` against [`GOAL_RANGE`].
///
/// # Errors
/// [`Error::GoalOutOfRange`].
pub(crate) fn check_goal(goal: &JumpGoal) -> Result<()> {
    let ok = goal.x_m.is_finite()
        && goal.z_m.is_finite()
        && (0.0..=1.2).contains(&goal.x_m)
        && (0.0..=0.6).contains(&goal.z_m);
    if ok {
        Ok(())
    } else {
        Err(Error::GoalOutOfRange {
            x_m: goal.x_m,
            z_m: goal.z_m,
            range: GOAL_RANGE,
        })
    }
}

/// One knot of the transcription.
#[derive(Clone, Debug)]
pub(crate) struct Knot {
    pub(crate) phase: Phase,
    pub(crate) t_s: f64,
    /// Interval midpoint (Hermite-Simpson collocation point), not a grid knot.
    pub(crate) mid: bool,
    /// Offset of `q` in the decision vector; `qd` at +7, `qdd` at +14, `tau` at +21, forces at +25.
    pub(crate) off: usize,
    /// Offset of each contact foot's force (x, z), if in contact.
    pub(crate) force: [Option<usize>; 2],
    /// Quadrature weight of the torque cost, s.
    pub(crate) weight_s: f64,
    /// Clearance points of this knot.
    pub(crate) clearance: Vec<ClearancePoint>,
    /// Feet whose position is pinned to the initial one here (the last knot of their contact).
    pub(crate) pin: [bool; 2],
    /// Row indices (filled by the row pass).
    pub(crate) rows: KnotRows,
}

/// Where the nonlinear rows of a knot are (their multipliers enter the Hessian).
#[derive(Clone, Debug, Default)]
pub(crate) struct KnotRows {
    pub(crate) dynamics: usize,
    pub(crate) contact: [Option<usize>; 2],
    pub(crate) pin: [Option<usize>; 2],
    pub(crate) clearance: usize,
    pub(crate) power: Option<usize>,
}

impl Knot {
    pub(crate) fn q(&self) -> usize {
        self.off
    }
    pub(crate) fn v(&self) -> usize {
        self.off + NQ
    }
    pub(crate) fn a(&self) -> usize {
        self.off + 2 * NQ
    }
    pub(crate) fn tau(&self) -> usize {
        self.off + 3 * NQ
    }
    /// Number of local variables.
    pub(crate) fn len(&self) -> usize {
        3 * NQ + NU + 2 * self.force.iter().flatten().count()
    }
}

/// A point that must stay above the ground/platform.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct ClearancePoint {
    pub(crate) kind: PointKind,
    pub(crate) leg: usize,
    pub(crate) min_height_m: f64,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum PointKind {
    Hip,
    Knee,
    Foot,
}

/// The transcribed nonlinear program: `min f(x)` s.t. `lo <= c(x) <= up`, `x_lo <= x <= x_up`.
#[derive(Clone, Debug)]
pub(crate) struct Transcription {
    pub(crate) model: PlanarModel,
    pub(crate) settings: TrajoptSettings,
    pub(crate) motor: MotorConstants,
    pub(crate) goal: JumpGoal,
    pub(crate) knots: Vec<Knot>,
    pub(crate) n: usize,
    pub(crate) x_lo: Vec<f64>,
    pub(crate) x_up: Vec<f64>,
    pub(crate) c_lo: Vec<f64>,
    pub(crate) c_up: Vec<f64>,
    pub(crate) q_init: [f64; NQ],
    pub(crate) q_final: [f64; NQ],
    pub(crate) platform_edge_x_m: f64,
    /// [`PlanarModel::contact_position`] of the feet at the start.
    pub(crate) initial_contact_m: [[f64; 2]; 2],
}

impl Transcription {
    pub(crate) fn new(
        model: &PlanarModel,
        settings: &TrajoptSettings,
        goal: JumpGoal,
    ) -> Result<Self> {
        let steps = settings.validate()?;
        check_goal(&goal)?;
        let motor = MotorConstants::new(&settings.motor)?;
        let dt = settings.dt_s;
        let [t0, c0] = settings.initial_joints_rad;
        let [t1, c1] = settings.landing_joints_rad;
        check_pose(model, "initial_joints_rad", t0, c0)?;
        check_pose(model, "landing_joints_rad", t1, c1)?;
        let z_init = model.standing_height_m(t0, c0);
        let z_land = model.standing_height_m(t1, c1);
        let q_init = [0.0, z_init, 0.0, t0, c0, t0, c0];
        let q_final = [goal.x_m, goal.z_m + z_land, 0.0, t1, c1, t1, c1];
        let rear_land_x = goal.x_m + model.hip_rear_m[0] + model.foot_in_hip_m(t1, c1)[0];
        let platform_edge_x_m = rear_land_x - settings.platform_margin_m;
        let initial_feet_m = [
            model.foot_position(&q_init, FOOT_FRONT),
            model.foot_position(&q_init, FOOT_REAR),
        ];
        let initial_contact_m = [
            model.contact_position(&q_init, FOOT_FRONT),
            model.contact_position(&q_init, FOOT_REAR),
        ];
        if goal.z_m > 0.0
            && platform_edge_x_m <= initial_feet_m[FOOT_FRONT][0] + model.foot_radius_m
        {
            return Err(Error::GoalOutOfRange {
                x_m: goal.x_m,
                z_m: goal.z_m,
                range: "the platform edge must lie ahead of the initial front foot (goal too short)",
            });
        }

        let hs = settings.collocation == Collocation::HermiteSimpson;
        // lift-off times of the front (end of double contact) and rear (take-off) feet
        let liftoff_s = [steps[0] as f64 * dt, (steps[0] + steps[1]) as f64 * dt];
        let touchdown_s = (steps[0] + steps[1] + steps[2]) as f64 * dt;
        let mut knots = Vec::new();
        let mut off = 0;
        let mut t_start = 0.0;
        for (p, &phase) in Phase::ALL.iter().enumerate() {
            let contacts = phase.contacts();
            for i in 0..=steps[p] {
                // the grid knot, then (Hermite-Simpson, not after the last) the interval midpoint
                let n_sub = if hs && i < steps[p] { 2 } else { 1 };
                for sub in 0..n_sub {
                    let mid = sub == 1;
                    let mut force = [None, None];
                    let mut nf = 0;
                    for leg in 0..2 {
                        if contacts[leg] {
                            force[leg] = Some(off + 3 * NQ + NU + 2 * nf);
                            nf += 1;
                        }
                    }
                    let end = i == 0 || i == steps[p];
                    // quadrature of the torque cost: trapezoidal (dt/2, dt, ..., dt/2) or
                    // Simpson per interval (dt/6, 4 dt/6, dt/6)
                    let weight_s = match (hs, mid, end) {
                        (true, true, _) => 4.0 * dt / 6.0,
                        (true, false, true) => dt / 6.0,
                        (true, false, false) => dt / 3.0,
                        (false, _, true) => 0.5 * dt,
                        (false, _, false) => dt,
                    };
                    let mut clearance = Vec::new();
                    for leg in 0..2 {
                        clearance.push(ClearancePoint {
                            kind: PointKind::Hip,
                            leg,
                            min_height_m: settings.hip_clearance_m,
                        });
                        clearance.push(ClearancePoint {
                            kind: PointKind::Knee,
                            leg,
                            min_height_m: settings.knee_clearance_m,
                        });
                    }
                    // swing feet (not at the touchdown knot, where the landing pose puts them on
                    // the platform, nor right at the front foot's lift-off)
                    let last = p == 2 && i == steps[p];
                    let t_knot = t_start + (i as f64 + if mid { 0.5 } else { 0.0 }) * dt;
                    for leg in 0..2 {
                        if !contacts[leg] && !last && (p != 1 || i != 0) {
                            // clearance ramps up from the leg's lift-off and down to touchdown
                            let ramp = settings.swing_foot_rise_m_s
                                * (t_knot - liftoff_s[leg]).min(touchdown_s - t_knot).max(0.0);
                            clearance.push(ClearancePoint {
                                kind: PointKind::Foot,
                                leg,
                                min_height_m: model.foot_radius_m
                                    + settings.foot_clearance_m.min(ramp)
                                    - settings.swing_foot_tolerance_m,
                            });
                        }
                    }
                    let knot = Knot {
                        phase,
                        t_s: t_start + (i as f64 + if mid { 0.5 } else { 0.0 }) * dt,
                        mid,
                        off,
                        force,
                        weight_s,
                        clearance,
                        pin: [false; 2],
                        rows: KnotRows::default(),
                    };
                    off += knot.len();
                    knots.push(knot);
                }
            }
            t_start += steps[p] as f64 * dt;
        }
        for k in 0..knots.len() - 1 {
            for leg in 0..2 {
                if knots[k].force[leg].is_some() && knots[k + 1].force[leg].is_none() {
                    knots[k].pin[leg] = true;
                }
            }
        }
        let n = off;
        let mut x_lo = vec![f64::NEG_INFINITY; n];
        let mut x_up = vec![f64::INFINITY; n];
        let tau_max = model.joint_torque_limit_nm;
        let speed_max = model.joint_speed_limit_rad_s;
        let pitch_max = settings.pitch_bound_deg.map(f64::to_radians);
        for knot in &knots {
            for j in 0..NU {
                let [lo, up] = model.joint_limits_rad(j);
                x_lo[knot.q() + 3 + j] = lo;
                x_up[knot.q() + 3 + j] = up;
                if settings.speed_limit {
                    x_lo[knot.v() + 3 + j] = -speed_max;
                    x_up[knot.v() + 3 + j] = speed_max;
                }
                x_lo[knot.tau() + j] = -tau_max;
                x_up[knot.tau() + j] = tau_max;
            }
            if let Some(pm) = pitch_max {
                x_lo[knot.q() + 2] = -pm;
                x_up[knot.q() + 2] = pm;
            }
            let fmin = &settings.min_normal_force;
            for leg in 0..2 {
                if let Some(f) = knot.force[leg] {
                    // at lift-off the force may unload to zero (the torque is continuous across
                    // the switch, so a foot still pressing with the minimum force would be
                    // driven into the ground right after it)
                    x_lo[f + 1] = if knot.pin[leg] {
                        0.0
                    } else {
                        match (knot.phase, leg) {
                            (Phase::DoubleContact, FOOT_FRONT) => fmin.double_front_n,
                            (Phase::DoubleContact, _) => fmin.double_rear_n,
                            _ => fmin.rear_only_n,
                        }
                    };
                    // unload towards lift-off: f_z <= rate * (time to lift-off)
                    if let Some(rate) = settings.liftoff_unload_n_per_s {
                        let cap = rate * (liftoff_s[leg] - knot.t_s).max(0.0);
                        x_up[f + 1] = x_up[f + 1].min(cap);
                        x_lo[f + 1] = x_lo[f + 1].min(cap);
                    }
                    // no normal force, no friction: the cone leaves f_x = 0 alone, so fix it
                    // (an interior point cannot step inside `|f_x| <= 0`)
                    if x_up[f + 1] <= 0.0 {
                        x_lo[f] = 0.0;
                        x_up[f] = 0.0;
                    }
                }
            }
        }
        let first = &knots[0];
        for i in 0..NQ {
            x_lo[first.q() + i] = q_init[i];
            x_up[first.q() + i] = q_init[i];
            x_lo[first.v() + i] = 0.0;
            x_up[first.v() + i] = 0.0;
        }
        let last = &knots[knots.len() - 1];
        for i in 0..NQ {
            x_lo[last.q() + i] = q_final[i];
            x_up[last.q() + i] = q_final[i];
        }
        let mut tr = Self {
            model: model.clone(),
            settings: settings.clone(),
            motor,
            goal,
            knots,
            n,
            x_lo,
            x_up,
            c_lo: Vec::new(),
            c_up: Vec::new(),
            q_init,
            q_final,
            platform_edge_x_m,
            initial_contact_m,
        };
        tr.build_rows();
        Ok(tr)
    }

    /// Number of constraint rows.
    pub(crate) fn m(&self) -> usize {
        self.c_lo.len()
    }

    /// The cold initial guess (the same for every solve of a goal): the robot stands still in the
    /// crouch during double contact, the trunk then moves linearly to a take-off state (rising
    /// 3 cm, joints halfway to the landing pose) during rear contact, and follows the ballistic
    /// parabola from there to the touchdown pose in flight (joints and pitch interpolated
    /// linearly). Velocities and accelerations are the exact derivatives of that path; torques are
    /// zero and the weight is shared by the feet in contact.
    pub(crate) fn cold_guess(&self) -> Vec<f64> {
        let mut x = vec![0.0; self.n];
        let g = crate::model::GRAVITY_M_S2;
        let mg = self.model.total_mass_kg() * g;
        let t_dc = self.settings.phases.double_contact_s;
        let t_rc = self.settings.phases.rear_contact_s;
        let t_fl = self.settings.phases.flight_s;
        let mut q_to = self.q_init;
        q_to[1] += 0.03;
        for i in 3..NQ {
            q_to[i] = 0.5 * (self.q_init[i] + self.q_final[i]);
        }
        // ballistic trunk: x, z from q_to at t_dc + t_rc to q_final at the end
        let vx = (self.q_final[0] - q_to[0]) / t_fl;
        let vz = (self.q_final[1] - q_to[1] + 0.5 * g * t_fl * t_fl) / t_fl;
        for knot in &self.knots {
            let (q, v, a) = (knot.q(), knot.v(), knot.a());
            match knot.phase {
                Phase::DoubleContact => {
                    x[q..q + NQ].copy_from_slice(&self.q_init);
                }
                Phase::RearContact => {
                    let s = (knot.t_s - t_dc) / t_rc;
                    for i in 0..NQ {
                        x[q + i] = self.q_init[i] + s * (q_to[i] - self.q_init[i]);
                        x[v + i] = (q_to[i] - self.q_init[i]) / t_rc;
                    }
                    x[v] = x[v].max(0.0);
                }
                Phase::Flight => {
                    let t = knot.t_s - t_dc - t_rc;
                    let s = t / t_fl;
                    for i in 2..NQ {
                        x[q + i] = q_to[i] + s * (self.q_final[i] - q_to[i]);
                        x[v + i] = (self.q_final[i] - q_to[i]) / t_fl;
                    }
                    x[q] = q_to[0] + vx * t;
                    x[q + 1] = q_to[1] + vz * t - 0.5 * g * t * t;
                    x[v] = vx;
                    x[v + 1] = vz - g * t;
                    x[a + 1] = -g;
                }
            }
            let nc = knot.force.iter().flatten().count();
            for f in knot.force.iter().flatten() {
                x[f + 1] = mg / nc as f64;
            }
        }
        self.clamp_to_bounds(&mut x);
        x
    }

    pub(crate) fn clamp_to_bounds(&self, x: &mut [f64]) {
        for i in 0..self.n {
            x[i] = x[i].clamp(self.x_lo[i], self.x_up[i]);
        }
    }
}

fn check_pose(model: &PlanarModel, which: &'static str, thigh: f64, calf: f64) -> Result<()> {
    let [tl, tu] = model.thigh_limits_rad;
    let [cl, cu] = model.calf_limits_rad;
    if !(tl..=tu).contains(&thigh) || !(cl..=cu).contains(&calf) {
        return Err(Error::BadConfiguration {
            which,
            reason: format!("joint angles ({thigh}, {calf}) rad outside the joint limits"),
        });
    }
    let foot = model.foot_in_hip_m(thigh, calf);
    if foot[1] > -0.05 {
        return Err(Error::BadConfiguration {
            which,
            reason: format!("foot only {:.3} m below the hip", -foot[1]),
        });
    }
    Ok(())
}

#[cfg(test)]
mod unload_tests {
    use super::*;

    #[test]
    fn normal_force_bounds_fall_to_zero_at_lift_off() {
        let rate = 20_000.0;
        let s = TrajoptSettings {
            liftoff_unload_n_per_s: Some(rate),
            ..TrajoptSettings::default()
        };
        let goal = JumpGoal { x_m: 0.6, z_m: 0.2 };
        let tr = Transcription::new(&PlanarModel::a1(), &s, goal).unwrap();
        let free =
            Transcription::new(&PlanarModel::a1(), &TrajoptSettings::default(), goal).unwrap();
        let liftoff = [0.5, 0.8];
        let mut capped = 0;
        for (k, knot) in tr.knots.iter().enumerate() {
            for leg in 0..2 {
                let Some(f) = knot.force[leg] else { continue };
                let cap = rate * (liftoff[leg] - knot.t_s).max(0.0);
                assert!(tr.x_up[f + 1] <= cap + 1e-9, "knot {k} leg {leg}");
                assert!(
                    tr.x_lo[f + 1] <= tr.x_up[f + 1],
                    "knot {k} leg {leg}: empty interval"
                );
                if cap < 50.0 {
                    capped += 1;
                    assert!(
                        tr.x_up[f + 1] < free.x_up[f + 1],
                        "knot {k} leg {leg}: not capped"
                    );
                }
                if (liftoff[leg] - knot.t_s).abs() < 1e-9 {
                    assert_eq!(tr.x_up[f + 1], 0.0, "zero at the lift-off knot");
                }
            }
        }
        // the lift-off knot of each foot (and, at 20 kN/s, nothing else is below 50 N)
        assert_eq!(capped, 2);
    }
}
