//! The crate's error type.

use a1_model::JointId;

/// Errors of the MuJoCo adapter. Simulator instability is an error value, never a panic.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// The MuJoCo library loaded at run time is not the one the bindings were generated for.
    #[error(
        "MuJoCo version mismatch: the loaded libmujoco is {found} but jumpctl's bindings \
         (mujoco-rs 7.0.0+mj-3.17.0) need {expected}; run scripts/setup.sh to install mujoco==3.17.0 \
         into .deps/"
    )]
    VersionMismatch {
        /// Version the bindings target, e.g. "3.17.0".
        expected: String,
        /// Version reported by the loaded library.
        found: String,
    },
    /// MuJoCo rejected the model (URDF/MJCF parse or compile error).
    #[error("MuJoCo could not build the scene ({stage}): {message}")]
    Model {
        /// Which step failed ("parse", "compile", ...).
        stage: &'static str,
        /// MuJoCo's own message.
        message: String,
    },
    /// A joint, body or geom that the robot description names is absent from the compiled model.
    #[error(
        "the MuJoCo model has no {kind} named '{name}' (the robot description and the scene disagree)"
    )]
    MissingElement {
        /// "joint", "body", "site", ...
        kind: &'static str,
        /// The name looked for.
        name: String,
    },
    /// A scene setting is out of its valid range.
    #[error("invalid scene setting {field}: {reason}")]
    InvalidSetting {
        /// The setting's name.
        field: &'static str,
        /// Why it is invalid.
        reason: String,
    },
    /// A torque command is NaN or infinite.
    #[error("non-finite torque command {value} for joint {joint:?}")]
    NonFiniteTorque {
        /// The joint whose command is bad.
        joint: JointId,
        /// The offending value.
        value: f64,
    },
    /// A state given to `reset` is NaN or infinite.
    #[error("non-finite value in the reset state: {field}")]
    NonFiniteState {
        /// Which field.
        field: &'static str,
    },
    /// The simulation became unstable (NaN/inf state, or MuJoCo's own instability warning).
    #[error("simulator instability at t = {time_s:.4} s: {reason}")]
    Unstable {
        /// Simulation time at which it was detected.
        time_s: f64,
        /// What was detected.
        reason: String,
    },
}

impl Error {
    /// A model element the scene needs is absent.
    pub(crate) fn missing(kind: &'static str, name: &str) -> Self {
        Self::MissingElement {
            kind,
            name: name.to_owned(),
        }
    }
}

/// Result alias of this crate.
pub type Result<T> = std::result::Result<T, Error>;
