//! The simulated robot with a set of [`Effects`]: the scene-level ones (friction, damping,
//! armature, payload, foot friction, ground softness) go into MuJoCo's [`SceneSettings`]; the
//! actuator-level ones (delay, strength, voltage and power limits, torque offsets) are applied to
//! the commanded torques before every step by motor-limits' [`Actuator`]; the
//! sensor-side ones (encoder offsets) sit between the simulator and its user: a reset takes the
//! measured angles (the truth is measured minus offset) and the state reports measured angles.

use a1_model::{JointId, JointKind, Leg, NUM_JOINTS};
use motor_limits::{Actuator, LimitMode, MotorModel, MotorParams};
use sim_mujoco::{InitialState, Payload, RobotState, Scene, SceneSettings, Sim};

use crate::effects::{EffectKind, Effects};
use crate::error::Result;

/// Battery power used when only the voltage limit is active (W): never binding.
const UNLIMITED_POWER_W: f64 = 1.0e9;
/// Battery voltage used when only the power limit is active (V): never binding.
const UNLIMITED_VOLTAGE_V: f64 = 1.0e5;

/// The scene settings for `effects` on top of `base` (scene-level effects only).
pub fn scene_settings(base: &SceneSettings, effects: &Effects) -> SceneSettings {
    let mut s = base.clone();
    for (&k, &v) in &effects.0 {
        match k {
            EffectKind::JointFriction => s.joint_friction_nm = Some(v),
            EffectKind::JointDamping => s.joint_damping_nm_s_per_rad = Some(v),
            EffectKind::Armature => s.joint_armature_kg_m2 = v,
            EffectKind::Payload if v > 0.0 => {
                let at = |k| effects.get(k).unwrap_or(0.0);
                s.payload = Some(Payload {
                    mass_kg: v,
                    pos_trunk_m: [
                        at(EffectKind::PayloadX),
                        at(EffectKind::PayloadY),
                        at(EffectKind::PayloadZ),
                    ],
                });
            }
            EffectKind::FootFriction => s.foot_friction = v,
            EffectKind::GroundSoftness => s.ground_solref[0] = v,
            _ => {}
        }
    }
    s
}

/// The actuator-level part of an effect set.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Actuation {
    /// Delay (s).
    pub delay_s: f64,
    /// Torque scale.
    pub strength: f64,
    /// Motor-limit model and mode, if a voltage or power limit is active.
    pub limits: Option<(MotorModel, LimitMode)>,
    /// Constant torque offsets (N m).
    pub offset_nm: [f64; NUM_JOINTS],
}

impl Actuation {
    /// The actuator part of `effects` on motors of constants `motor` (the battery limits the
    /// effects identify replace the motor's).
    ///
    /// # Errors
    /// [`crate::Error::MotorLimits`] if the motor constants are invalid (e.g. a zero voltage).
    pub fn new(effects: &Effects, motor: &MotorParams) -> Result<Self> {
        let v = effects.get(EffectKind::VoltageLimit);
        let p = effects.get(EffectKind::PowerLimit);
        let limits = if v.is_some() || p.is_some() {
            let params = MotorParams {
                battery_voltage_v: v.unwrap_or(UNLIMITED_VOLTAGE_V),
                battery_power_w: p.unwrap_or(UNLIMITED_POWER_W),
                ..*motor
            };
            let mode = if p.is_some() {
                LimitMode::VoltageAndPower
            } else {
                LimitMode::Voltage
            };
            Some((MotorModel::new(params)?, mode))
        } else {
            None
        };
        let mut offset_nm = [0.0; NUM_JOINTS];
        if let Some(o) = effects.get(EffectKind::FrCalfTorqueOffset) {
            offset_nm[JointId {
                leg: Leg::FrontRight,
                kind: JointKind::Calf,
            }
            .index()] = o;
        }
        Ok(Self {
            delay_s: effects
                .get(EffectKind::ActuationDelay)
                .unwrap_or(0.0)
                .max(0.0),
            strength: effects.get(EffectKind::MotorStrength).unwrap_or(1.0),
            limits,
            offset_nm,
        })
    }

    /// The actuator chain of these effects for ticks of `dt_s`, its delay line empty.
    ///
    /// # Errors
    /// [`crate::Error::MotorLimits`] for a delay or strength out of range.
    pub fn actuator(&self, dt_s: f64) -> Result<Actuator<NUM_JOINTS>> {
        Ok(Actuator::new(
            self.delay_s,
            dt_s,
            self.limits,
            self.strength,
            Some(self.offset_nm),
        )?)
    }
}

/// A scene plus the actuator effects: builds [`PlantSim`]s.
#[derive(Clone, Debug)]
pub struct Plant {
    scene: Scene,
    actuation: Actuation,
    effects: Effects,
    substeps: usize,
    /// Encoder offsets (rad): the sensor reads the true angle plus these.
    encoder_offset_rad: [f64; NUM_JOINTS],
}

impl Plant {
    /// The bundled A1 with `effects` on top of `base` scene settings.
    ///
    /// # Errors
    /// As [`Plant::for_robot`].
    pub fn new(base: &SceneSettings, effects: &Effects) -> Result<Self> {
        Self::for_robot(&a1_model::RobotFolder::a1(), base, effects)
    }

    /// `robot` (its URDF and motor constants) with `effects` on top of `base` scene settings.
    ///
    /// # Errors
    /// [`crate::Error::EffectSpec`] for an effect outside its physical range
    /// ([`Effects::check`]), simulator errors building the scene, motor-limit errors.
    pub fn for_robot(
        robot: &a1_model::RobotFolder,
        base: &SceneSettings,
        effects: &Effects,
    ) -> Result<Self> {
        effects.check()?;
        let scene = Scene::build(
            robot.robot(),
            robot.urdf_xml(),
            &scene_settings(base, effects),
        )?;
        Ok(Self {
            scene,
            actuation: Actuation::new(effects, &robot.description().motor)?,
            effects: effects.clone(),
            substeps: 1,
            encoder_offset_rad: effects.encoder_offsets_rad(),
        })
    }

    /// The same plant with `n` (at least 1) simulator steps per [`PlantSim::tick`]: a log row
    /// spans `n` time steps of the scene, its command held (zero-order hold).
    pub fn with_substeps(mut self, n: usize) -> Self {
        self.substeps = n.max(1);
        self
    }

    /// Simulator steps per [`PlantSim::tick`].
    pub fn substeps(&self) -> usize {
        self.substeps
    }

    /// The compiled scene.
    pub fn scene(&self) -> &Scene {
        &self.scene
    }

    /// The effects of this plant.
    pub fn effects(&self) -> &Effects {
        &self.effects
    }

    /// A fresh simulation.
    ///
    /// # Errors
    /// Simulator errors.
    pub fn sim(&self) -> Result<PlantSim> {
        let dt_s = self.scene.settings().timestep_s;
        Ok(PlantSim {
            sim: self.scene.sim()?,
            actuator: self.actuation.actuator(dt_s)?,
            dt_s,
            substeps: self.substeps,
            state: RobotState::default(),
            encoder_offset_rad: self.encoder_offset_rad,
        })
    }
}

/// One simulation of a [`Plant`]: commands in, state out.
pub struct PlantSim {
    sim: Sim,
    /// The actuator effects, with the past commands of the delay.
    actuator: Actuator<NUM_JOINTS>,
    dt_s: f64,
    substeps: usize,
    /// The state as the sensors report it (joint angles with the encoder offsets).
    state: RobotState,
    encoder_offset_rad: [f64; NUM_JOINTS],
}

impl std::fmt::Debug for PlantSim {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("PlantSim")
            .field("time_s", &self.sim.time_s())
            .finish_non_exhaustive()
    }
}

impl PlantSim {
    /// Places the robot. `past_commands` are the commands of the ticks before the start, oldest
    /// first (the delay line is filled with them, each held for the plant's substeps; missing
    /// history repeats the oldest one given, or, with none, the first command).
    ///
    /// # Errors
    /// Simulator errors (non-finite state).
    pub fn reset(
        &mut self,
        init: &InitialState,
        past_commands: &[[f64; NUM_JOINTS]],
    ) -> Result<()> {
        // `init` is what the sensors report; the robot's true angles lack the offsets.
        let mut truth = init.clone();
        for (q, o) in truth.q.iter_mut().zip(&self.encoder_offset_rad) {
            *q -= o;
        }
        self.sim.reset(&truth)?;
        self.read_state();
        let substeps = self.substeps;
        self.actuator.reset_history(
            past_commands
                .iter()
                .rev()
                .flat_map(|c| std::iter::repeat_n(*c, substeps)),
        );
        Ok(())
    }

    /// Number of past commands the delay line needs.
    pub fn history_needed(&self) -> usize {
        self.actuator.history_needed()
    }

    /// The torque the motors apply for command `cmd` now (delay, limits, strength, offsets).
    ///
    /// # Errors
    /// Motor-limit errors (non-finite input).
    fn applied_torque(&mut self, cmd: &[f64; NUM_JOINTS]) -> Result<[f64; NUM_JOINTS]> {
        Ok(self.actuator.apply(cmd, &self.state.qdot)?)
    }

    /// One time step with the commanded torques (N m, a1-model order).
    ///
    /// # Errors
    /// Simulator errors (instability), motor-limit errors.
    pub fn step(&mut self, cmd: &[f64; NUM_JOINTS]) -> Result<()> {
        let tau = self.applied_torque(cmd)?;
        self.sim.step(&tau)?;
        self.read_state();
        Ok(())
    }

    /// Reads the simulator's state as the sensors report it (encoder offsets added).
    fn read_state(&mut self) {
        self.sim.read_state(&mut self.state);
        for (q, o) in self.state.q.iter_mut().zip(&self.encoder_offset_rad) {
            *q += o;
        }
    }

    /// One log tick: [`PlantSim::step`] repeated for the plant's substeps with the same command.
    ///
    /// # Errors
    /// As [`PlantSim::step`].
    pub fn tick(&mut self, cmd: &[f64; NUM_JOINTS]) -> Result<()> {
        for _ in 0..self.substeps {
            self.step(cmd)?;
        }
        Ok(())
    }

    /// The state after the last step or reset, as the sensors report it: joint angles include
    /// the plant's encoder offsets (sensor-side effects), everything else is the truth.
    pub fn state(&self) -> &RobotState {
        &self.state
    }

    /// Time step (s).
    pub fn dt_s(&self) -> f64 {
        self.dt_s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn delay_interpolates_between_ticks_and_strength_scales() {
        let e = Effects::parse("actuation-delay=0.0025,motor-strength=0.5").unwrap_or_default();
        let plant = Plant::new(&SceneSettings::default(), &e).unwrap();
        let mut sim = plant.sim().unwrap();
        let robot = plant.scene().robot().clone();
        let past: Vec<[f64; NUM_JOINTS]> = (0..5).map(|k| [k as f64; NUM_JOINTS]).collect();
        sim.reset(
            &InitialState::at_rest(robot.nominal_standing_height_m(), robot.home_pose()),
            &past,
        )
        .unwrap();
        // Newest first: now = 10, then 4, 3, 2, 1, 0. A 2.5-tick delay is halfway between
        // 2 ticks ago (3) and 3 ticks ago (2): 2.5, times the strength 0.5.
        let tau = sim.applied_torque(&[10.0; NUM_JOINTS]).unwrap();
        assert!((tau[0] - 1.25).abs() < 1e-12, "{}", tau[0]);
    }

    #[test]
    fn voltage_limit_uses_motor_limits() {
        let e = Effects::parse("voltage-limit=10").unwrap_or_default();
        let a = Actuation::new(&e, &MotorParams::a1()).unwrap();
        let (model, mode) = a.limits.unwrap();
        assert_eq!(mode, LimitMode::Voltage);
        assert_eq!(model.battery_voltage_v(), 10.0);
        let p = Actuation::new(
            &Effects::parse("power-limit=300").unwrap_or_default(),
            &MotorParams::a1(),
        )
        .unwrap();
        assert_eq!(p.limits.unwrap().1, LimitMode::VoltageAndPower);
    }
}
