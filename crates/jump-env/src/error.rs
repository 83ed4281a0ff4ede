//! The crate's error type.

/// Errors of the jump environment.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A preset name that does not exist.
    #[error("unknown {kind} preset '{name}' (known: {known})")]
    UnknownPreset {
        /// "noise", "gains", ...
        kind: &'static str,
        /// The name given.
        name: String,
        /// The names that exist.
        known: String,
    },
    /// A setting is out of range.
    #[error("invalid setting {field}: {reason}")]
    InvalidSetting {
        /// The setting.
        field: &'static str,
        /// Why.
        reason: String,
    },
    /// A reference trajectory is unusable.
    #[error("invalid reference trajectory '{name}': {reason}")]
    InvalidReference {
        /// The trajectory's name.
        name: String,
        /// Why.
        reason: String,
    },
    /// A trajectory file or folder could not be loaded.
    #[error("trajectory library {path}: {reason}")]
    Library {
        /// The file or folder.
        path: String,
        /// What went wrong.
        reason: String,
    },
    /// An action of the wrong length or with NaN.
    #[error("invalid action: {reason}")]
    InvalidAction {
        /// Why.
        reason: String,
    },
    /// `step` was called before `reset` or after the episode ended.
    #[error("step called with no episode running (call reset first)")]
    NoEpisode,
    /// The simulator failed (other than an instability, which ends the episode with a flag).
    #[error("simulator error")]
    Sim(#[source] sim_mujoco::Error),
    /// The controller rejected its inputs.
    #[error("controller error")]
    Control(#[source] jump_control::Error),
    /// The env cannot represent some effects of a model overlay
    /// ([`crate::EnvSettings::with_overlay`]).
    #[error("the jump environment cannot represent {effects}")]
    UnsupportedByEnv {
        /// The effects with their values and the reason, e.g. `encoder-offset-fr-hip = 0.01 rad
        /// (...)`.
        effects: String,
    },
    /// A model overlay's effects could not be read (an unknown name, a value out of range).
    #[error("model overlay")]
    Overlay(#[source] model_gap::Error),
    /// The jump runner failed (a back-end error other than an instability).
    #[error("jump runner")]
    Runner(#[source] jump_runner::Error),
    /// The motor limits rejected their inputs.
    #[error("motor-limit error")]
    Limits(#[source] motor_limits::Error),
}

impl From<jump_control::Error> for Error {
    fn from(e: jump_control::Error) -> Self {
        match e {
            jump_control::Error::InvalidReference { name, reason } => {
                Self::InvalidReference { name, reason }
            }
            other => Self::Control(other),
        }
    }
}

impl From<jump_runner::Error> for Error {
    fn from(e: jump_runner::Error) -> Self {
        match e {
            jump_runner::Error::InvalidSetting { field, reason } => {
                Self::InvalidSetting { field, reason }
            }
            jump_runner::Error::InvalidAction { reason } => Self::InvalidAction { reason },
            jump_runner::Error::Control(c) => c.into(),
            jump_runner::Error::Limits(l) => Self::Limits(l),
            other => Self::Runner(other),
        }
    }
}

/// Result alias of this crate.
pub type Result<T> = std::result::Result<T, Error>;
