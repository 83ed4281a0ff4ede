#![doc = include_str!("../README.md")]

mod error;
mod io;
mod observation;
pub mod runner;
pub mod safety;

pub use error::{Error, Result};
pub use io::{IoError, MotorCommand, RobotIo};
pub use observation::{
    Field, HISTORY_LEN, OBSERVATION_DIM, Observation, STATE_DIM, STATE_FIELDS, StateValues,
    field_offset,
};
// What a jump tracks is the controller's (jump-control), its poses a1-model's.
pub use a1_model::PlanarPose;
pub use jump_control::JumpReference;
pub use runner::{
    ACTION_DIM, Event, JumpRunner, OffsetPolicy, Run, RunOutcome, RunnerSettings, SacOffsets,
    Stage, Tick, ZeroOffsets, joint_state,
};
pub use safety::{EStop, Fault, SafetyLayer, SafetySettings, SafetyStats};
