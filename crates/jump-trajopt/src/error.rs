//! Error type of the crate.
//!
//! `Err` means malformed input (bad settings, wrong shapes, unwritable files). A solve that does not
//! converge is *not* an error: it returns a [`crate::Solution`] whose status says so.

use std::path::PathBuf;

/// Errors of jump-trajopt.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A phase duration is not a positive whole number of grid steps.
    #[error(
        "phase {phase} lasts {duration_s} s, which is not a positive multiple of the {dt_s} s grid step"
    )]
    PhaseNotOnGrid {
        /// Phase name.
        phase: &'static str,
        /// The requested duration.
        duration_s: f64,
        /// The grid step.
        dt_s: f64,
    },
    /// A setting is out of its valid range (or not finite).
    #[error("setting `{name}` = {value} is invalid: {reason}")]
    InvalidSetting {
        /// Setting name.
        name: &'static str,
        /// The offending value.
        value: f64,
        /// What the valid range is.
        reason: &'static str,
    },
    /// A name that is not one of a choice's names (an NLP method, a QP backend).
    #[error("unknown {kind} '{name}' (known: {known})")]
    UnknownName {
        /// What was named (`"NLP method"`, `"QP backend"`).
        kind: &'static str,
        /// The name given.
        name: String,
        /// The valid names, comma-separated.
        known: String,
    },
    /// The goal is outside the range this optimizer accepts.
    #[error("goal (x = {x_m} m, z = {z_m} m) is outside the reachable range {range}")]
    GoalOutOfRange {
        /// Forward distance of the goal.
        x_m: f64,
        /// Height of the goal.
        z_m: f64,
        /// Human-readable description of the accepted range.
        range: &'static str,
    },
    /// The initial or landing leg configuration cannot be placed on the ground (feet above the hips,
    /// joint limits violated, ...).
    #[error("leg configuration `{which}` is invalid: {reason}")]
    BadConfiguration {
        /// Which configuration.
        which: &'static str,
        /// Why.
        reason: String,
    },
    /// A warm start does not have the shape of this problem.
    #[error("warm start has {got} knots, the problem has {expected}")]
    WarmStartMismatch {
        /// Number of knots the problem needs.
        expected: usize,
        /// Number of knots supplied.
        got: usize,
    },
    /// The motor parameters are invalid.
    #[error("motor parameters: {source}")]
    Motor {
        /// The motor-limits error.
        #[source]
        source: motor_limits::Error,
    },
    /// The QP solver could not be set up (bad data given to clarabel).
    #[error("QP solver set-up failed: {reason}")]
    QpSetup {
        /// The solver's message.
        reason: String,
    },
    /// Sparse matrix assembly failed (faer).
    #[error("sparse assembly failed: {reason}")]
    SparseAssembly {
        /// The message of faer.
        reason: String,
    },
    /// The library's folder could not be created.
    #[error("trajectory folder {path}: {source}")]
    Io {
        /// The folder.
        path: PathBuf,
        /// The I/O error.
        #[source]
        source: std::io::Error,
    },
    /// A library config (per-goal settings, `assets/trajectories/library.toml`) cannot be
    /// read, does not parse, or holds a bad value.
    #[error("library config {origin}: {reason}")]
    LibraryConfig {
        /// The file (or what the text came from).
        origin: String,
        /// What is wrong, with the key.
        reason: String,
    },
    /// A trajectory file could not be written (or read): its format's error, naming the file.
    #[error(transparent)]
    Trajectory(#[from] jump_data::Error),
}

/// Result alias of this crate.
pub type Result<T> = std::result::Result<T, Error>;
