//! [`SimPlant`]: the MuJoCo back end of [`jump_runner::RobotIo`]. A write is one physics step;
//! the plant's actuator effects ([`PlantActuation`]: delay, the plant's own motor limits,
//! strength) act between the command and the simulated joint torques, as a real robot's motors
//! would.

use std::collections::VecDeque;

use a1_model::{NUM_JOINTS, RobotState};
use jump_runner::{IoError, MotorCommand, RobotIo};
use motor_limits::{LimitMode, MotorModel};
use sim_mujoco::Sim;

use crate::error::{Error, Result};
use crate::settings::PlantActuation;

/// The actuator chain between a command and the simulated torques.
#[derive(Clone, Debug)]
struct Actuation {
    delay_s: f64,
    strength: f64,
    limits: Option<LimitMode>,
    motors: MotorModel,
    /// Commanded torques, newest first (only with a delay).
    delay_line: VecDeque<[f64; NUM_JOINTS]>,
}

/// A simulated robot: a [`Sim`] behind [`RobotIo`], with an optional actuator chain.
#[derive(Debug)]
pub struct SimPlant {
    sim: Sim,
    actuation: Option<Actuation>,
    torque_limit_nm: f64,
    applied_nm: [f64; NUM_JOINTS],
}

impl SimPlant {
    /// The ideal plant: commands reach the joints unchanged (clipped only by the URDF effort);
    /// the damping mode's torques stay within `torque_limit_nm` (the motors' limit).
    pub fn ideal(sim: Sim, torque_limit_nm: f64) -> Self {
        Self {
            sim,
            actuation: None,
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
        self.actuation = Some(Actuation {
            delay_s: actuation.delay_s,
            strength: actuation.strength,
            limits,
            motors,
            delay_line: VecDeque::with_capacity((actuation.delay_s / 1e-3) as usize + 3),
        });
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
        let Some(act) = self.actuation.as_mut() else {
            return Ok(*command);
        };
        let mut torque = *command;
        if act.delay_s > 0.0 {
            let x = act.delay_s / 1e-3;
            let n = x.floor() as usize;
            let f = x - n as f64;
            act.delay_line.push_front(*command);
            act.delay_line.truncate(n + 2);
            let line = &act.delay_line;
            let at = |k: usize| line.get(k).or(line.back()).copied();
            if let (Some(a), Some(b)) = (at(n), at(n + 1)) {
                torque = std::array::from_fn(|i| (1.0 - f) * a[i] + f * b[i]);
            }
        }
        if let Some(mode) = act.limits {
            let qdot = self.sim.joint_velocities();
            act.motors
                .apply(mode, &mut torque, &qdot)
                .map_err(|e| IoError::Refused(e.to_string()))?;
        }
        if act.strength != 1.0 {
            for t in &mut torque {
                *t *= act.strength;
            }
        }
        Ok(torque)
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
                let lim = self
                    .actuation
                    .as_ref()
                    .map_or(self.torque_limit_nm, |a| a.motors.torque_limit_nm());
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
