//! Making measured logs from simulated runs: a joint-PD controller tracks a protocol's joint
//! targets on a [`Plant`] (possibly with hidden effects), using noisy measurements, and every tick
//! is logged in the measured-log format with the noisy state and the exact commanded torques.
//!
//! Protocols (all on the ground, see the crate README for why):
//! - `stand`: hold the home pose.
//! - `sweep`: a chirp (0.5 -> 3 Hz) of every joint kind at once around the home pose: hips in phase
//!   (lateral sway), thighs front/rear in anti-phase (the feet are pushed apart and together, so
//!   the ground takes internal forces and low friction shows as slip), calves in phase (squat).
//! - `mixed` (default): the sweep for half the time, then a faster one (to 5 Hz, 1.6x the calf
//!   amplitude) whose higher joint speeds and torques let the voltage and power limits bind.
//!   (A PD-only vertical hop was tried and flips the robot; jumps need jump-trajopt.)

use a1_model::{JointKind, NUM_JOINTS, Robot};
use nalgebra::{UnitQuaternion, Vector3};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};
use serde::{Deserialize, Serialize};
use sim_mujoco::{InitialState, RobotState, SceneSettings};

use crate::effects::Effects;
use crate::error::{Error, Result};
use crate::log::{MeasuredLog, Sample};
use crate::plant::Plant;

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
}

impl std::str::FromStr for Protocol {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "stand" => Ok(Self::Stand),
            "sweep" => Ok(Self::Sweep),
            "mixed" => Ok(Self::Mixed),
            _ => Err(Error::InvalidSetting {
                field: "protocol",
                reason: format!("{s:?}: expected stand, sweep or mixed"),
            }),
        }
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

/// Settings of a recording.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RecordSettings {
    /// The motion.
    pub protocol: Protocol,
    /// Duration (s).
    pub duration_s: f64,
    /// Joint PD stiffness (N m/rad) of the tracking controller (the hop's push uses 3x).
    pub kp_nm_per_rad: f64,
    /// Joint PD damping (N m s/rad).
    pub kd_nm_s_per_rad: f64,
    /// Sensor noise.
    pub noise: SensorNoise,
    /// Seed of the noise.
    pub seed: u64,
    /// Nominal scene (time step, ...) under the hidden effects.
    pub scene: SceneSettings,
}

impl Default for RecordSettings {
    fn default() -> Self {
        Self {
            protocol: Protocol::Sweep,
            duration_s: 4.0,
            kp_nm_per_rad: 100.0,
            kd_nm_s_per_rad: 2.0,
            noise: SensorNoise::default(),
            seed: 0,
            scene: SceneSettings::default(),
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
        Protocol::Stand => return (home, [0.0; NUM_JOINTS], 1.0),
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

/// Records a log of `settings.protocol` on the A1 with the hidden `effects`.
///
/// # Errors
/// [`Error::InvalidSetting`] for a non-positive duration or gains; simulator errors (e.g. the
/// robot became unstable with extreme effects).
pub fn record(settings: &RecordSettings, effects: &Effects) -> Result<MeasuredLog> {
    if !(settings.duration_s.is_finite() && settings.duration_s > 0.0) {
        return Err(Error::InvalidSetting {
            field: "duration_s",
            reason: format!("{} must be > 0", settings.duration_s),
        });
    }
    if !(settings.kp_nm_per_rad >= 0.0 && settings.kd_nm_s_per_rad >= 0.0) {
        return Err(Error::InvalidSetting {
            field: "kp_nm_per_rad/kd_nm_s_per_rad",
            reason: "gains must be >= 0".into(),
        });
    }
    let plant = Plant::new(&settings.scene, effects)?;
    let robot = plant.scene().robot().clone();
    let mut sim = plant.sim()?;
    // Start slightly above the nominal height and let the robot settle for 0.3 s (not logged).
    let home = robot.home_pose();
    sim.reset(
        &InitialState::at_rest(robot.nominal_standing_height_m() + 0.005, home),
        &[],
    )?;
    let dt = plant.scene().settings().timestep_s;
    let settle = (0.3 / dt).round() as usize;
    for _ in 0..settle {
        let s = sim.state();
        let tau: [f64; NUM_JOINTS] = std::array::from_fn(|i| {
            settings.kp_nm_per_rad * (home[i] - s.q[i]) - settings.kd_nm_s_per_rad * s.qdot[i]
        });
        sim.step(&tau)?;
    }
    let mut noiser = Noiser {
        rng: ChaCha8Rng::seed_from_u64(settings.seed),
        noise: settings.noise.clone(),
    };
    let steps = (settings.duration_s / dt).round() as usize;
    let mut log = MeasuredLog::default();
    let effort: [f64; NUM_JOINTS] =
        std::array::from_fn(|j| robot.joint(a1_model::JointId::ALL[j]).effort_nm);
    for k in 0..=steps {
        let t = k as f64 * dt;
        let mut m = noiser.measure(sim.state());
        m.time_s = t;
        let (q_ref, qd_ref, gain) = targets(settings.protocol, &robot, t, settings.duration_s);
        for j in 0..NUM_JOINTS {
            let tau = gain * settings.kp_nm_per_rad * (q_ref[j] - m.q_rad[j])
                + settings.kd_nm_s_per_rad * (qd_ref[j] - m.qd_rad_s[j]);
            m.tau_cmd_nm[j] = tau.clamp(-effort[j], effort[j]);
        }
        let cmd = m.tau_cmd_nm;
        log.samples.push(m);
        if k < steps {
            sim.step(&cmd)?;
        }
    }
    log.meta
        .insert("source".into(), "jumpctl record (MuJoCo)".into());
    log.meta.insert(
        "protocol".into(),
        serde_json::to_string(&settings.protocol)
            .unwrap_or_default()
            .trim_matches('"')
            .to_owned(),
    );
    log.meta.insert("plant_effects".into(), effects.to_spec());
    log.meta.insert("seed".into(), settings.seed.to_string());
    log.meta.insert(
        "sensor_noise".into(),
        serde_json::to_string(&settings.noise).unwrap_or_default(),
    );
    Ok(log)
}
