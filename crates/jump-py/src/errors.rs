//! Every error of the bindings and its Python exception, in one place.
//!
//! | Rust error | Python exception |
//! |---|---|
//! | bad input: wrong shape, NaN/inf, unknown preset or limit mode, bad settings, bad action | `ValueError` |
//! | `step` before `reset` (or after the episode ended), `render` before the first `reset` | `RuntimeError` |
//! | the simulator failed (other than an instability, which ends the episode) | `a1jump.SimulationError` (a `RuntimeError`) |
//! | a trajectory file or measured log that cannot be read | `OSError` |
//! | the optimizer's QP set-up failed | `RuntimeError` |
//! | a feature that is not built yet | `NotImplementedError` |

use pyo3::exceptions::{PyNotImplementedError, PyOSError, PyRuntimeError, PyValueError};
use pyo3::{PyErr, create_exception};

create_exception!(
    a1jump,
    SimulationError,
    PyRuntimeError,
    "The MuJoCo simulation failed for a reason other than an instability (an instability ends \
     the episode with reward -w and report['unstable'] = True instead)."
);

/// Errors of the bindings.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// The environment refused its settings or inputs, or the simulator failed.
    #[error(transparent)]
    Env(#[from] jump_env::Error),
    /// The trajectory optimizer refused its inputs.
    #[error(transparent)]
    Trajopt(#[from] jump_trajopt::Error),
    /// A trajectory file could not be read or is malformed.
    #[error(transparent)]
    Data(#[from] jump_data::Error),
    /// The model-gap workflow failed: an unreadable or malformed log, a bad effect spec or
    /// setting, or the simulator.
    #[error(transparent)]
    Gap(model_gap::Error),
    /// The side-view renderer refused its inputs (a zero or too large image size, a
    /// non-finite state).
    #[error(transparent)]
    Render(#[from] jump_render::Error),
    /// `render()` before the first `reset()`: there is no state to draw.
    #[error("render() before reset(): there is no state to draw yet; call reset() first")]
    NoState,
    /// The motor limits refused their inputs.
    #[error(transparent)]
    Limits(#[from] motor_limits::Error),
    /// A robot folder (`robot=`) that does not load: a missing or malformed `robot.toml` or
    /// URDF.
    #[error(transparent)]
    Robot(#[from] a1_model::Error),
    /// An array of the wrong shape.
    #[error("`{what}` has shape {got:?}, expected {expected}")]
    Shape {
        /// Which argument.
        what: &'static str,
        /// The expected shape, in words.
        expected: String,
        /// The shape given.
        got: Vec<usize>,
    },
    /// A NaN or infinite input.
    #[error("`{what}` has a non-finite value {value} at flat index {index}")]
    NonFinite {
        /// Which argument.
        what: &'static str,
        /// Index into the flattened array.
        index: usize,
        /// The value.
        value: f64,
    },
    /// A name that is not one of the known choices.
    #[error("unknown {kind} '{name}' (known: {known})")]
    UnknownName {
        /// What kind of name ("limit mode", "motor parameters").
        kind: &'static str,
        /// The name given.
        name: String,
        /// The known names.
        known: String,
    },
    /// A settings document that does not parse into the settings struct.
    #[error("invalid {what}{}: {source}", if path.is_empty() { String::new() } else { format!(" at `{path}`") })]
    Settings {
        /// Which settings.
        what: &'static str,
        /// The dotted path of the field that does not fit (empty when unknown).
        path: String,
        /// The parser's message (names the unknown or mistyped field).
        #[source]
        source: serde_json::Error,
    },
    /// A scalar argument out of range.
    #[error("invalid argument `{name}`: {reason}")]
    Argument {
        /// The argument.
        name: &'static str,
        /// Why.
        reason: String,
    },
    /// A feature that is not built yet.
    #[error("{what} is not supported yet: {why}")]
    NotImplemented {
        /// The feature.
        what: &'static str,
        /// Why and what to use instead.
        why: &'static str,
    },
    /// An earlier call panicked while holding the environment; it cannot be used any more.
    #[error("the environment is unusable after an internal panic in an earlier call")]
    Poisoned,
}

/// Result alias of the bindings.
pub type Result<T> = std::result::Result<T, Error>;

/// The message of `e` followed by its chain of sources.
fn message(e: &(dyn std::error::Error + 'static)) -> String {
    let mut text = e.to_string();
    let mut source = e.source();
    while let Some(s) = source {
        let s_text = s.to_string();
        if !text.contains(&s_text) {
            text.push_str(": ");
            text.push_str(&s_text);
        }
        source = s.source();
    }
    text
}

impl From<Error> for PyErr {
    fn from(e: Error) -> Self {
        let text = message(&e);
        match &e {
            Error::Env(env) => match env {
                jump_env::Error::NoEpisode => PyRuntimeError::new_err(text),
                jump_env::Error::Sim(_) => SimulationError::new_err(text),
                _ => PyValueError::new_err(text),
            },
            Error::Trajopt(t) => match t {
                jump_trajopt::Error::Io { .. }
                | jump_trajopt::Error::Trajectory(jump_data::Error::Io { .. }) => {
                    PyOSError::new_err(text)
                }
                jump_trajopt::Error::QpSetup { .. }
                | jump_trajopt::Error::SparseAssembly { .. } => PyRuntimeError::new_err(text),
                _ => PyValueError::new_err(text),
            },
            Error::Data(d) => match d {
                jump_data::Error::Io { .. } => PyOSError::new_err(text),
                _ => PyValueError::new_err(text),
            },
            Error::Gap(g) => match g {
                model_gap::Error::Io { .. } => PyOSError::new_err(text),
                model_gap::Error::Sim(_) => SimulationError::new_err(text),
                _ => PyValueError::new_err(text),
            },
            Error::Robot(r) => match r {
                a1_model::Error::Io { .. } => PyOSError::new_err(text),
                _ => PyValueError::new_err(text),
            },
            Error::NotImplemented { .. } => PyNotImplementedError::new_err(text),
            Error::Poisoned | Error::NoState => PyRuntimeError::new_err(text),
            Error::Limits(_)
            | Error::Render(_)
            | Error::Shape { .. }
            | Error::NonFinite { .. }
            | Error::UnknownName { .. }
            | Error::Settings { .. }
            | Error::Argument { .. } => PyValueError::new_err(text),
        }
    }
}
