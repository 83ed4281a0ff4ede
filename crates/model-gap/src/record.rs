//! Making measured logs from simulated runs: a controller drives a [`Plant`] (possibly with
//! hidden effects) from noisy measurements, and every control tick is logged in the
//! measured-log format with the noisy state and the exact commanded torques.
//!
//! Protocols (see the crate README for why each exists):
//! - `stand`: hold the home pose (joint PD).
//! - `sweep` (default): a chirp (0.5 -> 3 Hz) of every joint kind at once around the home pose,
//!   joint PD, feet on the ground: hips in phase (lateral sway), thighs front/rear in anti-phase
//!   (the feet are pushed apart and together, so the ground takes internal forces and low
//!   friction shows as slip), calves in phase (squat).
//! - `mixed`: the sweep for half the time, then a faster one (experimental: tips over).
//! - `jump` ([`record_jump`]): a jump-trajopt trajectory tracked by the paper's
//!   [`jump_control::TrackingController`] (contact phases with `Phase::Contact`, flight with
//!   `Phase::Flight`), then a joint-PD landing hold, as in jump-env's episodes.

use std::path::Path;

use a1_model::{JointKind, NUM_JOINTS, Robot};
use jump_control::{
    ControllerSettings, JointState, JumpReference, LandingSettings, Phase, ReferenceSample,
    TrackingController,
};
use motor_limits::LimitMode;
use nalgebra::{UnitQuaternion, Vector3};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use serde::{Deserialize, Serialize};
use sim_mujoco::{InitialState, RobotState, SceneSettings};

use crate::effects::Effects;
use crate::error::{Error, Result};
use crate::log::{MeasuredLog, Sample};
use crate::plant::{Plant, PlantSim};

/// What motion to record.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Protocol {
    /// Hold the home pose.
    Stand,
    /// Chirp of every joint kind around the home pose, feet on the ground.
    #[default]
    Sweep,
    /// The sweep, then a faster sweep (0.5 -> 5 Hz, larger calf motion): reaches higher joint
    /// speeds and torques. Experimental: the robot tips over after about 3 s of the fast part.
    Mixed,
    /// A jump trajectory tracked by the tracking controller, then a landing hold
    /// ([`record_jump`]; needs a trajectory).
    Jump,
}

impl Protocol {
    /// Every protocol.
    pub const ALL: [Protocol; 4] = [Self::Stand, Self::Sweep, Self::Mixed, Self::Jump];

    /// The kebab-case name: the serde name, the [`std::fmt::Display`] and what [`str::parse`]
    /// takes.
    pub fn name(self) -> &'static str {
        match self {
            Self::Stand => "stand",
            Self::Sweep => "sweep",
            Self::Mixed => "mixed",
            Self::Jump => "jump",
        }
    }
}

impl std::fmt::Display for Protocol {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl std::str::FromStr for Protocol {
    type Err = Error;

    /// Parses a name of [`Protocol::name`].
    ///
    /// # Errors
    /// [`Error::InvalidSetting`] (field `protocol`) listing the valid names.
    fn from_str(s: &str) -> Result<Self> {
        Self::ALL
            .into_iter()
            .find(|p| p.name() == s)
            .ok_or_else(|| Error::InvalidSetting {
                field: "protocol",
                reason: format!(
                    "{s:?}: expected one of {}",
                    Self::ALL.map(Self::name).join(", ")
                ),
            })
    }
}

/// Standard deviations of the white Gaussian sensor noise added to the logged state (the
/// controller sees the same noisy values).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SensorNoise {
    /// Joint positions (rad).
    pub q_rad: f64,
    /// Joint velocities (rad/s).
    pub qd_rad_s: f64,
    /// Base position (m).
    pub base_pos_m: f64,
    /// Base orientation (rad, small rotation about a random axis).
    pub orientation_rad: f64,
    /// Base linear velocity (m/s).
    pub lin_vel_m_s: f64,
    /// Gyro (rad/s).
    pub ang_vel_rad_s: f64,
}

impl Default for SensorNoise {
    fn default() -> Self {
        Self {
            q_rad: 2.0e-4,
            qd_rad_s: 0.02,
            base_pos_m: 1.0e-3,
            orientation_rad: 1.0e-3,
            lin_vel_m_s: 0.01,
            ang_vel_rad_s: 0.01,
        }
    }
}

impl SensorNoise {
    /// No noise.
    pub fn none() -> Self {
        Self::scaled(0.0)
    }

    /// The default levels times `k`.
    pub fn scaled(k: f64) -> Self {
        let d = Self::default();
        Self {
            q_rad: d.q_rad * k,
            qd_rad_s: d.qd_rad_s * k,
            base_pos_m: d.base_pos_m * k,
            orientation_rad: d.orientation_rad * k,
            lin_vel_m_s: d.lin_vel_m_s * k,
            ang_vel_rad_s: d.ang_vel_rad_s * k,
        }
    }
}

/// Settings of the `jump` protocol.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct JumpRecordSettings {
    /// The tracking controller. Default: the paper's high gains with the controller's limit
    /// mode `saturate` (torque clip only), so that a hidden voltage or power limit of the plant
    /// is not already respected by the commands; `voltage-and-power` makes the controller
    /// believe the limits of its `motor` (the robot's with [`JumpRecordSettings::for_robot`]),
    /// as in jump-env.
    pub controller: ControllerSettings,
    /// The joint-PD landing hold after the trajectory (the landing controller of jump-env's
    /// episodes).
    pub landing: LandingSettings,
    /// Unlogged settling on the ground holding the first sample (s).
    pub pre_settle_s: f64,
    /// Logged hold of the first sample before the trajectory starts (s).
    pub lead_in_s: f64,
    /// Logged landing hold after the trajectory ends (s).
    pub landing_hold_s: f64,
    /// Jumps per log (at least 1). Jump `i` is recorded with seed `seed + i` and lead-in
    /// `lead_in_s + jump_stagger_s * i`, each from the reference's start pose, and the
    /// recordings are joined with [`MeasuredLog::concat`] (a 1 s gap in time between them, so
    /// no comparison window crosses from one to the next). A limit that binds for a few tens of
    /// milliseconds per jump then binds in several windows, which the split shares between the
    /// fit and the held-out windows.
    pub jumps: usize,
    /// Extra lead-in of each further jump (s), so the jumps fall differently on the window
    /// grid.
    pub jump_stagger_s: f64,
}

impl Default for JumpRecordSettings {
    fn default() -> Self {
        Self {
            controller: ControllerSettings {
                limit_mode: LimitMode::Saturate,
                ..ControllerSettings::high_gains()
            },
            landing: LandingSettings::default(),
            pre_settle_s: 0.1,
            lead_in_s: 0.2,
            landing_hold_s: 0.8,
            jumps: 1,
            jump_stagger_s: 0.05,
        }
    }
}

impl JumpRecordSettings {
    /// The defaults for `robot`: its motor constants for the controller, its high joint gains
    /// and its landing gains (the A1's equal [`Default`]).
    pub fn for_robot(robot: &a1_model::RobotFolder) -> Self {
        Self {
            controller: ControllerSettings {
                limit_mode: LimitMode::Saturate,
                ..ControllerSettings::for_robot(robot)
            },
            landing: LandingSettings::for_robot(robot),
            ..Self::default()
        }
    }
}

/// Settings of a recording.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RecordSettings {
    /// The motion.
    pub protocol: Protocol,
    /// Duration (s) of the `stand`, `sweep` and `mixed` protocols (a jump lasts as long as its
    /// trajectory plus the lead-in and the landing hold), in `(0, MAX_RECORD_DURATION_S]`.
    pub duration_s: f64,
    /// Joint PD stiffness (N m/rad) of the `stand`/`sweep`/`mixed` controller.
    pub kp_nm_per_rad: f64,
    /// Joint PD damping (N m s/rad).
    pub kd_nm_s_per_rad: f64,
    /// Control and log rate (Hz): the controller runs and a row is logged at this rate, the
    /// command held between rows. Must divide the simulator rate (1 / `scene.timestep_s`).
    pub log_rate_hz: f64,
    /// Whether the log holds the optional foot-contact columns.
    pub log_contacts: bool,
    /// Sensor noise.
    pub noise: SensorNoise,
    /// Seed of the noise.
    pub seed: u64,
    /// Nominal scene (time step, ...) under the hidden effects.
    pub scene: SceneSettings,
    /// The `jump` protocol.
    pub jump: JumpRecordSettings,
    /// A robot hung on a stand (`stand`, `sweep` and `mixed` only): the trunk is held fixed
    /// ([`SceneSettings::fixed_base`]) at [`FIXED_BASE_HEIGHT_M`], feet in the air, and the log
    /// says `# base=fixed`.
    pub fixed_base: bool,
}

/// Trunk height of a fixed-base recording (m): the A1's legs reach about 0.4 m below the
/// trunk, so the feet stay clear of the ground.
pub const FIXED_BASE_HEIGHT_M: f64 = 0.6;

impl Default for RecordSettings {
    fn default() -> Self {
        Self {
            protocol: Protocol::Sweep,
            duration_s: 4.0,
            kp_nm_per_rad: 100.0,
            kd_nm_s_per_rad: 2.0,
            log_rate_hz: 1000.0,
            log_contacts: true,
            noise: SensorNoise::default(),
            seed: 0,
            scene: SceneSettings::default(),
            jump: JumpRecordSettings::default(),
            fixed_base: false,
        }
    }
}

/// Joint targets (position, velocity) and PD gain multiplier of `protocol` at time `t_s`.
fn targets(
    protocol: Protocol,
    robot: &Robot,
    t_s: f64,
    duration_s: f64,
) -> ([f64; NUM_JOINTS], [f64; NUM_JOINTS], f64) {
    let home = robot.home_pose();
    let sweep_end = match protocol {
        Protocol::Stand | Protocol::Jump => return (home, [0.0; NUM_JOINTS], 1.0),
        Protocol::Sweep => duration_s,
        Protocol::Mixed => 0.5 * duration_s,
    };
    if t_s < sweep_end || protocol == Protocol::Sweep {
        sweep_targets(robot, t_s.min(sweep_end), sweep_end, 3.0, 1.0)
    } else {
        sweep_targets(robot, t_s - sweep_end, duration_s - sweep_end, 5.0, 1.6)
    }
}

fn sweep_targets(
    robot: &Robot,
    t: f64,
    len: f64,
    f1: f64,
    calf_gain: f64,
) -> ([f64; NUM_JOINTS], [f64; NUM_JOINTS], f64) {
    let f0 = 0.5;
    let tau = std::f64::consts::TAU;
    let phase = tau * (f0 * t + (f1 - f0) * t * t / (2.0 * len));
    let omega = tau * (f0 + (f1 - f0) * t / len);
    // Fade in over 0.3 s so the start is at rest.
    let ramp = (t / 0.3).min(1.0);
    let mut q = robot.home_pose();
    let mut qd = [0.0; NUM_JOINTS];
    for id in a1_model::JointId::ALL {
        let i = id.index();
        let (amp, mult, off) = match id.kind {
            JointKind::Hip => (0.08, 1.0, 0.0),
            JointKind::Thigh => (if id.leg.is_front() { 0.15 } else { -0.15 }, 1.3, 0.7),
            JointKind::Calf => (-0.25 * calf_gain, 0.7, 1.9),
        };
        q[i] += ramp * amp * (mult * phase + off).sin();
        qd[i] = ramp * amp * mult * omega * (mult * phase + off).cos();
    }
    (q, qd, 1.0)
}

/// Adds sensor noise to a true state.
struct Noiser {
    rng: ChaCha8Rng,
    noise: SensorNoise,
}

impl Noiser {
    fn gauss(&mut self, sigma: f64) -> f64 {
        if sigma > 0.0 {
            Normal::new(0.0, sigma)
                .map(|n| n.sample(&mut self.rng))
                .unwrap_or(0.0)
        } else {
            0.0
        }
    }

    fn measure(&mut self, s: &RobotState) -> Sample {
        let n = self.noise.clone();
        let mut out = Sample::at_rest(s.time_s, [0.0; 3], [0.0; NUM_JOINTS]);
        for j in 0..NUM_JOINTS {
            out.q_rad[j] = s.q[j] + self.gauss(n.q_rad);
            out.qd_rad_s[j] = s.qdot[j] + self.gauss(n.qd_rad_s);
        }
        for k in 0..3 {
            out.base_pos_m[k] = s.base_pos_world[k] + self.gauss(n.base_pos_m);
            out.base_lin_vel_m_s[k] = s.base_lin_vel_world[k] + self.gauss(n.lin_vel_m_s);
            out.base_ang_vel_rad_s[k] = s.base_ang_vel_body[k] + self.gauss(n.ang_vel_rad_s);
        }
        let dr = Vector3::new(
            self.gauss(n.orientation_rad),
            self.gauss(n.orientation_rad),
            self.gauss(n.orientation_rad),
        );
        let q = s.base_quat * UnitQuaternion::from_scaled_axis(dr);
        out.base_quat_wxyz = [q.w, q.i, q.j, q.k];
        out.foot_contact = Some(s.foot_contact);
        out
    }
}

/// The exact state as a sample (no noise), for unlogged settling.
fn exact(s: &RobotState) -> Sample {
    let mut out = Sample::at_rest(s.time_s, [0.0; 3], s.q);
    out.qd_rad_s = s.qdot;
    let q = s.base_quat;
    out.base_quat_wxyz = [q.w, q.i, q.j, q.k];
    out
}

/// Simulator steps per logged tick for `settings`.
fn substeps(settings: &RecordSettings) -> Result<usize> {
    let r = settings.log_rate_hz;
    let ratio = 1.0 / (r * settings.scene.timestep_s);
    let n = ratio.round();
    if !(r.is_finite() && r > 0.0 && n >= 1.0 && (ratio - n).abs() < 1e-6) {
        return Err(Error::InvalidSetting {
            field: "log_rate_hz",
            reason: format!(
                "{r} Hz does not divide the simulator rate {} Hz",
                1.0 / settings.scene.timestep_s
            ),
        });
    }
    Ok(n as usize)
}

/// Who decides the command of a tick: `Some(k)` for logged tick `k` at time `k / rate`, `None`
/// for unlogged settling.
type Control<'a> = dyn FnMut(Option<usize>, &Sample) -> Result<[f64; NUM_JOINTS]> + 'a;

/// Runs `settle` unlogged ticks then `ticks + 1` logged ones.
fn run(
    settings: &RecordSettings,
    sim: &mut PlantSim,
    settle: usize,
    ticks: usize,
    control: &mut Control<'_>,
) -> Result<MeasuredLog> {
    let sub = substeps(settings)?;
    let dt = 1.0 / settings.log_rate_hz;
    for _ in 0..settle {
        let cmd = control(None, &exact(sim.state()))?;
        for _ in 0..sub {
            sim.step(&cmd)?;
        }
    }
    let mut noiser = Noiser {
        rng: ChaCha8Rng::seed_from_u64(settings.seed),
        noise: settings.noise.clone(),
    };
    let mut log = MeasuredLog::default();
    for k in 0..=ticks {
        let mut m = noiser.measure(sim.state());
        m.time_s = k as f64 * dt;
        let cmd = control(Some(k), &m)?;
        m.tau_cmd_nm = cmd;
        if !settings.log_contacts {
            m.foot_contact = None;
        }
        log.samples.push(m);
        if k < ticks {
            for _ in 0..sub {
                sim.step(&cmd)?;
            }
        }
    }
    Ok(log)
}

/// Longest recording (s) of [`RecordSettings::duration_s`] and of each part of a jump
/// recording (settling, lead-in, landing hold, stagger): 10 minutes, 600,000 rows at 1 kHz
/// (about 400 MB of CSV).
pub const MAX_RECORD_DURATION_S: f64 = 600.0;

/// Most jumps of one jump recording ([`JumpRecordSettings::jumps`]).
pub const MAX_RECORD_JUMPS: usize = 100;

fn check_common(settings: &RecordSettings) -> Result<()> {
    let d = settings.duration_s;
    if !(d.is_finite() && d > 0.0 && d <= MAX_RECORD_DURATION_S) {
        return Err(Error::InvalidSetting {
            field: "duration_s",
            reason: format!(
                "{d} s: the recording's duration must be finite, > 0 and at most \
                 {MAX_RECORD_DURATION_S} s"
            ),
        });
    }
    substeps(settings)?;
    if !(settings.kp_nm_per_rad >= 0.0 && settings.kd_nm_s_per_rad >= 0.0) {
        return Err(Error::InvalidSetting {
            field: "kp_nm_per_rad/kd_nm_s_per_rad",
            reason: "gains must be >= 0".into(),
        });
    }
    Ok(())
}

fn add_meta(log: &mut MeasuredLog, settings: &RecordSettings, plant: &Plant) {
    let effects = plant.effects();
    log.meta
        .insert("source".into(), "jumpctl record (MuJoCo)".into());
    log.meta.insert(
        crate::log::ROBOT_META_KEY.into(),
        plant.scene().robot().name().into(),
    );
    log.meta
        .insert("protocol".into(), settings.protocol.to_string());
    log.meta.insert("plant_effects".into(), effects.to_spec());
    if settings.fixed_base {
        log.meta.insert(
            crate::log::BASE_META_KEY.into(),
            crate::log::BaseMount::Fixed.name().into(),
        );
    }
    log.meta.insert("seed".into(), settings.seed.to_string());
    log.meta.insert(
        "sensor_noise".into(),
        serde_json::to_string(&settings.noise).unwrap_or_default(),
    );
}

/// [`add_meta`] plus what a jump log adds: the trajectory and the controller's limit mode.
fn add_jump_meta(
    log: &mut MeasuredLog,
    settings: &RecordSettings,
    plant: &Plant,
    reference: &JumpReference,
) {
    add_meta(log, settings, plant);
    log.meta.insert("trajectory".into(), reference.name.clone());
    log.meta.insert(
        "controller_limit_mode".into(),
        settings.jump.controller.limit_mode.to_string(),
    );
}

/// Records a log of `settings.protocol` (`stand`, `sweep` or `mixed`) on the A1 with the
/// hidden `effects`. For `jump` use [`record_jump`].
///
/// # Errors
/// [`Error::InvalidSetting`] for a duration that is not finite, not positive or longer than
/// [`MAX_RECORD_DURATION_S`], negative gains, a log rate that does not divide the simulator
/// rate, or the `jump` protocol; effects outside their ranges ([`Effects::check`]); simulator errors (e.g. the robot became
/// unstable with extreme effects).
pub fn record(settings: &RecordSettings, effects: &Effects) -> Result<MeasuredLog> {
    if settings.protocol == Protocol::Jump {
        return Err(Error::InvalidSetting {
            field: "protocol",
            reason: "the jump protocol needs a trajectory: use record_jump".into(),
        });
    }
    check_common(settings)?;
    let mut scene = settings.scene.clone();
    scene.fixed_base |= settings.fixed_base;
    let plant = Plant::new(&scene, effects)?;
    record_on(settings, &plant)
}

/// [`record`] on a given plant (e.g. an overlay's corrected model with further effects).
///
/// # Errors
/// As [`record`].
pub fn record_on(settings: &RecordSettings, plant: &Plant) -> Result<MeasuredLog> {
    check_common(settings)?;
    if settings.fixed_base != plant.scene().settings().fixed_base {
        return Err(Error::InvalidSetting {
            field: "fixed_base",
            reason: "a fixed-base recording needs a plant whose scene has fixed_base (and a \
                     floating one a floating plant)"
                .into(),
        });
    }
    let robot = plant.scene().robot().clone();
    let mut sim = plant.sim()?;
    // Start slightly above the nominal height (or hung at FIXED_BASE_HEIGHT_M) and let the
    // robot settle for 0.3 s (not logged).
    let home = robot.home_pose();
    let height = if settings.fixed_base {
        FIXED_BASE_HEIGHT_M
    } else {
        robot.nominal_standing_height_m() + 0.005
    };
    sim.reset(&InitialState::at_rest(height, home), &[])?;
    let rate = settings.log_rate_hz;
    let settle = (0.3 * rate).round() as usize;
    let ticks = (settings.duration_s * rate).round() as usize;
    let effort: [f64; NUM_JOINTS] =
        std::array::from_fn(|j| robot.joint(a1_model::JointId::ALL[j]).effort_nm);
    let (kp, kd) = (settings.kp_nm_per_rad, settings.kd_nm_s_per_rad);
    let mut control = |k: Option<usize>, m: &Sample| -> Result<[f64; NUM_JOINTS]> {
        let (q_ref, qd_ref, gain) = match k {
            None => (home, [0.0; NUM_JOINTS], 1.0),
            Some(k) => targets(
                settings.protocol,
                &robot,
                k as f64 / rate,
                settings.duration_s,
            ),
        };
        Ok(std::array::from_fn(|j| {
            let tau = gain * kp * (q_ref[j] - m.q_rad[j]) + kd * (qd_ref[j] - m.qd_rad_s[j]);
            tau.clamp(-effort[j], effort[j])
        }))
    };
    let mut log = run(settings, &mut sim, settle, ticks, &mut control)?;
    add_meta(&mut log, settings, plant);
    Ok(log)
}

/// Loads a trajectory file (`assets/trajectories/*.json`) as a reference, accepted as jump-env
/// accepts it ([`JumpReference::from_trajectory`] with [`jump_control::MAX_ACCEPTED_VIOLATION`]).
///
/// # Errors
/// [`Error::Trajectory`] naming the file.
pub fn load_jump_reference(path: impl AsRef<Path>) -> Result<JumpReference> {
    load_jump_reference_for(&Robot::a1(), path)
}

/// [`load_jump_reference`] for `robot` (a file planned for another robot is refused).
///
/// # Errors
/// [`Error::Trajectory`] naming the file.
pub fn load_jump_reference_for(robot: &Robot, path: impl AsRef<Path>) -> Result<JumpReference> {
    let path = path.as_ref();
    let bad = |message: String| Error::Trajectory {
        path: path.to_path_buf(),
        message,
    };
    let t = jump_data::JumpTrajectory::load(path).map_err(|e| bad(e.to_string()))?;
    let name = path
        .file_stem()
        .map_or("trajectory".into(), |s| s.to_string_lossy().into_owned());
    JumpReference::from_trajectory(robot, &name, &t, jump_control::MAX_ACCEPTED_VIOLATION)
        .map_err(|e| bad(e.to_string()))
}

/// Records a jump: the robot is placed at the reference's start pose, settles for
/// `jump.pre_settle_s` (not logged), holds the first sample for `jump.lead_in_s`, tracks the
/// reference with the tracking controller (`Phase::Contact` before the flight index,
/// `Phase::Flight` after), then holds the landing pose with the landing controller for
/// `jump.landing_hold_s`. The reference is sampled at 1 kHz; at another log rate the sample
/// nearest in time is tracked.
///
/// # Errors
/// [`Error::InvalidSetting`] for a reference onto a platform (the comparison's scene is flat
/// ground) or bad settings; controller and simulator errors.
pub fn record_jump(
    settings: &RecordSettings,
    reference: &JumpReference,
    effects: &Effects,
) -> Result<MeasuredLog> {
    let plant = Plant::new(&settings.scene, effects)?;
    record_jump_on(settings, reference, &plant)
}

/// [`record_jump`] on a given plant.
///
/// # Errors
/// As [`record_jump`].
pub fn record_jump_on(
    settings: &RecordSettings,
    reference: &JumpReference,
    plant: &Plant,
) -> Result<MeasuredLog> {
    check_common(settings)?;
    if settings.fixed_base || plant.scene().settings().fixed_base {
        return Err(Error::InvalidSetting {
            field: "fixed_base",
            reason: "a jump needs a floating base; record stand, sweep or mixed on a stand".into(),
        });
    }
    reference.validate().map_err(|e| Error::InvalidSetting {
        field: "reference",
        reason: e.to_string(),
    })?;
    if reference.platform_height_m > 0.0 {
        return Err(Error::InvalidSetting {
            field: "reference",
            reason: format!(
                "{} lands on a {} m platform; record and gap simulate flat ground only",
                reference.name, reference.platform_height_m
            ),
        });
    }
    let j = &settings.jump;
    for (name, v) in [
        ("jump.pre_settle_s", j.pre_settle_s),
        ("jump.lead_in_s", j.lead_in_s),
        ("jump.landing_hold_s", j.landing_hold_s),
        ("jump.jump_stagger_s", j.jump_stagger_s),
    ] {
        if !(v.is_finite() && (0.0..=MAX_RECORD_DURATION_S).contains(&v)) {
            return Err(Error::InvalidSetting {
                field: "jump",
                reason: format!(
                    "{name} = {v} s must be finite, >= 0 and at most {MAX_RECORD_DURATION_S} s"
                ),
            });
        }
    }
    if j.jumps == 0 || j.jumps > MAX_RECORD_JUMPS {
        return Err(Error::InvalidSetting {
            field: "jump.jumps",
            reason: format!("{}: from 1 to {MAX_RECORD_JUMPS} jumps per log", j.jumps),
        });
    }
    if j.jumps > 1 {
        let mut logs = Vec::with_capacity(j.jumps);
        for i in 0..j.jumps {
            let mut one = settings.clone();
            one.seed = settings.seed.wrapping_add(i as u64);
            one.jump.lead_in_s = j.lead_in_s + j.jump_stagger_s * i as f64;
            one.jump.jumps = 1;
            logs.push(record_jump_on(&one, reference, plant)?);
        }
        let mut log = MeasuredLog::concat(logs);
        // One set of metadata for the whole log (concat keeps every part's, prefixed).
        log.meta.clear();
        add_jump_meta(&mut log, settings, plant, reference);
        log.meta.insert("jumps".into(), j.jumps.to_string());
        return Ok(log);
    }
    let robot = plant.scene().robot().clone();
    let ctl_err = |e: jump_control::Error| Error::InvalidSetting {
        field: "jump.controller",
        reason: e.to_string(),
    };
    let tracking = TrackingController::new(robot.clone(), j.controller).map_err(ctl_err)?;
    let landing =
        TrackingController::new(robot.clone(), j.landing.controller_settings(&j.controller))
            .map_err(ctl_err)?;
    let first = reference.samples[0];
    let hold = ReferenceSample::hold(&robot, reference.landing_q_rad);
    let mut sim = plant.sim()?;
    sim.reset(
        &InitialState {
            base_pos_world: Vector3::new(reference.start.x_m, 0.0, reference.start.z_m + 0.002),
            base_quat: UnitQuaternion::from_euler_angles(0.0, reference.start.pitch_rad, 0.0),
            base_lin_vel_world: Vector3::zeros(),
            base_ang_vel_body: Vector3::zeros(),
            q: first.q_rad,
            qdot: [0.0; NUM_JOINTS],
        },
        &[],
    )?;
    let rate = settings.log_rate_hz;
    let lead = (j.lead_in_s * rate).round() as usize;
    // Reference sample k is at k ms: the trajectory spans (len - 1) ms.
    let traj_s = (reference.samples.len() - 1) as f64 * 1e-3;
    let traj = (traj_s * rate + 1e-9).floor() as usize + 1;
    let ticks = lead + traj + (j.landing_hold_s * rate).round() as usize;
    let settle = (j.pre_settle_s * rate).round() as usize;
    let mut control = |k: Option<usize>, m: &Sample| -> Result<[f64; NUM_JOINTS]> {
        let js = JointState {
            q_rad: m.q_rad,
            qdot_rad_s: m.qd_rad_s,
        };
        let out = match k {
            Some(k) if k >= lead + traj => landing.compute(&hold, &js, None, Phase::Flight),
            Some(k) if k >= lead => {
                let idx = (((k - lead) as f64 / rate) * 1000.0).round() as usize;
                let idx = idx.min(reference.samples.len() - 1);
                let phase = if idx >= reference.flight_start_index {
                    Phase::Flight
                } else {
                    Phase::Contact
                };
                tracking.compute(&reference.samples[idx], &js, None, phase)
            }
            _ => tracking.compute(&first, &js, None, Phase::Contact),
        };
        Ok(out.map_err(ctl_err)?.torque_nm)
    };
    let mut log = run(settings, &mut sim, settle, ticks, &mut control)?;
    add_jump_meta(&mut log, settings, plant, reference);
    Ok(log)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The recorder's controller takes the robot's motor and gains; the A1's are the defaults.
    #[test]
    fn a_jump_recording_takes_the_robots_motor_and_gains() {
        let a1 = a1_model::RobotFolder::a1();
        assert_eq!(
            JumpRecordSettings::for_robot(&a1),
            JumpRecordSettings::default()
        );
        let go1 =
            a1_model::RobotFolder::load(concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/go1"))
                .unwrap();
        let s = JumpRecordSettings::for_robot(&go1);
        assert_eq!(s.controller.motor, go1.description().motor);
        assert_eq!(s.controller.limit_mode, LimitMode::Saturate);
        assert_eq!(
            (s.landing.kp_nm_per_rad, s.landing.kd_nm_s_per_rad),
            (80.0, 6.0)
        );
    }

    /// Every protocol's name is one string: serde name, `Display` and `FromStr`; an unknown
    /// name lists the known ones.
    #[test]
    fn protocol_names_round_trip_through_from_str_display_and_serde() {
        for p in Protocol::ALL {
            let name = p.to_string();
            assert_eq!(name, p.name());
            assert_eq!(name.parse::<Protocol>().unwrap(), p);
            let json = serde_json::to_value(p).unwrap();
            assert_eq!(json, serde_json::Value::String(name.clone()));
            assert_eq!(serde_json::from_value::<Protocol>(json).unwrap(), p);
        }
        let err = "walk".parse::<Protocol>().unwrap_err().to_string();
        assert!(
            err.contains("\"walk\": expected one of stand, sweep, mixed, jump"),
            "{err}"
        );
    }
}
