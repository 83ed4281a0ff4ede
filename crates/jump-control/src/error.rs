//! Error type of the crate.

/// Everything that can go wrong in the tracking controller.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A gain, bound or damping in [`crate::ControllerSettings`] is negative, zero where it must
    /// be positive, or not finite (or another tunable of this crate out of its range, such as
    /// the `max_violation` of [`crate::JumpReference::from_trajectory`]).
    #[error("controller setting `{name}` is invalid ({requirement}): {value}")]
    InvalidSetting {
        /// Field name.
        name: &'static str,
        /// What it must satisfy.
        requirement: &'static str,
        /// The offending value.
        value: f64,
    },
    /// An input (reference, measured state or offsets) is NaN or infinite.
    #[error("`{what}[{index}]` is not finite: {value}")]
    NonFinite {
        /// Which input, e.g. `"state.q_rad"`.
        what: &'static str,
        /// Index in that input (joint index, or `3 * leg + axis` for foot vectors).
        index: usize,
        /// The offending value.
        value: f64,
    },
    /// A slice handed to a constructor has the wrong length.
    #[error("`{what}` has {got} entries, expected {expected}")]
    LengthMismatch {
        /// Which argument.
        what: &'static str,
        /// Expected length.
        expected: usize,
        /// Length given.
        got: usize,
    },
    /// A gain-set name that is not one of [`crate::GainPreset::name`]'s.
    #[error("unknown gains '{name}' (known: {known})")]
    UnknownGainPreset {
        /// The name given.
        name: String,
        /// The valid names, comma-separated.
        known: String,
    },
    /// A jump reference is unusable: a trajectory file that does not fit the robot, was not
    /// solved, or has no flight; or non-finite or inconsistent samples.
    #[error("invalid reference trajectory '{name}': {reason}")]
    InvalidReference {
        /// The trajectory's name.
        name: String,
        /// Why.
        reason: String,
    },
    /// The motor limits rejected their parameters or input.
    #[error("motor limits")]
    MotorLimits(#[from] motor_limits::Error),
}

/// Result type of the crate.
pub type Result<T> = std::result::Result<T, Error>;
