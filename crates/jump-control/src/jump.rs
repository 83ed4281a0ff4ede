//! [`JumpReference`]: what a jump tracks, 1 kHz controller samples plus where the body starts
//! and should end and when the flight phase begins; [`JumpReference::from_trajectory`] makes one
//! from a trajectory file (jump-data's `JumpTrajectory`).

use a1_model::{NUM_JOINTS, PlanarPose, Robot};
use jump_data::{JumpTrajectory, Phase, SolveStatus};
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::reference::ReferenceSample;

/// Largest constraint violation (max norm) of a non-converged trajectory that is still tracked.
pub const MAX_ACCEPTED_VIOLATION: f64 = 1e-5;

/// What an episode tracks.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct JumpReference {
    /// A name for logs (e.g. "x0.60_z0.20").
    pub name: String,
    /// Controller references at 1 kHz, from the start of the motion to touchdown.
    pub samples: Vec<ReferenceSample>,
    /// Index of the first sample of the flight phase; learned offsets act only before it.
    /// `samples.len()` for a reference without flight.
    pub flight_start_index: usize,
    /// Body pose at the first sample (on flat ground).
    pub start: PlanarPose,
    /// Body pose the jump should end in; the terminal reward measures the error to it.
    pub goal: PlanarPose,
    /// Joint angles the landing controller holds after the trajectory ends (rad).
    pub landing_q_rad: [f64; NUM_JOINTS],
    /// Height of the landing platform (m); 0 for a jump on flat ground.
    pub platform_height_m: f64,
}

impl JumpReference {
    /// Standing still in `q_rad` for `duration_s` (all contact, no flight): the simplest
    /// reference, used to test the controller in the simulator.
    pub fn hold(robot: &Robot, q_rad: [f64; NUM_JOINTS], duration_s: f64) -> Self {
        let n = (duration_s * 1000.0).round().max(1.0) as usize;
        let sample = ReferenceSample::hold(robot, q_rad);
        let start = PlanarPose {
            x_m: 0.0,
            z_m: robot.nominal_standing_height_m(),
            pitch_rad: 0.0,
        };
        Self {
            name: "hold".into(),
            samples: vec![sample; n],
            flight_start_index: n,
            start,
            goal: start,
            landing_q_rad: q_rad,
            platform_height_m: 0.0,
        }
    }

    /// Converts an optimized trajectory file (its 1 ms `fine` samples) into a reference.
    /// Foot references are recomputed from the joint references with `robot`'s kinematics
    /// (`p_d = FK(q_d)`, `v_d = J(q_d) qdot_d`), the same kinematics the controller measures
    /// with.
    ///
    /// A trajectory is accepted when the optimizer converged, or stopped for another reason at a
    /// point whose constraint violation (max norm) is at most `max_violation` (e.g.
    /// [`MAX_ACCEPTED_VIOLATION`]): such a trajectory is physically consistent to that tolerance
    /// even if not proven optimal.
    ///
    /// # Errors
    /// [`Error::InvalidSetting`] for a `max_violation` that is NaN or negative;
    /// [`Error::InvalidReference`] if the file does not fit `robot` (its `joint_names` are not
    /// the robot's joints in order, or a joint angle lies far outside the joint's limits:
    /// [`JumpTrajectory::check_robot`]), or if the trajectory is infeasible, is not sampled at
    /// 1 ms, or has no flight phase.
    pub fn from_trajectory(
        robot: &Robot,
        name: &str,
        t: &JumpTrajectory,
        max_violation: f64,
    ) -> Result<Self> {
        if max_violation.is_nan() || max_violation < 0.0 {
            return Err(Error::InvalidSetting {
                name: "max_violation",
                requirement: "a number >= 0",
                value: max_violation,
            });
        }
        let bad = |reason: String| Error::InvalidReference {
            name: name.to_owned(),
            reason,
        };
        t.check_robot(robot, name).map_err(|e| bad(e.to_string()))?;
        if t.status != SolveStatus::Converged
            && (t.stats.violation_inf.is_nan() || t.stats.violation_inf > max_violation)
        {
            return Err(bad(format!(
                "the optimizer stopped with status {:?} at constraint violation {:.1e} (> {:.0e})",
                t.status, t.stats.violation_inf, max_violation
            )));
        }
        let f = &t.fine;
        if (f.dt_s - 0.001).abs() > 1e-12 {
            return Err(bad(format!(
                "fine samples every {} s, expected 0.001",
                f.dt_s
            )));
        }
        let samples: Vec<ReferenceSample> = (0..f.len())
            .map(|k| ReferenceSample::from_joints(robot, f.q_rad[k], f.qd_rad_s[k], f.tau_nm[k]))
            .collect();
        let flight_start_index = f
            .phase
            .iter()
            .position(|p| *p == Phase::Flight)
            .ok_or_else(|| bad("no flight phase".into()))?;
        let pose = |p: [f64; 3]| PlanarPose {
            x_m: p[0],
            z_m: p[1],
            pitch_rad: p[2],
        };
        let landing_q_rad = *f.q_rad.last().ok_or_else(|| bad("no samples".into()))?;
        let r = Self {
            name: name.to_owned(),
            samples,
            flight_start_index,
            start: pose(t.initial_trunk),
            goal: pose(t.landing_trunk),
            landing_q_rad,
            platform_height_m: t.goal.z_m,
        };
        r.validate()?;
        Ok(r)
    }

    /// Checks lengths and finiteness.
    ///
    /// # Errors
    /// [`Error::InvalidReference`].
    pub fn validate(&self) -> Result<()> {
        let bad = |reason: String| {
            Err(Error::InvalidReference {
                name: self.name.clone(),
                reason,
            })
        };
        if self.samples.is_empty() {
            return bad("no samples".into());
        }
        if self.flight_start_index > self.samples.len() {
            return bad(format!(
                "flight_start_index {} beyond {} samples",
                self.flight_start_index,
                self.samples.len()
            ));
        }
        let poses = [self.start, self.goal];
        let finite_pose = poses
            .iter()
            .all(|p| [p.x_m, p.z_m, p.pitch_rad].iter().all(|v| v.is_finite()));
        let platform_ok = self.platform_height_m.is_finite() && self.platform_height_m >= 0.0;
        if !finite_pose || !self.landing_q_rad.iter().all(|v| v.is_finite()) || !platform_ok {
            return bad(
                "non-finite start, goal or landing pose, or a negative platform height".into(),
            );
        }
        for (k, s) in self.samples.iter().enumerate() {
            let ok = s
                .q_rad
                .iter()
                .chain(&s.qdot_rad_s)
                .chain(&s.torque_nm)
                .all(|v| v.is_finite())
                && s.foot_pos_trunk_m
                    .iter()
                    .chain(&s.foot_vel_trunk_m_s)
                    .all(|v| v.iter().all(|x| x.is_finite()));
            if !ok {
                return bad(format!("non-finite value in sample {k}"));
            }
        }
        Ok(())
    }
}
