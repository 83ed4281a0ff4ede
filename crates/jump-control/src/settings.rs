//! [`ControllerSettings`]: gains, offset bound, joint-offset map and motor-limit mode; and
//! [`LandingSettings`], the landing controller's gains and hold.

pub use a1_model::JointGains;
use motor_limits::{LimitMode, MotorParams};
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};

/// The paper's two joint gain sets by name (`high`, `low`; kebab-case in configs and on the
/// command line).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum GainPreset {
    /// `high`: [`JointGains::HIGH`], Kp 300, Kd 3.
    #[default]
    High,
    /// `low`: [`JointGains::LOW`], Kp 100, Kd 2.
    Low,
}

impl GainPreset {
    /// Both sets.
    pub const ALL: [GainPreset; 2] = [Self::High, Self::Low];

    /// The name: the serde name, the [`std::fmt::Display`] and what [`str::parse`] takes.
    pub fn name(self) -> &'static str {
        match self {
            Self::High => "high",
            Self::Low => "low",
        }
    }

    /// This set's joint gains for `robot` (its `robot.toml`'s `[gains]`).
    pub fn joint_of(self, robot: &a1_model::RobotDescription) -> JointGains {
        match self {
            Self::High => robot.gains.high,
            Self::Low => robot.gains.low,
        }
    }

    /// The paper's joint gains of this set (the A1's; [`GainPreset::joint_of`] for a robot).
    pub fn joint(self) -> JointGains {
        match self {
            Self::High => JointGains::HIGH,
            Self::Low => JointGains::LOW,
        }
    }
}

impl std::fmt::Display for GainPreset {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for GainPreset {
    type Err = Error;

    /// Parses a name of [`GainPreset::name`].
    ///
    /// # Errors
    /// [`Error::UnknownGainPreset`] listing the valid names.
    fn from_str(s: &str) -> Result<Self> {
        Self::ALL
            .into_iter()
            .find(|g| g.name() == s)
            .ok_or_else(|| Error::UnknownGainPreset {
                name: s.to_owned(),
                known: Self::ALL.map(Self::name).join(", "),
            })
    }
}

/// Diagonal Cartesian (foot) PD gains, the same on x, y, z for all four feet.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct CartesianGains {
    /// Proportional gain (N / m).
    pub kp_n_per_m: f64,
    /// Derivative gain (N s / m).
    pub kd_n_s_per_m: f64,
}

impl CartesianGains {
    /// The paper's Cartesian gains: Kp 500, Kd 10.
    pub const PAPER: CartesianGains = CartesianGains {
        kp_n_per_m: 500.0,
        kd_n_s_per_m: 10.0,
    };
}

impl Default for CartesianGains {
    fn default() -> Self {
        Self::PAPER
    }
}

/// How a Cartesian foot offset `Delta p` becomes the joint offset `Delta q` (kebab-case).
///
/// The default is the paper's Sec. III-A, `Delta q = J(q_d)^T Delta p`. Read as a displacement
/// map it has units of m^2/rad, and near a straight leg (lift-off) it is small: the joint PD then
/// adds about `Kp_joint |J| |Delta p|`, 0.3 N m for a 5 mm offset with the high gains. The
/// damped inverse `J^T (J J^T + lambda^2 I)^-1 Delta p` is the first-order inverse kinematics
/// (the joint move that shifts the foot by `Delta p`); near a straight leg it asks for 18-25 N m
/// for the same 5 mm, 3-75x the paper's authority, so exploration noise alone wrecks the jumps
/// (100 ideal episodes with per-step random offsets of 4.5 mm: -185.5 with the inverse, 85.4
/// with the transpose, 92.8 without offsets; `docs/decisions/joint-offset-map.md`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum JointOffsetMap {
    /// `transpose` (default): the paper's `Delta q = J(q_d)^T Delta p`.
    #[default]
    Transpose,
    /// `damped-inverse`: `Delta q = J^T (J J^T + lambda^2 I)^{-1} Delta p` at `q_d` (a named
    /// departure: the first-order inverse kinematics).
    DampedInverse,
    /// `none`: no joint offset; the joint PD keeps pulling towards `q_d`.
    None,
}

/// Tunables of [`crate::TrackingController`].
///
/// Defaults: the paper's high joint gains, Cartesian Kp 500 / Kd 10, offsets bounded to
/// ±0.05 m, the paper's transpose joint offsets, and both motor limits on the A1 motors.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ControllerSettings {
    /// Joint PD gains.
    pub joint: JointGains,
    /// Cartesian PD gains.
    pub cartesian: CartesianGains,
    /// Whether the Cartesian PD term (and the Cartesian offset term) is used. Off for the
    /// joint-PD-only landing controller.
    pub cartesian_enabled: bool,
    /// Each component of a foot offset is clipped to `±max_offset_m` (m). The paper: 0.05.
    pub max_offset_m: f64,
    /// How foot offsets become joint offsets.
    pub joint_offset_map: JointOffsetMap,
    /// Damping `lambda` of [`JointOffsetMap::DampedInverse`] (m/rad): the joint offset is at
    /// most `|Delta p| / (2 lambda)`. Well below the A1's leg Jacobian's singular values in the
    /// jump poses (about 0.1 to 0.4 m/rad), so it is nearly the exact inverse there.
    pub joint_offset_damping_m: f64,
    /// Which motor limits the output goes through.
    pub limit_mode: LimitMode,
    /// Motor and battery constants for the limits.
    pub motor: MotorParams,
}

impl ControllerSettings {
    /// The paper's "high" joint gains (Kp 300, Kd 3) with the Cartesian PD (the default).
    pub fn high_gains() -> Self {
        Self {
            joint: JointGains::HIGH,
            cartesian: CartesianGains::PAPER,
            cartesian_enabled: true,
            max_offset_m: 0.05,
            joint_offset_map: JointOffsetMap::Transpose,
            joint_offset_damping_m: 0.02,
            limit_mode: LimitMode::VoltageAndPower,
            motor: MotorParams::a1(),
        }
    }

    /// The defaults for `robot`: its motor constants and its high joint gains (the A1's equal
    /// [`ControllerSettings::high_gains`]).
    pub fn for_robot(robot: &a1_model::RobotFolder) -> Self {
        let d = robot.description();
        Self {
            joint: d.gains.high,
            motor: d.motor,
            ..Self::high_gains()
        }
    }

    /// The paper's "low" joint gains (Kp 100, Kd 2) with the Cartesian PD.
    pub fn low_gains() -> Self {
        Self {
            joint: JointGains::LOW,
            ..Self::high_gains()
        }
    }

    /// Joint-PD-only landing controller with the lab's gains (Kp 5, Kd 1), no Cartesian PD:
    /// [`LandingSettings::lab`] over the high gains.
    pub fn landing() -> Self {
        LandingSettings::lab().controller_settings(&Self::high_gains())
    }

    /// Checks gains (finite, `>= 0`), the offset bound (finite, `>= 0`), the damping (finite,
    /// `> 0`) and the motor constants.
    ///
    /// # Errors
    /// [`Error::InvalidSetting`] naming the field, or [`Error::MotorLimits`].
    pub fn validate(&self) -> Result<()> {
        let nonneg = [
            ("joint.kp_nm_per_rad", self.joint.kp_nm_per_rad),
            ("joint.kd_nm_s_per_rad", self.joint.kd_nm_s_per_rad),
            ("cartesian.kp_n_per_m", self.cartesian.kp_n_per_m),
            ("cartesian.kd_n_s_per_m", self.cartesian.kd_n_s_per_m),
            ("max_offset_m", self.max_offset_m),
        ];
        for (name, value) in nonneg {
            if !(value.is_finite() && value >= 0.0) {
                return Err(Error::InvalidSetting {
                    name,
                    requirement: "finite and >= 0",
                    value,
                });
            }
        }
        let d = self.joint_offset_damping_m;
        if !(d.is_finite() && d > 0.0) {
            return Err(Error::InvalidSetting {
                name: "joint_offset_damping_m",
                requirement: "finite and > 0",
                value: d,
            });
        }
        self.motor.validate()?;
        Ok(())
    }
}

/// The landing controller: a joint PD that holds the landing pose after the trajectory ends
/// ([`LandingSettings::controller_settings`]), as jump-env's episodes and model-gap's jump
/// recordings run it.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct LandingSettings {
    /// Stiffness (N m/rad). Default 100; the lab's code uses 5.
    pub kp_nm_per_rad: f64,
    /// Damping (N m s/rad). Default 4; the lab's code uses 1. The damping is applied
    /// explicitly at the 1 kHz control rate, so it must stay below about 2 I / dt for the
    /// lightest joint inertia I it acts on: an unloaded calf in the air. With 200 / 10
    /// the rear calves oscillated at 500 Hz through the whole hold (447 zigzags of
    /// more than 1 rad/s in 501 ticks after a 0.5 m jump, ±40 N m) and the feet skittered
    /// 3-7 cm over the ground. Kd 4 leaves one. With Kd at most 5 the stiffness must stay low
    /// for the body's bounce to be damped; over the 13-jump library (ideal, one episode each,
    /// high gains) 100 / 4 landed 12 within 5 cm (200 / 10: 10; 200 / 4: 5; 120 / 5: 11;
    /// 80 / 3: 12), mean reward 91.4 (200 / 10: 93.0). See `docs/decisions/tracking-fidelity.md`.
    pub kd_nm_s_per_rad: f64,
    /// How long the landing controller holds the robot before the reward is taken (s).
    pub settle_s: f64,
}

impl Default for LandingSettings {
    fn default() -> Self {
        Self {
            kp_nm_per_rad: 100.0,
            kd_nm_s_per_rad: 4.0,
            settle_s: 0.5,
        }
    }
}

impl LandingSettings {
    /// The defaults with `robot`'s landing gains (`[gains.landing]`; the A1's equal
    /// [`Default`]).
    pub fn for_robot(robot: &a1_model::RobotFolder) -> Self {
        let g = robot.description().gains.landing;
        Self {
            kp_nm_per_rad: g.kp_nm_per_rad,
            kd_nm_s_per_rad: g.kd_nm_s_per_rad,
            ..Self::default()
        }
    }

    /// The lab's landing gains ([`JointGains::LANDING`]: Kp 5, Kd 1).
    pub fn lab() -> Self {
        Self {
            kp_nm_per_rad: JointGains::LANDING.kp_nm_per_rad,
            kd_nm_s_per_rad: JointGains::LANDING.kd_nm_s_per_rad,
            ..Self::default()
        }
    }

    /// The settings of the landing controller of a jump tracked with `tracking`: the same limit
    /// mode, motors and offset settings, the joint PD with these gains, no Cartesian PD.
    pub fn controller_settings(&self, tracking: &ControllerSettings) -> ControllerSettings {
        let mut landing = *tracking;
        landing.cartesian_enabled = false;
        landing.joint.kp_nm_per_rad = self.kp_nm_per_rad;
        landing.joint.kd_nm_s_per_rad = self.kd_nm_s_per_rad;
        landing
    }
}

impl Default for ControllerSettings {
    fn default() -> Self {
        Self::high_gains()
    }
}
