//! Error type of the crate.
//!
//! `Err` means malformed input (bad settings, wrong shapes, unreadable files). A solve that does not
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
    /// A trajectory file could not be read or written.
    #[error("trajectory file {path}: {source}")]
    Io {
        /// The file.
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
    /// A trajectory file is not valid JSON for the format.
    #[error("trajectory file {path}: invalid JSON: {source}")]
    Json {
        /// The file.
        path: PathBuf,
        /// The parse error.
        #[source]
        source: serde_json::Error,
    },
    /// A trajectory file has a schema version this loader does not know.
    #[error(
        "trajectory file {path}: schema version {found} is not supported (this build reads {supported})"
    )]
    UnknownSchemaVersion {
        /// The file.
        path: PathBuf,
        /// Version found in the file.
        found: u32,
        /// Version this build reads.
        supported: u32,
    },
    /// A field of a trajectory has the wrong shape.
    #[error("trajectory {context}: field `{field}` has {got} entries, expected {expected}")]
    ShapeMismatch {
        /// Which trajectory (file path or description).
        context: String,
        /// The field.
        field: String,
        /// Expected length.
        expected: usize,
        /// Found length.
        got: usize,
    },
    /// A trajectory's sample times do not increase strictly (reversed or repeated time).
    #[error(
        "trajectory {context}: `{field}.t_s` does not increase at sample {index}: {t_s} s after {previous_s} s"
    )]
    NonIncreasingTime {
        /// Which trajectory.
        context: String,
        /// `coarse` or `fine`.
        field: String,
        /// The sample whose time is not after the previous one.
        index: usize,
        /// Its time, s.
        t_s: f64,
        /// The previous sample's time, s.
        previous_s: f64,
    },
    /// A trajectory's `joint_names` are not the robot's joints in the robot's order.
    #[error(
        "trajectory {context}: joint_names[{index}] is `{found}`, expected `{expected}` (the robot's joint order): {reason}"
    )]
    JointNames {
        /// Which trajectory.
        context: String,
        /// Position in `joint_names`.
        index: usize,
        /// The name in the file.
        found: String,
        /// The robot's joint at that position.
        expected: String,
        /// A permuted order, or a joint the robot does not have.
        reason: String,
    },
    /// A joint angle lies far outside the robot's joint limits (e.g. an angle in degrees).
    #[error(
        "trajectory {context}: `{field}.q_rad` sample {sample}, joint `{joint}`: {value_rad} rad is outside the joint's limits [{lower_rad}, {upper_rad}] rad by more than {tolerance_rad} rad (an angle in degrees?)"
    )]
    JointOutOfLimits {
        /// Which trajectory.
        context: String,
        /// `coarse` or `fine`.
        field: String,
        /// Sample index.
        sample: usize,
        /// The joint's name.
        joint: String,
        /// The angle in the file, rad.
        value_rad: f64,
        /// The joint's lower limit, rad.
        lower_rad: f64,
        /// The joint's upper limit, rad.
        upper_rad: f64,
        /// The tolerance allowed beyond the limits, rad.
        tolerance_rad: f64,
    },
    /// A trajectory contains a NaN or infinite number.
    #[error("trajectory {context}: field `{field}` contains a non-finite number")]
    NonFinite {
        /// Which trajectory.
        context: String,
        /// The field.
        field: String,
    },
}

/// Result alias of this crate.
pub type Result<T> = std::result::Result<T, Error>;
