//! The reference a jump tracks: 1 kHz controller samples plus where the body starts and should
//! end, and when the flight phase begins. (jump-env loads them from the optimizer's files.)

pub use a1_model::PlanarPose;
use a1_model::{NUM_JOINTS, Robot};
use jump_control::ReferenceSample;
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};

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
