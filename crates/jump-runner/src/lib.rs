#![doc = include_str!("../README.md")]

mod error;
mod io;
mod observation;
mod reference;
pub mod runner;
pub mod safety;

pub use error::{Error, Result};
pub use io::{IoError, MotorCommand, RobotIo};
pub use observation::{
    Field, HISTORY_LEN, OBSERVATION_DIM, Observation, STATE_DIM, STATE_FIELDS, StateValues,
    field_offset,
};
pub use reference::{JumpReference, PlanarPose};
pub use runner::{
    ACTION_DIM, Event, JumpRunner, OffsetPolicy, Run, RunOutcome, RunnerSettings, SacOffsets,
    Stage, Tick, ZeroOffsets, joint_state,
};
pub use safety::{EStop, Fault, SafetyLayer, SafetySettings, SafetyStats};
