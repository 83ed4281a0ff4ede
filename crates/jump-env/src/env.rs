//! One jump environment: an episode tracks a [`JumpReference`] in MuJoCo with the tracking
//! controller, the policy's foot offsets acting at 50 Hz during the contact phases, and the
//! paper's sparse terminal reward at the end of the jumping trajectory.
//!
//! Episode structure (all at 1 kHz physics):
//! 1. `reset(seed)`: pick a reference (uniformly, unless fixed), draw the noise, build the scene
//!    (the blocks, a landing platform when the goal is raised, trunk mass and inertia scaled),
//!    place the robot at the reference's start pose tilted to rest on its blocks and let it
//!    settle for `pre_settle_s` holding the first sample, its joint gains ramping up from
//!    `settle_gain_start`. A start tilted more than `max_start_tilt_rad` from level is redrawn.
//! 2. Each `step(action)` runs `physics_steps_per_action` (20) control steps of the contact
//!    phases with the action's offsets. The step that reaches the flight phase also simulates
//!    the rest of the episode: flight to the trajectory's end (tau_opt only, actions would be
//!    ignored anyway), where the reward `w (1 - |p - p_N| - d(R, R_N))` is taken (by default;
//!    see [`RewardTiming`]), then the landing controller for `landing.settle_s`, after which the
//!    report's landing metrics are measured. It returns the reward with `terminated = true`, so
//!    the agent sees only the steps where its actions matter.
//! 3. A simulator instability ends the episode (`terminated`), with reward `-w` and the
//!    `unstable` flag in its [`EpisodeReport`].

use a1_model::{Leg, NUM_JOINTS, Robot};
use jump_data::{
    Block, EpisodeReport, EpisodeTrace, NoiseSample, Platform, TRACE_SCHEMA_VERSION, TraceLimits,
    TraceMeta, TracePhase, TraceRow,
};
use jump_runner::{
    ACTION_DIM, Event, JumpRunner, OBSERVATION_DIM, Observation, RobotIo, Run, RunnerSettings,
    Stage, Tick,
};
use motor_limits::MotorModel;
use nalgebra::{UnitQuaternion, Vector3};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use sac::{Env, Step};
use sim_mujoco::{InitialState, RobotState, Scene, SceneSettings};

use crate::error::{Error, Result};
use crate::plant::SimPlant;
use crate::reference::JumpReference;
use crate::settings::{EnvSettings, OrientationError, RewardTiming};

/// A settled episode start, handed over by [`JumpEnv::reset_to_runner`].
#[derive(Debug)]
pub struct RunnerStart {
    /// The MuJoCo back end, settled on the episode's ground.
    pub plant: SimPlant,
    /// The state after the settle.
    pub state: RobotState,
    /// The observation at the start.
    pub observation: Observation,
    /// Index of the reference in [`JumpEnv::references`].
    pub reference: usize,
}

/// The trunk's error to the goal at one instant.
#[derive(Clone, Copy, Debug)]
struct PoseError {
    position_m: f64,
    orientation_rad: f64,
}

struct Episode {
    seed: u64,
    reference: usize,
    noise: NoiseSample,
    plant: SimPlant,
    state: RobotState,
    run: Run,
    obs: Observation,
    peak_voltage_v: f64,
    peak_power_w: f64,
    tick: usize,
    trace: Option<EpisodeTrace>,
    /// The error to the goal at the trajectory's end, once reached.
    at_end: Option<PoseError>,
    start_redraws: u32,
}

/// The jump MDP. Implements [`sac::Env`].
pub struct JumpEnv {
    settings: EnvSettings,
    robot: Robot,
    /// The robot's URDF text, for the scene.
    urdf: std::sync::Arc<str>,
    references: Vec<JumpReference>,
    fixed_reference: Option<usize>,
    runner: JumpRunner,
    motors: MotorModel,
    plant_motors: MotorModel,
    episode: Option<Episode>,
    last_report: Option<EpisodeReport>,
    last_trace: Option<EpisodeTrace>,
    last_state: Option<RobotState>,
    record_trace: bool,
    current_scene: Option<SceneSettings>,
    cached_scene: Option<(SceneSettings, Scene)>,
}

impl std::fmt::Debug for JumpEnv {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("JumpEnv")
            .field("references", &self.references.len())
            .finish_non_exhaustive()
    }
}

impl JumpEnv {
    /// An environment over `references` (at least one) for the bundled A1.
    ///
    /// # Errors
    /// [`Error::InvalidSetting`], [`Error::InvalidReference`].
    pub fn new(settings: EnvSettings, references: Vec<JumpReference>) -> Result<Self> {
        Self::with_robot(&a1_model::RobotFolder::a1(), settings, references)
    }

    /// An environment over `references` (at least one, made for this robot) for `robot`: its
    /// kinematics and stand pose, and its URDF for the MuJoCo scene. The motor constants and
    /// gains are the settings' ([`EnvSettings::for_robot`] gives the robot's).
    ///
    /// # Errors
    /// [`Error::InvalidSetting`], [`Error::InvalidReference`].
    pub fn with_robot(
        robot: &a1_model::RobotFolder,
        settings: EnvSettings,
        references: Vec<JumpReference>,
    ) -> Result<Self> {
        settings.validate()?;
        if references.is_empty() {
            return Err(Error::InvalidSetting {
                field: "references",
                reason: "empty".into(),
            });
        }
        for r in &references {
            r.validate()?;
        }
        let urdf: std::sync::Arc<str> = robot.urdf_xml().into();
        let robot = robot.robot().clone();
        let runner = JumpRunner::new(
            robot.clone(),
            settings.controller,
            settings.landing.controller_settings(&settings.controller),
            RunnerSettings {
                physics_steps_per_action: settings.physics_steps_per_action,
                ramp_offsets: settings.ramp_offsets,
                landing_ticks: (settings.landing.settle_s * 1000.0).round() as usize,
                settle_ticks: (settings.pre_settle_s * 1000.0).round() as usize,
                settle_gain_start: settings.settle_gain_start,
            },
        )?;
        let motors = MotorModel::new(settings.controller.motor).map_err(Error::Limits)?;
        let plant_motors = MotorModel::new(
            settings
                .plant_actuation
                .motor
                .unwrap_or(settings.controller.motor),
        )
        .map_err(Error::Limits)?;
        Ok(Self {
            settings,
            robot,
            urdf,
            references,
            fixed_reference: None,
            runner,
            motors,
            plant_motors,
            episode: None,
            last_report: None,
            last_trace: None,
            last_state: None,
            record_trace: false,
            current_scene: None,
            cached_scene: None,
        })
    }

    /// Always track reference `index` (None: pick uniformly at random each episode).
    ///
    /// # Errors
    /// [`Error::InvalidSetting`] if the index is out of range.
    pub fn set_fixed_reference(&mut self, index: Option<usize>) -> Result<()> {
        if let Some(i) = index
            && i >= self.references.len()
        {
            return Err(Error::InvalidSetting {
                field: "reference",
                reason: format!("index {i} but only {} references", self.references.len()),
            });
        }
        self.fixed_reference = index;
        Ok(())
    }

    /// The settings.
    pub fn settings(&self) -> &EnvSettings {
        &self.settings
    }

    /// The references.
    pub fn references(&self) -> &[JumpReference] {
        &self.references
    }

    /// The report of the last finished episode.
    pub fn last_report(&self) -> Option<&EpisodeReport> {
        self.last_report.as_ref()
    }

    /// The robot the environment simulates (its kinematics and name).
    pub fn robot(&self) -> &Robot {
        &self.robot
    }

    /// The robot's current state: of the running episode, or the final state of the last one
    /// (None before the first reset).
    pub fn robot_state(&self) -> Option<&RobotState> {
        self.episode
            .as_ref()
            .map(|e| &e.state)
            .or(self.last_state.as_ref())
    }

    /// The runner whose ticks the episodes are made of (the loop a robot would run).
    pub fn runner(&self) -> &JumpRunner {
        &self.runner
    }

    /// The scene of the current (or last) episode: blocks, platform, mass scales.
    pub fn scene_settings(&self) -> Option<&SceneSettings> {
        self.current_scene.as_ref()
    }

    /// Record a per-tick [`EpisodeTrace`] of each episode from the next reset on (off by
    /// default; about 1 MB per episode).
    pub fn set_record_trace(&mut self, on: bool) {
        self.record_trace = on;
    }

    /// The trace of the last finished episode, if recording was on.
    pub fn last_trace(&self) -> Option<&EpisodeTrace> {
        self.last_trace.as_ref()
    }

    fn scene_for(&mut self, settings: SceneSettings) -> Result<Scene> {
        if let Some((s, scene)) = &self.cached_scene
            && *s == settings
        {
            return Ok(scene.clone());
        }
        let scene = Scene::build(&self.robot, &self.urdf, &settings).map_err(Error::Sim)?;
        self.cached_scene = Some((settings, scene.clone()));
        Ok(scene)
    }

    /// The start pose on `heights_m` (per foot, a1-model leg order) for reference `r`: the
    /// trunk tilted by the plane that best fits the block tops under the flat-ground foot
    /// positions, and raised so that the lowest foot is 2 mm above its block; with the feet'
    /// world positions in that pose.
    fn start_pose(
        &self,
        r: &JumpReference,
        heights_m: &[f64; a1_model::NUM_LEGS],
    ) -> (
        Vector3<f64>,
        UnitQuaternion<f64>,
        [Vector3<f64>; a1_model::NUM_LEGS],
    ) {
        let q0 = r.samples[0].q_rad;
        let flat_rot = UnitQuaternion::from_euler_angles(0.0, r.start.pitch_rad, 0.0);
        let flat: [Vector3<f64>; a1_model::NUM_LEGS] = std::array::from_fn(|i| {
            let leg = Leg::ALL[i];
            flat_rot * self.robot.foot_position(leg, &leg.of(&q0))
        });
        // Least-squares plane h = c + a x + b y through the block tops under the feet.
        let mut ata = nalgebra::Matrix3::<f64>::zeros();
        let mut atb = Vector3::<f64>::zeros();
        for (p, h) in flat.iter().zip(heights_m) {
            let row = Vector3::new(1.0, p.x, p.y);
            ata += row * row.transpose();
            atb += row * *h;
        }
        let coef = ata
            .try_inverse()
            .map_or_else(Vector3::zeros, |inv| inv * atb);
        // Positive pitch is nose down, positive roll lifts the left (+y) side.
        let tilt = UnitQuaternion::from_euler_angles(coef.z.atan(), -coef.y.atan(), 0.0) * flat_rot;
        let feet: [Vector3<f64>; a1_model::NUM_LEGS] = std::array::from_fn(|i| {
            let leg = Leg::ALL[i];
            tilt * self.robot.foot_position(leg, &leg.of(&q0))
        });
        let lift = feet
            .iter()
            .zip(&flat)
            .zip(heights_m)
            .map(|((p, f), h)| f.z + h - p.z)
            .fold(f64::NEG_INFINITY, f64::max);
        let base = Vector3::new(r.start.x_m, 0.0, r.start.z_m + lift + 0.002);
        let feet_world = feet.map(|p| base + p);
        (base, tilt, feet_world)
    }

    /// The blocks of `noise` under the feet at `feet_world`: one per foot pair when the pair's
    /// heights are equal (the front-rear layout), else one per foot.
    fn blocks_for(
        heights_m: &[f64; a1_model::NUM_LEGS],
        feet_world: &[Vector3<f64>; a1_model::NUM_LEGS],
    ) -> Vec<Block> {
        let mut blocks = Vec::new();
        for pair in [[0, 1], [2, 3]] {
            let [a, b] = pair;
            if heights_m[a] == heights_m[b] {
                if heights_m[a] > 1e-4 {
                    let (pa, pb) = (feet_world[a], feet_world[b]);
                    let half_y = 0.5 * (pa.y - pb.y).abs() + 0.05;
                    blocks.push(Block {
                        center_xy_m: [0.5 * (pa.x + pb.x), 0.5 * (pa.y + pb.y)],
                        half_size_xy_m: [0.05, half_y],
                        height_m: heights_m[a],
                    });
                }
            } else {
                for i in pair {
                    if heights_m[i] > 1e-4 {
                        blocks.push(Block::new([feet_world[i].x, feet_world[i].y], heights_m[i]));
                    }
                }
            }
        }
        blocks
    }

    /// Starts an episode. See the module docs.
    ///
    /// # Errors
    /// [`Error::Sim`] if the scene cannot be built; [`Error::InvalidSetting`] if no start within
    /// `max_start_tilt_rad` was found in 100 draws.
    pub fn reset_episode(&mut self, seed: u64) -> Result<Vec<f64>> {
        const MAX_DRAWS: u32 = 100;
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let reference = match self.fixed_reference {
            Some(i) => i,
            None => rng.random_range(0..self.references.len()),
        };
        let mut start_redraws = 0;
        let (noise, mut plant, state, unstable_at_start, blocks, platform) = loop {
            let noise = self.settings.noise.draw(rng.random());
            let started = self.settle(reference, &noise)?;
            if started.4 || tilt_rad(&started.1.base_quat) <= self.settings.max_start_tilt_rad {
                break (noise, started.0, started.1, started.4, started.2, started.3);
            }
            start_redraws += 1;
            if start_redraws >= MAX_DRAWS {
                return Err(Error::InvalidSetting {
                    field: "max_start_tilt_rad",
                    reason: format!(
                        "no start of '{}' within {} rad of level in {MAX_DRAWS} draws of seed {seed}",
                        self.references[reference].name, self.settings.max_start_tilt_rad
                    ),
                });
            }
        };
        let r = &self.references[reference];
        let (goal, landing_q) = (r.goal, r.landing_q_rad);
        let obs = Observation::new(&self.robot, &state, &goal, &landing_q, r.start.x_m);
        let mut run = self.runner.start(r);
        if unstable_at_start {
            run.lose();
        }
        plant.set_actuation(
            &self.settings.plant_actuation,
            self.settings.plant_limits,
            self.plant_motors,
        )?;
        let trace = self.record_trace.then(|| {
            let r = &self.references[reference];
            let flight_start_s = r.flight_start_index as f64 * 1e-3;
            let motor = &self.settings.controller.motor;
            EpisodeTrace {
                meta: TraceMeta {
                    schema_version: TRACE_SCHEMA_VERSION,
                    robot: self.robot.name().to_owned(),
                    reference: r.name.clone(),
                    seed,
                    policy: String::new(),
                    noise,
                    blocks,
                    platform,
                    goal,
                    flight_start_s,
                    landing_start_s: r.samples.len() as f64 * 1e-3,
                    limits: TraceLimits {
                        mode: self.settings.controller.limit_mode,
                        plant_mode: self.settings.plant_limits,
                        torque_limit_nm: motor.torque_limit_nm,
                        battery_voltage_v: motor.battery_voltage_v,
                        battery_power_w: motor.battery_power_w,
                    },
                    report: None,
                },
                rows: Vec::with_capacity(r.samples.len() + 600),
            }
        });
        self.last_state = None;
        self.episode = Some(Episode {
            seed,
            reference,
            noise,
            plant,
            state,
            run,
            obs,
            peak_voltage_v: 0.0,
            peak_power_w: 0.0,
            tick: 0,
            trace,
            at_end: None,
            start_redraws,
        });
        Ok(self.observation())
    }

    /// Resets as [`JumpEnv::reset_episode`] does and hands the settled start over instead of
    /// running it here: the MuJoCo back end (with the plant's actuator chain), the state after
    /// the settle, the observation and the reference's index. Run it with
    /// [`jump_runner::JumpRunner::run`] (as a robot would, `self.runner()`), or tick it yourself.
    /// A start that became unstable while settling is an error here.
    ///
    /// # Errors
    /// As [`JumpEnv::reset_episode`]; [`Error::InvalidSetting`] for a lost start.
    pub fn reset_to_runner(&mut self, seed: u64) -> Result<RunnerStart> {
        self.reset_episode(seed)?;
        let e = self.episode.take().ok_or(Error::NoEpisode)?;
        if e.run.unstable_in().is_some() {
            return Err(Error::InvalidSetting {
                field: "seed",
                reason: format!("the start of seed {seed} became unstable while settling"),
            });
        }
        Ok(RunnerStart {
            plant: e.plant,
            state: e.state,
            observation: e.obs,
            reference: e.reference,
        })
    }

    /// Builds the scene of `noise` for reference `reference`, places the robot on its blocks and
    /// runs the runner's settle (the first sample's joint and Cartesian PD with gains ramping from
    /// `settle_gain_start` to 1 over the first half of `pre_settle_s`, plus the sample's
    /// feed-forward torque, through the controller's motor limits) on the ideal plant: the
    /// plant's actuator effects start with the trajectory. Returns the plant, its state, the
    /// blocks, the platform and whether it became unstable.
    #[allow(clippy::type_complexity)]
    fn settle(
        &mut self,
        reference: usize,
        noise: &NoiseSample,
    ) -> Result<(SimPlant, RobotState, Vec<Block>, Option<Platform>, bool)> {
        let (first, base, rot, scene) = {
            let r = &self.references[reference];
            let (base, rot, feet) = self.start_pose(r, &noise.block_heights_m);
            let mut scene = self.settings.scene.clone();
            scene.trunk_mass_scale *= noise.mass_scale;
            scene.trunk_inertia_scale *= noise.inertia_scale;
            scene
                .blocks
                .extend(Self::blocks_for(&noise.block_heights_m, &feet));
            if r.platform_height_m > 0.0 {
                scene.platform = Some(platform_for(&self.robot, r));
            }
            (r.samples[0], base, rot, scene)
        };
        self.current_scene = Some(scene.clone());
        let blocks = scene.blocks.clone();
        let platform = scene.platform.clone();
        let scene = self.scene_for(scene)?;
        let mut sim = scene.sim().map_err(Error::Sim)?;
        let init = InitialState {
            base_pos_world: base,
            base_quat: rot,
            base_lin_vel_world: Vector3::zeros(),
            base_ang_vel_body: Vector3::zeros(),
            q: first.q_rad,
            qdot: [0.0; NUM_JOINTS],
        };
        sim.reset(&init).map_err(Error::Sim)?;
        let mut state = sim.state();
        let mut plant = SimPlant::ideal(sim, self.settings.controller.motor.torque_limit_nm);
        let stable = self
            .runner
            .settle(&self.references[reference], &mut plant, &mut state)?;
        Ok((plant, state, blocks, platform, !stable))
    }

    fn observation(&self) -> Vec<f64> {
        self.episode
            .as_ref()
            .map_or_else(Vec::new, |e| e.obs.to_vec())
    }

    /// One policy step (see the module docs). `action` has [`ACTION_DIM`] values in `[-1, 1]`
    /// (larger values are clipped), scaled to `±max_offset_m`.
    ///
    /// # Errors
    /// [`Error::NoEpisode`], [`Error::InvalidAction`]; simulator instability is not an error
    /// (it ends the episode with a flag).
    pub fn step_episode(&mut self, action: &[f64]) -> Result<Step> {
        if action.len() != ACTION_DIM {
            return Err(Error::InvalidAction {
                reason: format!("expected {ACTION_DIM} values, got {}", action.len()),
            });
        }
        if let Some(i) = action.iter().position(|a| !a.is_finite()) {
            return Err(Error::InvalidAction {
                reason: format!("component {i} is {}", action[i]),
            });
        }
        let action: [f64; ACTION_DIM] = std::array::from_fn(|i| action[i]);
        let Some(mut e) = self.episode.take() else {
            return Err(Error::NoEpisode);
        };
        self.runner.set_action(&mut e.run, &action)?;
        // Ticks until the next decision, or to the end: flight to the end of the trajectory
        // (where the paper's reward is taken), then the landing hold.
        let reference = &self.references[e.reference];
        while e.run.stage() != Stage::Done {
            let tick = self
                .runner
                .tick(&mut e.run, reference, &mut e.plant, &e.state)?;
            if tick.event != Event::Unstable {
                e.plant
                    .read_state(&mut e.state)
                    .map_err(jump_runner::Error::Io)?;
            }
            self.record_tick(&mut e, &tick)?;
            match tick.event {
                Event::DecisionDue => break,
                Event::TrajectoryEnd => e.at_end = Some(self.pose_error(&e)),
                _ => {}
            }
        }
        e.obs.push(&e.state);
        if e.run.stage() != Stage::Done {
            self.episode = Some(e);
            return Ok(Step {
                obs: self.observation(),
                reward: 0.0,
                terminated: false,
                truncated: false,
                failed: false,
            });
        }
        let unstable = e.run.unstable_in().is_some();
        let report = self.report(&e, e.at_end, unstable);
        if let Some(mut t) = e.trace.take() {
            t.meta.report = Some(report.clone());
            self.last_trace = Some(t);
        }
        let obs = e.obs.to_vec();
        self.last_state = Some(e.state);
        let reward = report.reward;
        self.last_report = Some(report);
        Ok(Step {
            obs,
            reward,
            terminated: true,
            truncated: false,
            failed: unstable,
        })
    }

    /// The episode's peak demands and, when recording, its trace row, for one tick.
    fn record_tick(&self, e: &mut Episode, tick: &Tick) -> Result<()> {
        let out = &tick.control;
        let js = &tick.joint_state;
        let volts: [f64; NUM_JOINTS] =
            std::array::from_fn(|i| self.motors.voltage_v(out.torque_nm[i], js.qdot_rad_s[i]));
        let v = volts.iter().fold(0.0_f64, |m, &x| m.max(x.abs()));
        let p = self
            .motors
            .total_power_w(&out.torque_nm, &js.qdot_rad_s)
            .map_err(Error::Limits)?;
        e.peak_voltage_v = e.peak_voltage_v.max(v);
        e.peak_power_w = e.peak_power_w.max(p);
        e.tick += 1;
        if let Some(trace) = e.trace.as_mut() {
            let s = &e.state;
            let q = s.base_quat.quaternion();
            let (roll, pitch, yaw) = s.base_quat.euler_angles();
            let torque = *e.plant.applied_torque_nm();
            let power_applied_w = self
                .plant_motors
                .total_power_w(&torque, &js.qdot_rad_s)
                .map_err(Error::Limits)?;
            let mut offsets_m = [0.0; 3 * a1_model::NUM_LEGS];
            if out.offsets_active {
                for leg in Leg::ALL {
                    let d = out.offsets.offset_m[leg.index()];
                    offsets_m[3 * leg.index()..3 * leg.index() + 3]
                        .copy_from_slice(&[d.x, d.y, d.z]);
                }
            }
            trace.rows.push(TraceRow {
                t_s: e.tick as f64 * 1e-3,
                phase: match tick.stage {
                    Stage::Landing => TracePhase::Landing,
                    Stage::Contact => TracePhase::Contact,
                    Stage::Flight | Stage::Done => TracePhase::Flight,
                },
                base_pos_m: [s.base_pos_world.x, s.base_pos_world.y, s.base_pos_world.z],
                base_quat_wxyz: [q.w, q.i, q.j, q.k],
                base_rpy_rad: [roll, pitch, yaw],
                q_rad: s.q,
                qdot_rad_s: s.qdot,
                tau_requested_nm: out.requested_torque_nm,
                tau_commanded_nm: out.torque_nm,
                tau_applied_nm: torque,
                voltage_v: volts,
                power_commanded_w: p,
                power_applied_w,
                contact: s.foot_contact,
                offsets_m,
                foot_pos_m: s.foot_pos_world.map(|v| [v.x, v.y, v.z]),
                foot_force_n: s.foot_force_world.map(|v| [v.x, v.y, v.z]),
            });
        }
        Ok(())
    }

    /// The trunk's position and orientation error to the reference's goal now.
    fn pose_error(&self, e: &Episode) -> PoseError {
        let r = &self.references[e.reference];
        let s = &e.state;
        let goal = Vector3::new(r.goal.x_m, 0.0, r.goal.z_m);
        let orientation_rad = match self.settings.orientation_error {
            OrientationError::Geodesic => {
                let goal_rot = UnitQuaternion::from_euler_angles(0.0, r.goal.pitch_rad, 0.0);
                goal_rot.angle_to(&s.base_quat)
            }
            OrientationError::EulerNorm => {
                let (roll, pitch, yaw) = s.base_quat.euler_angles();
                Vector3::new(roll, pitch - r.goal.pitch_rad, yaw).norm()
            }
        };
        PoseError {
            position_m: (s.base_pos_world - goal).norm(),
            orientation_rad,
        }
    }

    /// The report of a finished episode: `at_end` is the error at the end of the trajectory
    /// (None if the simulator became unstable before it), `unstable` whether it became
    /// unstable at all; the landing metrics come from the state now, after the hold.
    fn report(&self, e: &Episode, at_end: Option<PoseError>, unstable: bool) -> EpisodeReport {
        let r = &self.references[e.reference];
        let w = self.settings.reward_weight;
        let score = |p: &PoseError| w * (1.0 - p.position_m - p.orientation_rad);
        let after = self.pose_error(e);
        let post_hold_score = if unstable { -w } else { score(&after) };
        let reward = match (self.settings.reward_timing, at_end) {
            (RewardTiming::TrajectoryEnd, Some(end)) => score(&end),
            (RewardTiming::AfterLandingHold, Some(_)) => post_hold_score,
            (_, None) => -w,
        };
        let (roll, pitch, _) = e.state.base_quat.euler_angles();
        let c = &self.settings.success;
        let tilt = roll
            .abs()
            .max((pitch - r.goal.pitch_rad).abs())
            .to_degrees();
        EpisodeReport {
            seed: e.seed,
            reference: r.name.clone(),
            noise: e.noise,
            start_redraws: e.start_redraws,
            reward,
            end_position_error_m: at_end.map(|p| p.position_m),
            end_orientation_error_rad: at_end.map(|p| p.orientation_rad),
            post_hold_score,
            landing_error_m: after.position_m,
            final_roll_deg: roll.to_degrees(),
            final_pitch_deg: pitch.to_degrees(),
            landed: !unstable
                && after.position_m <= c.max_position_error_m
                && tilt <= c.max_tilt_deg,
            flipped: (e.state.base_quat * Vector3::z()).z < 0.0,
            peak_voltage_v: e.peak_voltage_v,
            peak_power_w: e.peak_power_w,
            unstable,
            policy_steps: e.run.policy_steps(),
        }
    }
}

/// Angle between the trunk's up axis and the world's (rad).
fn tilt_rad(q: &UnitQuaternion<f64>) -> f64 {
    (q * Vector3::z()).z.clamp(-1.0, 1.0).acos()
}

/// The landing platform for a raised goal: its top at the reference's platform height, its
/// near edge 5 cm behind the rear feet of the landing pose.
pub fn platform_for(robot: &Robot, r: &JumpReference) -> Platform {
    Platform::behind_landing(robot, &r.goal, &r.landing_q_rad, r.platform_height_m)
}

/// The [`sac::Env::id`] of the jump environment on `robot`: `jump/<robot name>`.
pub fn env_id(robot: &Robot) -> String {
    format!("jump/{}", robot.name())
}

impl Env for JumpEnv {
    /// [`env_id`]: a checkpoint or policy trained here is refused on another robot.
    fn id(&self) -> String {
        env_id(&self.robot)
    }

    type Error = Error;

    fn observation_dim(&self) -> usize {
        OBSERVATION_DIM
    }

    fn action_dim(&self) -> usize {
        ACTION_DIM
    }

    fn reset(&mut self, seed: u64) -> Result<Vec<f64>> {
        self.reset_episode(seed)
    }

    fn step(&mut self, action: &[f64]) -> Result<Step> {
        self.step_episode(action)
    }
}

/// Physics ticks one episode of `reference` takes (pre-settle + trajectory + landing hold),
/// when it does not end early.
pub fn episode_ticks(settings: &EnvSettings, reference: &JumpReference) -> usize {
    (settings.pre_settle_s * 1000.0).round() as usize
        + reference.samples.len()
        + (settings.landing.settle_s * 1000.0).round() as usize
}
