//! [`TrackingController`]: the paper's jump tracking controller (Section II-C and III-A).
//!
//! # Equations, and how the paper's notation is read
//!
//! Per leg, with `J = J(q)` the foot Jacobian at the measured angles, `p = FK(q)`, `v = J qdot`:
//!
//! ```text
//! tau_ff        = Kp_j (q_d - q) + Kd_j (qdot_d - qdot) + tau_d          (paper eq. 3)
//! tau_Cartesian = J^T [ Kp_c (p_d - p) + Kd_c (v_d - v) ]                 (eq. 4)
//! tau_opt       = tau_Cartesian + tau_ff                                  (eq. 5)
//! tau_RL,Cart   = J^T [ Kp_c Delta p ]                                    (eq. 6, see below)
//! Delta q       = J(q_d)^T Delta p                                       (eq. 7)
//! tau_RL,joint  = Kp_j Delta q                                            (eq. 8, see below)
//! tau           = tau_opt + tau_RL,Cart + tau_RL,joint                    (eq. 9)
//! ```
//!
//! The paper prints `tau_RL,Cart = J^T [Kp (Delta p - p)]` and `tau_RL,joint = Kp_j (Delta q - q)`.
//! Taken literally, added to `tau_opt`, these would count the feedback on `p` and `q` twice
//! (doubling the stiffness) and pull the foot towards `Delta p` alone, a point near the hip.
//! The physically meaningful reading, used here, is that the offsets **shift the desired
//! position**: the Cartesian PD tracks `p_d + Delta p` and the joint PD tracks `q_d + Delta q`.
//! Since `Kp_c (p_d + Delta p - p) = Kp_c (p_d - p) + Kp_c Delta p`, the offset terms are the
//! increments `J^T Kp_c Delta p` and `Kp_j Delta q` above, and `tau` is exactly the plain
//! controller with shifted targets. Zero offsets add exact zeros, so they reproduce `tau_opt`
//! exactly (tested).
//!
//! `Delta q = J(q_d)^T Delta p` is the paper's map and the default; [`JointOffsetMap`] also
//! offers the damped inverse (first-order inverse kinematics) and no joint offset.
//!
//! Offsets (clipped to `±max_offset_m` per component) act only when the caller passes
//! [`Phase::Contact`]; in [`Phase::Flight`] the output is `tau_opt`. The sum then goes through
//! [`motor_limits::MotorModel::apply`] in the configured mode, with the measured joint speeds.

use a1_model::{Leg, NUM_JOINTS, NUM_LEGS, Robot};
use motor_limits::{LimitReport, MotorModel};
use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};

use crate::error::Result;
use crate::reference::{FootOffsets, JointState, Phase, ReferenceSample};
use crate::settings::{ControllerSettings, JointOffsetMap};

/// The individual torque terms (N m, [`a1_model::JointId::ALL`] order), for logging.
/// `requested = (cartesian + feedforward) + rl_cartesian + rl_joint`, summed in that order.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct TorqueTerms {
    /// `tau_ff`: joint PD plus the trajectory's feed-forward torque.
    pub feedforward_nm: [f64; NUM_JOINTS],
    /// `tau_Cartesian`: Cartesian PD through `J(q)^T` (zero if disabled).
    pub cartesian_nm: [f64; NUM_JOINTS],
    /// `tau_RL,Cartesian = J(q)^T Kp_c Delta p` (zero in flight or without offsets).
    pub rl_cartesian_nm: [f64; NUM_JOINTS],
    /// `tau_RL,joint = Kp_j Delta q` (zero in flight or without offsets).
    pub rl_joint_nm: [f64; NUM_JOINTS],
}

/// What one controller step produced.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ControlOutput {
    /// Torques to send to the motors (N m): `requested_torque_nm` after the motor limits.
    pub torque_nm: [f64; NUM_JOINTS],
    /// `tau` of eq. 9 before the motor limits (N m).
    pub requested_torque_nm: [f64; NUM_JOINTS],
    /// The terms of `tau`.
    pub terms: TorqueTerms,
    /// Whether offsets were applied (contact phase and offsets given).
    pub offsets_active: bool,
    /// The offsets used, after clipping (zero when not active) (m, trunk frame).
    pub offsets: FootOffsets,
    /// Whether any offset component was clipped to `±max_offset_m`.
    pub offsets_clipped: bool,
    /// `Delta q` (rad), zero when offsets are not active.
    pub joint_offset_rad: [f64; NUM_JOINTS],
    /// Measured foot positions `p = FK(q)`, trunk frame (m).
    pub foot_pos_trunk_m: [Vector3<f64>; NUM_LEGS],
    /// Measured foot velocities `v = J(q) qdot` relative to the trunk, trunk frame (m/s).
    pub foot_vel_trunk_m_s: [Vector3<f64>; NUM_LEGS],
    /// What the motor limits did.
    pub limits: LimitReport,
}

/// Joint PD + Cartesian PD + learned foot offsets, through the motor limits. No simulator
/// dependency; allocation-free per call. See the [module docs](crate::controller).
#[derive(Clone, Debug)]
pub struct TrackingController {
    robot: Robot,
    motors: MotorModel,
    settings: ControllerSettings,
}

impl TrackingController {
    /// Builds a controller for `robot` (its leg kinematics give `p`, `J`).
    ///
    /// # Errors
    /// [`crate::Error::InvalidSetting`] or [`crate::Error::MotorLimits`] if the settings do not
    /// validate.
    pub fn new(robot: Robot, settings: ControllerSettings) -> Result<Self> {
        settings.validate()?;
        let motors = MotorModel::new(settings.motor)?;
        Ok(Self {
            robot,
            motors,
            settings,
        })
    }

    /// The robot model.
    pub fn robot(&self) -> &Robot {
        &self.robot
    }

    /// The validated motor model used for the limits.
    pub fn motors(&self) -> &MotorModel {
        &self.motors
    }

    /// The settings.
    pub fn settings(&self) -> &ControllerSettings {
        &self.settings
    }

    /// One control step (run at 1 kHz): the torques for `reference` at the measured `state`,
    /// with `offsets` applied only if `phase` is [`Phase::Contact`].
    ///
    /// # Errors
    /// [`crate::Error::NonFinite`] if any input is NaN or infinite (checked before anything is
    /// computed).
    pub fn compute(
        &self,
        reference: &ReferenceSample,
        state: &JointState,
        offsets: Option<&FootOffsets>,
        phase: Phase,
    ) -> Result<ControlOutput> {
        reference.check_finite()?;
        state.check_finite()?;
        if let Some(o) = offsets {
            o.check_finite()?;
        }
        let active = phase == Phase::Contact && offsets.is_some();
        let (offsets, offsets_clipped) = match offsets {
            Some(o) if active => o.clipped(self.settings.max_offset_m),
            _ => (FootOffsets::zero(), false),
        };

        let kp = self.settings.joint.kp_nm_per_rad;
        let kd = self.settings.joint.kd_nm_s_per_rad;
        let kp_c = self.settings.cartesian.kp_n_per_m;
        let kd_c = self.settings.cartesian.kd_n_s_per_m;
        let cartesian = self.settings.cartesian_enabled;

        let zero = [0.0; NUM_JOINTS];
        let mut terms = TorqueTerms {
            feedforward_nm: zero,
            cartesian_nm: zero,
            rl_cartesian_nm: zero,
            rl_joint_nm: zero,
        };
        let mut joint_offset_rad = zero;
        let mut foot_pos = [Vector3::zeros(); NUM_LEGS];
        let mut foot_vel = [Vector3::zeros(); NUM_LEGS];

        for i in 0..NUM_JOINTS {
            terms.feedforward_nm[i] = kp * (reference.q_rad[i] - state.q_rad[i])
                + kd * (reference.qdot_rad_s[i] - state.qdot_rad_s[i])
                + reference.torque_nm[i];
        }
        for leg in Leg::ALL {
            let l = leg.index();
            let (p, jac) = self
                .robot
                .foot_position_and_jacobian(leg, &leg.of(&state.q_rad));
            let v = jac * Vector3::from(leg.of(&state.qdot_rad_s));
            foot_pos[l] = p;
            foot_vel[l] = v;
            if cartesian {
                let force = (reference.foot_pos_trunk_m[l] - p) * kp_c
                    + (reference.foot_vel_trunk_m_s[l] - v) * kd_c;
                put(&mut terms.cartesian_nm, leg, &(jac.transpose() * force));
            }
            if active {
                let dp = offsets.offset_m[l];
                if cartesian {
                    put(
                        &mut terms.rl_cartesian_nm,
                        leg,
                        &(jac.transpose() * (dp * kp_c)),
                    );
                }
                let jac_d = self.robot.foot_jacobian(leg, &leg.of(&reference.q_rad));
                let dq = self.joint_offset(&jac_d, &dp);
                put(&mut joint_offset_rad, leg, &dq);
                put(&mut terms.rl_joint_nm, leg, &(dq * kp));
            }
        }

        let torque_nm: [f64; NUM_JOINTS] = std::array::from_fn(|i| {
            let tau_opt = terms.cartesian_nm[i] + terms.feedforward_nm[i];
            tau_opt + terms.rl_cartesian_nm[i] + terms.rl_joint_nm[i]
        });
        let mut torque_nm = torque_nm;
        let requested_torque_nm = torque_nm;
        let limits =
            self.motors
                .apply(self.settings.limit_mode, &mut torque_nm, &state.qdot_rad_s)?;
        Ok(ControlOutput {
            torque_nm,
            requested_torque_nm,
            terms,
            offsets_active: active,
            offsets,
            offsets_clipped,
            joint_offset_rad,
            foot_pos_trunk_m: foot_pos,
            foot_vel_trunk_m_s: foot_vel,
            limits,
        })
    }

    /// `Delta q` for one leg from `Delta p`, with `jac_d = J(q_d)` (rad).
    pub fn joint_offset(&self, jac_d: &Matrix3<f64>, dp: &Vector3<f64>) -> Vector3<f64> {
        match self.settings.joint_offset_map {
            JointOffsetMap::DampedInverse => {
                let lambda = self.settings.joint_offset_damping_m;
                let gram = jac_d * jac_d.transpose() + Matrix3::identity() * (lambda * lambda);
                // SPD for lambda > 0 (validated), so Cholesky cannot fail for finite J.
                match gram.cholesky() {
                    Some(c) => jac_d.transpose() * c.solve(dp),
                    None => Vector3::zeros(),
                }
            }
            JointOffsetMap::Transpose => jac_d.transpose() * dp,
            JointOffsetMap::None => Vector3::zeros(),
        }
    }
}

fn put(out: &mut [f64; NUM_JOINTS], leg: Leg, v: &Vector3<f64>) {
    let i = 3 * leg.index();
    out[i] = v[0];
    out[i + 1] = v[1];
    out[i + 2] = v[2];
}
