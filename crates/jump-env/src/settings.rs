//! Tunables of the jump environment.

use jump_control::ControllerSettings;
pub use jump_control::LandingSettings;
use motor_limits::{LimitMode, MotorParams};
use serde::{Deserialize, Serialize};
use sim_mujoco::SceneSettings;

use crate::error::{Error, Result};
use crate::noise::NoiseSettings;

/// When the terminal reward is taken (kebab-case).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum RewardTiming {
    /// `trajectory-end` (default, the paper's "sparse, single reward at the end of the jumping
    /// trajectory"): at the reference's last sample, the planned touchdown. The landing hold
    /// still runs afterwards for the report's landing metrics.
    #[default]
    TrajectoryEnd,
    /// `after-landing-hold`: after the landing controller has held the robot for
    /// `landing.settle_s` (a named departure: it scores where the robot comes to rest).
    AfterLandingHold,
}

/// The orientation distance in the reward `w (1 - |p - p_N| - d(R, R_N))` (kebab-case).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum OrientationError {
    /// `geodesic` (default): the rotation angle between the trunk's orientation and the goal's,
    /// in `[0, pi]`. For small errors it equals the paper's Euler norm to first order (both are
    /// the length of the rotation vector); it stays bounded for a flipped trunk, where the Euler
    /// angles jump to about ±pi in roll and yaw (norm up to about 4.7 rad).
    #[default]
    Geodesic,
    /// `euler-norm`: the paper's `|(phi, theta - theta_N, psi)|` with roll, pitch and yaw in
    /// nalgebra's Z-Y-X convention; unbounded in practice (a flip costs about 3.8 w).
    EulerNorm,
}

/// When an episode counts as landed: decided up front and kept.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SuccessCriteria {
    /// Largest body position error to the goal (m).
    pub max_position_error_m: f64,
    /// Largest |roll| and |pitch| at the end (deg).
    pub max_tilt_deg: f64,
}

impl Default for SuccessCriteria {
    fn default() -> Self {
        Self {
            max_position_error_m: 0.05,
            max_tilt_deg: 10.0,
        }
    }
}

/// How the simulated motors differ from what the controller believes: the actuator side of
/// "plant vs model" (the corrected model of `jumpctl gap` fills it). Applied to the commanded
/// torque in this order: delay, the plant limits (`EnvSettings::plant_limits`) with `motor`,
/// then `strength`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct PlantActuation {
    /// Transport delay between command and torque (s), linearly interpolated between ticks.
    pub delay_s: f64,
    /// Torque-constant error: applied torque = `strength` x command.
    pub strength: f64,
    /// Motor and battery constants of the plant's limits; `None`: the controller's.
    pub motor: Option<MotorParams>,
}

impl Default for PlantActuation {
    fn default() -> Self {
        Self {
            delay_s: 0.0,
            strength: 1.0,
            motor: None,
        }
    }
}

impl PlantActuation {
    /// True when the plant is the ideal actuator (no delay, exact strength, same motors).
    pub fn is_ideal(&self) -> bool {
        self.delay_s == 0.0 && self.strength == 1.0 && self.motor.is_none()
    }
}

/// All settings of [`crate::JumpEnv`].
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct EnvSettings {
    /// The tracking controller: gains, offset bound, and the motor-limit mode the controller
    /// (and the policy) is trained with.
    pub controller: ControllerSettings,
    /// The landing controller.
    pub landing: LandingSettings,
    /// Per-episode noise.
    pub noise: NoiseSettings,
    /// The nominal physics of the scene (blocks and platform are added per episode).
    pub scene: SceneSettings,
    /// "Plant vs model": when set, the simulated motors obey these limits as physics, whatever
    /// the controller believes (the stand-in for hardware in the sim-to-real ablation).
    pub plant_limits: Option<LimitMode>,
    /// Actuator effects of the plant (delay, strength, its own motor constants).
    pub plant_actuation: PlantActuation,
    /// Time the robot settles on the ground (blocks) holding the first reference sample before
    /// the trajectory starts (s).
    pub pre_settle_s: f64,
    /// Physics steps per policy step: 20 at 1 kHz is the paper's 50 Hz.
    pub physics_steps_per_action: usize,
    /// `false` (default, the paper's zero-order hold): each policy step's offsets act unchanged
    /// for its `physics_steps_per_action` ticks. `true`: they ramp linearly at 1 kHz from the
    /// previous step's offsets (zero at the first step) to the new ones over the step, so the
    /// foot targets, and with the joint gains the torques, have no 50 Hz jumps.
    pub ramp_offsets: bool,
    /// Terminal reward weight `w` (paper: 100).
    pub reward_weight: f64,
    /// When the terminal reward is taken.
    pub reward_timing: RewardTiming,
    /// The orientation distance of the reward.
    pub orientation_error: OrientationError,
    /// Joint gains at the start of the pre-settle as a fraction of the controller's; they ramp
    /// linearly to the full gains over the first half of `pre_settle_s` and stay there. Below 1
    /// the legs give under the trunk's weight as the robot comes down on uneven blocks, so it
    /// settles on all its feet where stiff legs would rock onto a diagonal pair (1 = stiff).
    pub settle_gain_start: f64,
    /// A start whose trunk is tilted more than this from level after the pre-settle (rad) is
    /// rejected: the noise is drawn anew from the episode's random stream (counted in the
    /// report's `start_redraws`). The lab's code rejects starts beyond 0.5 rad.
    pub max_start_tilt_rad: f64,
    /// When an episode counts as landed.
    pub success: SuccessCriteria,
}

impl Default for EnvSettings {
    fn default() -> Self {
        Self {
            controller: ControllerSettings::high_gains(),
            landing: LandingSettings::default(),
            noise: NoiseSettings::default(),
            scene: SceneSettings::default(),
            plant_limits: None,
            plant_actuation: PlantActuation::default(),
            pre_settle_s: 0.3,
            physics_steps_per_action: 20,
            ramp_offsets: false,
            reward_weight: 100.0,
            reward_timing: RewardTiming::TrajectoryEnd,
            orientation_error: OrientationError::Geodesic,
            settle_gain_start: 0.3,
            max_start_tilt_rad: 0.5,
            success: SuccessCriteria::default(),
        }
    }
}

impl EnvSettings {
    /// The defaults for `robot`: its motor constants for the controller (and so the plant), its
    /// high joint gains and its landing gains.
    pub fn for_robot(robot: &a1_model::RobotFolder) -> Self {
        Self {
            controller: ControllerSettings::for_robot(robot),
            landing: LandingSettings::for_robot(robot),
            ..Self::default()
        }
    }

    /// Checks every field.
    ///
    /// # Errors
    /// [`Error::InvalidSetting`] naming the field.
    pub fn validate(&self) -> Result<()> {
        let bad =
            |field: &'static str, reason: String| Err(Error::InvalidSetting { field, reason });
        self.noise.validate()?;
        self.scene.validate().map_err(Error::Sim)?;
        if self.scene.timestep_s != 0.001 {
            return bad(
                "scene.timestep_s",
                format!(
                    "{} s: the env runs control and physics in lockstep at 1 kHz (0.001 s)",
                    self.scene.timestep_s
                ),
            );
        }
        self.controller.validate().map_err(Error::Control)?;
        let a = &self.plant_actuation;
        if !(a.delay_s.is_finite() && (0.0..=0.1).contains(&a.delay_s)) {
            return bad(
                "plant_actuation.delay_s",
                format!("{} is not in [0, 0.1] s", a.delay_s),
            );
        }
        if !(a.strength.is_finite() && a.strength > 0.0) {
            return bad(
                "plant_actuation.strength",
                format!("{} must be > 0", a.strength),
            );
        }
        if let Some(m) = &a.motor {
            m.validate().map_err(Error::Limits)?;
        }
        let l = &self.landing;
        if ![l.kp_nm_per_rad, l.kd_nm_s_per_rad, l.settle_s]
            .iter()
            .all(|v| v.is_finite() && *v >= 0.0)
        {
            return bad("landing", format!("{l:?} must be finite and >= 0"));
        }
        if !(self.pre_settle_s.is_finite() && self.pre_settle_s >= 0.0) {
            return bad(
                "pre_settle_s",
                format!("{} must be finite and >= 0", self.pre_settle_s),
            );
        }
        if self.physics_steps_per_action == 0 {
            return bad("physics_steps_per_action", "must be >= 1".into());
        }
        if !(self.settle_gain_start.is_finite() && (0.0..=1.0).contains(&self.settle_gain_start)) {
            return bad(
                "settle_gain_start",
                format!("{} is not in [0, 1]", self.settle_gain_start),
            );
        }
        if !(self.max_start_tilt_rad.is_finite()
            && self.max_start_tilt_rad > 0.0
            && self.max_start_tilt_rad <= std::f64::consts::PI)
        {
            return bad(
                "max_start_tilt_rad",
                format!("{} is not in (0, pi]", self.max_start_tilt_rad),
            );
        }
        if !(self.reward_weight.is_finite() && self.reward_weight > 0.0) {
            return bad(
                "reward_weight",
                format!("{} must be > 0", self.reward_weight),
            );
        }
        Ok(())
    }
}
