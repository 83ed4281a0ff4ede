//! [`RobotIo`]: what the jump runner needs from a robot, simulated or real. A back end reads the
//! joint and trunk state, takes one [`MotorCommand`] per 1 kHz tick, and has a clock.
//!
//! The MuJoCo back end (`jump_env::SimPlant`) advances its physics by one tick in
//! [`RobotIo::write`]; a hardware driver would send the command to the motor drivers and return.
//! Wrap a hardware back end in [`crate::SafetyLayer`] so that torque and speed limits, the
//! watchdog and the emergency stop sit between the runner and the motors.

use a1_model::{NUM_JOINTS, RobotState};

/// One command for the 12 motors, in a1-model's joint order.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum MotorCommand {
    /// Joint torques (N m).
    Torque([f64; NUM_JOINTS]),
    /// The motors' own damping mode: each drive applies `-kd * qdot` from its own encoder, at
    /// its own rate, whatever the state the controller last read (Unitree's drives offer this
    /// mode; it is what a damped stop sends, because it needs no fresh state).
    Damping {
        /// Damping gain (N m s/rad).
        kd_nm_s_per_rad: f64,
    },
}

/// Why a back end could not read or write.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum IoError {
    /// The simulator became unstable; the episode is lost (not a fault of the caller).
    #[error("the simulation became unstable at t = {time_s} s: {reason}")]
    Unstable {
        /// Simulation time (s).
        time_s: f64,
        /// What the simulator reported.
        reason: String,
    },
    /// The command was refused (e.g. a NaN torque); nothing was sent.
    #[error("command refused: {0}")]
    Refused(String),
    /// The safety layer has latched a damped stop; the command was replaced by damping.
    #[error("safety stop: {0}")]
    SafetyStop(crate::safety::Fault),
    /// Any other back-end failure (a driver timeout, a closed socket, ...).
    #[error("robot back end: {0}")]
    Backend(String),
}

/// A robot the runner can drive. Implementations must not allocate in `read_state`, `write` or
/// `now_s` once running (the runner's tick is allocation-free, tested with a counting
/// allocator).
pub trait RobotIo {
    /// Writes the newest state into `out`.
    ///
    /// # Errors
    /// [`IoError::Backend`] if no state can be read.
    fn read_state(&mut self, out: &mut RobotState) -> Result<(), IoError>;

    /// Sends the command for this tick (a simulator steps its physics once).
    ///
    /// # Errors
    /// [`IoError::Unstable`] from a simulator, [`IoError::Refused`] for an invalid command,
    /// [`IoError::Backend`] otherwise.
    fn write(&mut self, command: &MotorCommand) -> Result<(), IoError>;

    /// The back end's clock (s): simulation time, or a monotonic wall clock on hardware.
    fn now_s(&self) -> f64;
}

impl<R: RobotIo + ?Sized> RobotIo for &mut R {
    fn read_state(&mut self, out: &mut RobotState) -> Result<(), IoError> {
        (**self).read_state(out)
    }
    fn write(&mut self, command: &MotorCommand) -> Result<(), IoError> {
        (**self).write(command)
    }
    fn now_s(&self) -> f64 {
        (**self).now_s()
    }
}
