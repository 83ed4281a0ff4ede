//! The crate's error type.

use crate::io::IoError;

/// Errors of the jump runner.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A setting is out of range.
    #[error("invalid setting {field}: {reason}")]
    InvalidSetting {
        /// The setting (dotted path).
        field: &'static str,
        /// Why.
        reason: String,
    },
    /// An action of the wrong length or with NaN, or the policy failed.
    #[error("invalid action: {reason}")]
    InvalidAction {
        /// Why.
        reason: String,
    },
    /// A contact tick was asked for before the decision's action was given.
    #[error("a contact-phase tick needs the policy's action first (JumpRunner::set_action)")]
    NoAction,
    /// A tick was asked for after the run ended.
    #[error("the run has ended")]
    Finished,
    /// The controller rejected its inputs (e.g. a NaN state).
    #[error("controller error")]
    Control(#[source] jump_control::Error),
    /// The motor limits rejected their inputs.
    #[error("motor-limit error")]
    Limits(#[source] motor_limits::Error),
    /// The robot back end failed (other than a simulator instability, which ends the run with a
    /// flag).
    #[error("robot back end")]
    Io(#[source] IoError),
}

/// Result alias of this crate.
pub type Result<T> = std::result::Result<T, Error>;
