//! [`SimPlant`]: the MuJoCo back end of [`jump_runner::RobotIo`]. A write is one physics step;
//! the plant's actuator effects ([`PlantActuation`]: delay, the plant's own motor limits,
//! strength; motor-limits' [`Actuator`]) act between the command and the simulated joint
//! torques, as a real robot's motors would.

use a1_model::{NUM_JOINTS, RobotState};
use jump_runner::{IoError, MotorCommand, RobotIo};
use motor_limits::{Actuator, LimitMode, MotorModel};
use sim_mujoco::Sim;

use crate::error::{Error, Result};
use crate::settings::PlantActuation;

/// A simulated robot: a [`Sim`] behind [`RobotIo`], with an optional actuator chain.
#[derive(Debug)]
pub struct SimPlant {
    sim: Sim,
    actuator: Option<Actuator<NUM_JOINTS>>,
    /// The motors' torque limit of the damping mode (N m).
    torque_limit_nm: f64,
    applied_nm: [f64; NUM_JOINTS],
}

impl SimPlant {
    /// The ideal plant: commands reach the joints unchanged (clipped only by the URDF effort);
    /// the damping mode's torques stay within `torque_limit_nm` (the motors' limit).
    pub fn ideal(sim: Sim, torque_limit_nm: f64) -> Self {
        Self {
            sim,
            actuator: None,
            torque_limit_nm,
            applied_nm: [0.0; NUM_JOINTS],
        }
    }

    /// Puts the actuator chain of `actuation` between commands and torques from now on (its
    /// delay line starts empty): the plant limits `limits` with the motor constants `motors`
    /// (the plant's own, or the controller's), then the strength.
    ///
    /// # Errors
    /// [`Error::InvalidSetting`] for a negative or NaN delay or strength.
    pub fn set_actuation(
        &mut self,
        actuation: &PlantActuation,
        limits: Option<LimitMode>,
        motors: MotorModel,
    ) -> Result<()> {
        for (field, v) in [
            ("plant_actuation.delay_s", actuation.delay_s),
            ("plant_actuation.strength", actuation.strength),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(Error::InvalidSetting {
                    field,
                    reason: format!("{v} must be a finite number >= 0"),
                });
            }
        }
        // The env steps control and physics in lockstep at 1 kHz (`EnvSettings::validate`).
        let actuator = Actuator::new(
            actuation.delay_s,
            1e-3,
            limits.map(|mode| (motors, mode)),
            actuation.strength,
            None,
        )
        .map_err(Error::Limits)?;
        self.actuator = Some(actuator);
        self.torque_limit_nm = motors.torque_limit_nm();
        Ok(())
    }

    /// The torques the last write applied to the joints (N m).
    pub fn applied_torque_nm(&self) -> &[f64; NUM_JOINTS] {
        &self.applied_nm
    }

    /// The simulator.
    pub fn sim(&self) -> &Sim {
        &self.sim
    }

    /// The simulator, mutably (e.g. to reset it).
    pub fn sim_mut(&mut self) -> &mut Sim {
        &mut self.sim
    }

    /// The commanded torques after the actuator chain, at the joint speeds now.
    fn actuate(
        &mut self,
        command: &[f64; NUM_JOINTS],
    ) -> std::result::Result<[f64; NUM_JOINTS], IoError> {
        let Some(actuator) = self.actuator.as_mut() else {
            return Ok(*command);
        };
        actuator
            .apply(command, &self.sim.joint_velocities())
            .map_err(|e| IoError::Refused(e.to_string()))
    }
}

impl RobotIo for SimPlant {
    fn read_state(&mut self, out: &mut RobotState) -> std::result::Result<(), IoError> {
        self.sim.read_state(out);
        Ok(())
    }

    fn write(&mut self, command: &MotorCommand) -> std::result::Result<(), IoError> {
        let torque = match command {
            MotorCommand::Torque(tau) => self.actuate(tau)?,
            MotorCommand::Damping { kd_nm_s_per_rad } => {
                // The drives' damping mode at the true joint speeds, within the motors' torque
                // limit.
                let qdot = self.sim.joint_velocities();
                let lim = self.torque_limit_nm;
                std::array::from_fn(|i| (-kd_nm_s_per_rad * qdot[i]).clamp(-lim, lim))
            }
        };
        self.applied_nm = torque;
        match self.sim.step(&torque) {
            Ok(()) => Ok(()),
            Err(sim_mujoco::Error::Unstable { time_s, reason }) => {
                Err(IoError::Unstable { time_s, reason })
            }
            Err(e @ sim_mujoco::Error::NonFiniteTorque { .. }) => {
                Err(IoError::Refused(e.to_string()))
            }
            Err(other) => Err(IoError::Backend(other.to_string())),
        }
    }

    fn now_s(&self) -> f64 {
        self.sim.time_s()
    }
}
