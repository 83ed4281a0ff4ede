//! Error type of the crate.

/// Everything that can go wrong in this crate: bad parameters or malformed inputs.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A motor or battery constant is zero, negative, NaN or infinite.
    #[error("motor parameter `{name}` must be finite and > 0, got {value}")]
    InvalidParameter {
        /// Field name in [`crate::MotorParams`].
        name: &'static str,
        /// The offending value.
        value: f64,
    },
    /// Two slices that must have one entry per motor differ in length.
    #[error("`{what}` has {got} entries, expected {expected} (one per motor)")]
    LengthMismatch {
        /// Which argument.
        what: &'static str,
        /// Expected length (the number of motors).
        expected: usize,
        /// Length given.
        got: usize,
    },
    /// More motors than a [`crate::MotorMask`] can hold.
    #[error("{got} motors given, at most {max} are supported")]
    TooManyMotors {
        /// Motors given.
        got: usize,
        /// [`crate::MAX_MOTORS`].
        max: usize,
    },
    /// A limit-mode name that is not one of [`crate::LimitMode::name`]'s.
    #[error("unknown limit mode '{name}' (known: {known})")]
    UnknownLimitMode {
        /// The name given.
        name: String,
        /// The valid names, comma-separated.
        known: String,
    },
    /// An [`crate::Actuator`] setting is out of range: a delay or strength negative or not
    /// finite, a tick not positive.
    #[error(
        "actuator setting `{name}` is out of range (a delay and a strength must be finite and >= 0, a tick > 0): {value}"
    )]
    InvalidActuator {
        /// `delay_s`, `dt_s` or `strength`.
        name: &'static str,
        /// The offending value.
        value: f64,
    },
    /// An input torque or speed is NaN or infinite.
    #[error("`{what}[{index}]` is not finite: {value}")]
    NonFinite {
        /// Which argument (`"torque_nm"` or `"speed_rad_s"`).
        what: &'static str,
        /// Motor index.
        index: usize,
        /// The offending value.
        value: f64,
    },
}

/// Result type of the crate.
pub type Result<T> = std::result::Result<T, Error>;
