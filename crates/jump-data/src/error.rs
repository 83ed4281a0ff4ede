//! Error type of the crate: a file that cannot be read or written, or that does not hold what
//! its format says. Every variant names the file (or the trajectory) and the problem.

use std::path::PathBuf;

/// Errors of jump-data.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A file could not be read or written.
    #[error("{what} {path}: {source}")]
    Io {
        /// What the file is (`"trajectory file"`, `"trace file"`, `"evaluation summary"`).
        what: &'static str,
        /// The file.
        path: PathBuf,
        /// The I/O error.
        #[source]
        source: std::io::Error,
    },
    /// A file is not valid JSON for its format (a missing or mistyped field included).
    #[error("{what} {path}: invalid JSON: {source}")]
    Json {
        /// What the file is.
        what: &'static str,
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
    /// A trace sidecar has a schema version this reader does not know.
    #[error(
        "trace sidecar {path}: schema_version {found} is not supported (this build reads versions {readable:?})"
    )]
    UnknownTraceVersion {
        /// The sidecar.
        path: PathBuf,
        /// Version found in the file.
        found: u32,
        /// Versions this build reads.
        readable: &'static [u32],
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
    /// A file made for one robot is used with another (compared by robot name).
    #[error(
        "{what} {context} is for robot `{recorded}`, not for robot `{robot}`: use it with `--robot` of a `{recorded}` folder, or make one for `{robot}`"
    )]
    OtherRobot {
        /// The kind of file (`trajectory`, ...).
        what: &'static str,
        /// The file.
        context: String,
        /// The robot the file records.
        recorded: String,
        /// The robot it was used with.
        robot: String,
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

/// Reads `path` as text, naming the file as `what` in the error.
pub(crate) fn read_text(what: &'static str, path: &std::path::Path) -> Result<String> {
    std::fs::read_to_string(path).map_err(|source| Error::Io {
        what,
        path: path.to_path_buf(),
        source,
    })
}

/// Writes `bytes` to `path` atomically (a temporary file beside it, then a rename).
pub(crate) fn write_atomic(what: &'static str, path: &std::path::Path, bytes: &[u8]) -> Result<()> {
    atomic_file::write_atomic(path, bytes).map_err(|source| Error::Io {
        what,
        path: path.to_path_buf(),
        source,
    })
}
