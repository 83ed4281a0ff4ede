//! Controller inputs: the reference sample, the measured joint state, foot offsets and phase.

use a1_model::{Leg, NUM_JOINTS, NUM_LEGS, Robot};
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};

/// One 1 kHz sample of the optimized trajectory. Joint arrays are in
/// [`a1_model::JointId::ALL`] order (FR, FL, RR, RL; hip, thigh, calf); foot vectors in
/// [`Leg::ALL`] order, in the **trunk frame** (x forward, y left, z up, origin at the trunk
/// link). The paper uses a per-leg frame at the hip; it differs from the trunk frame by a
/// constant translation only, so `p_d - p` and the Jacobian are the same in both.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ReferenceSample {
    /// Desired joint angles `q_d` (rad).
    pub q_rad: [f64; NUM_JOINTS],
    /// Desired joint speeds `qdot_d` (rad/s).
    pub qdot_rad_s: [f64; NUM_JOINTS],
    /// Feed-forward joint torques `tau_d` (N m).
    pub torque_nm: [f64; NUM_JOINTS],
    /// Desired foot positions `p_d`, trunk frame (m).
    pub foot_pos_trunk_m: [Vector3<f64>; NUM_LEGS],
    /// Desired foot velocities `v_d` relative to the trunk, trunk frame (m/s).
    pub foot_vel_trunk_m_s: [Vector3<f64>; NUM_LEGS],
}

impl ReferenceSample {
    /// The paper's construction: `p_d = FK(q_d)` and `v_d = J(q_d) qdot_d` for each leg.
    pub fn from_joints(
        robot: &Robot,
        q_rad: [f64; NUM_JOINTS],
        qdot_rad_s: [f64; NUM_JOINTS],
        torque_nm: [f64; NUM_JOINTS],
    ) -> Self {
        let mut foot_pos_trunk_m = [Vector3::zeros(); NUM_LEGS];
        let mut foot_vel_trunk_m_s = [Vector3::zeros(); NUM_LEGS];
        for leg in Leg::ALL {
            let (p, j) = robot.foot_position_and_jacobian(leg, &leg.of(&q_rad));
            foot_pos_trunk_m[leg.index()] = p;
            foot_vel_trunk_m_s[leg.index()] = j * Vector3::from(leg.of(&qdot_rad_s));
        }
        Self {
            q_rad,
            qdot_rad_s,
            torque_nm,
            foot_pos_trunk_m,
            foot_vel_trunk_m_s,
        }
    }

    /// A still pose: `qdot_d = 0`, `tau_d = 0` (e.g. standing or a landing pose).
    pub fn hold(robot: &Robot, q_rad: [f64; NUM_JOINTS]) -> Self {
        Self::from_joints(robot, q_rad, [0.0; NUM_JOINTS], [0.0; NUM_JOINTS])
    }

    pub(crate) fn check_finite(&self) -> Result<()> {
        check("reference.q_rad", &self.q_rad)?;
        check("reference.qdot_rad_s", &self.qdot_rad_s)?;
        check("reference.torque_nm", &self.torque_nm)?;
        check_feet("reference.foot_pos_trunk_m", &self.foot_pos_trunk_m)?;
        check_feet("reference.foot_vel_trunk_m_s", &self.foot_vel_trunk_m_s)
    }
}

/// Measured joint state (encoders), [`a1_model::JointId::ALL`] order.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct JointState {
    /// Joint angles `q` (rad).
    pub q_rad: [f64; NUM_JOINTS],
    /// Joint speeds `qdot` (rad/s).
    pub qdot_rad_s: [f64; NUM_JOINTS],
}

impl JointState {
    /// From two slices of 12 entries each in [`a1_model::JointId::ALL`] order (e.g. a
    /// simulator's joint block of `qpos` / `qvel`).
    ///
    /// # Errors
    /// [`Error::LengthMismatch`] unless both have 12 entries.
    pub fn from_slices(q_rad: &[f64], qdot_rad_s: &[f64]) -> Result<Self> {
        let q_rad: [f64; NUM_JOINTS] = q_rad.try_into().map_err(|_| Error::LengthMismatch {
            what: "q_rad",
            expected: NUM_JOINTS,
            got: q_rad.len(),
        })?;
        let qdot_rad_s: [f64; NUM_JOINTS] =
            qdot_rad_s.try_into().map_err(|_| Error::LengthMismatch {
                what: "qdot_rad_s",
                expected: NUM_JOINTS,
                got: qdot_rad_s.len(),
            })?;
        Ok(Self { q_rad, qdot_rad_s })
    }

    pub(crate) fn check_finite(&self) -> Result<()> {
        check("state.q_rad", &self.q_rad)?;
        check("state.qdot_rad_s", &self.qdot_rad_s)
    }
}

/// Learned Cartesian foot offsets `Delta p_RL`, one vector per leg in [`Leg::ALL`] order,
/// trunk frame (m). The policy's 12 actions map to them leg-major: FR (x, y, z), FL, RR, RL.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct FootOffsets {
    /// Offset of each foot's desired position (m).
    pub offset_m: [Vector3<f64>; NUM_LEGS],
}

impl FootOffsets {
    /// All zero.
    pub fn zero() -> Self {
        Self::default()
    }

    /// From 12 numbers, leg-major `[FR x, FR y, FR z, FL x, ...]` (m).
    pub fn from_action(action_m: &[f64; 3 * NUM_LEGS]) -> Self {
        Self {
            offset_m: std::array::from_fn(|l| {
                Vector3::new(action_m[3 * l], action_m[3 * l + 1], action_m[3 * l + 2])
            }),
        }
    }

    /// The 12 numbers, leg-major (inverse of [`FootOffsets::from_action`]).
    pub fn to_action(&self) -> [f64; 3 * NUM_LEGS] {
        std::array::from_fn(|i| self.offset_m[i / 3][i % 3])
    }

    /// Each component clipped to `±bound_m`; also says whether anything was clipped.
    pub fn clipped(&self, bound_m: f64) -> (Self, bool) {
        let mut out = *self;
        let mut clipped = false;
        for v in &mut out.offset_m {
            for x in v.iter_mut() {
                if x.abs() > bound_m {
                    *x = x.clamp(-bound_m, bound_m);
                    clipped = true;
                }
            }
        }
        (out, clipped)
    }

    pub(crate) fn check_finite(&self) -> Result<()> {
        check_feet("offsets.offset_m", &self.offset_m)
    }
}

/// Which part of the jump the sample belongs to (the caller knows the contact schedule).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Phase {
    /// Any stance phase before take-off (double contact, rear-leg contact): offsets apply.
    Contact,
    /// Flight: offsets are ignored and the controller outputs `tau_opt` only.
    Flight,
}

fn check(what: &'static str, v: &[f64]) -> Result<()> {
    match v.iter().position(|x| !x.is_finite()) {
        None => Ok(()),
        Some(index) => Err(Error::NonFinite {
            what,
            index,
            value: v[index],
        }),
    }
}

fn check_feet(what: &'static str, v: &[Vector3<f64>; NUM_LEGS]) -> Result<()> {
    for (l, p) in v.iter().enumerate() {
        for (k, &x) in p.iter().enumerate() {
            if !x.is_finite() {
                return Err(Error::NonFinite {
                    what,
                    index: 3 * l + k,
                    value: x,
                });
            }
        }
    }
    Ok(())
}
