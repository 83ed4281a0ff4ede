#![doc = include_str!("../README.md")]

mod actuator;
pub mod algorithm;
mod error;
mod estimate;
mod mask;
mod params;

pub use actuator::Actuator;
pub use algorithm::{LimitMode, LimitReport};
pub use error::{Error, Result};
pub use estimate::{PowerGradient, VoltageConstraint};
pub use mask::{MAX_MOTORS, MotorMask};
pub use params::{MotorModel, MotorParams};
