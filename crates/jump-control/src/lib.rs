#![doc = include_str!("../README.md")]

pub mod controller;
mod error;
mod jump;
mod reference;
mod settings;

pub use controller::{ControlOutput, TorqueTerms, TrackingController};
pub use error::{Error, Result};
pub use jump::{JumpReference, MAX_ACCEPTED_VIOLATION};
pub use reference::{FootOffsets, JointState, Phase, ReferenceSample};
pub use settings::{
    CartesianGains, ControllerSettings, GainPreset, JointGains, JointOffsetMap, LandingSettings,
};
