//! The crate's error type.

use std::path::PathBuf;

/// Errors of the model-gap workflow. Each log error names the line (1-based, counting every line
/// of the file) and the column, so a user can open the file and fix it.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// Reading or writing a file failed.
    #[error("I/O error on {path}: {source}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
    /// The file does not start with the `# jumpctl-measured-log schema_version=N` line.
    #[error(
        "line 1: missing schema line; a measured log must start with \
         '# jumpctl-measured-log schema_version=1' (see docs/measured-log-format.md), found {found:?}"
    )]
    MissingSchemaLine {
        /// What the first line held.
        found: String,
    },
    /// The schema version is not one this build understands.
    #[error(
        "line {line}: unknown schema version {found:?}; this build reads version(s) {supported:?}"
    )]
    UnknownSchemaVersion {
        /// Line of the schema declaration.
        line: usize,
        /// The version in the file.
        found: String,
        /// Versions this build reads.
        supported: Vec<u32>,
    },
    /// A required column is absent from the header.
    #[error("line {line}: missing column '{column}' in the header")]
    MissingColumn {
        /// Header line.
        line: usize,
        /// The missing column.
        column: String,
    },
    /// The same column appears twice.
    #[error("line {line}: duplicate column '{column}'")]
    DuplicateColumn {
        /// Header line.
        line: usize,
        /// The repeated column.
        column: String,
    },
    /// A column has the right quantity but a unit other than the SI one the format requires.
    #[error(
        "line {line}, column '{column}': wrong unit; the format requires SI units, expected a column named '{expected}'"
    )]
    WrongUnit {
        /// Header line.
        line: usize,
        /// The column as found.
        column: String,
        /// The column name with the right unit.
        expected: String,
    },
    /// The header names a different number of joints than the A1's 12 (or unknown joint names).
    #[error(
        "line {line}: wrong joint count for '{quantity}': found {found} column(s) {columns:?}, expected the 12 A1 joints \
         FR_hip, FR_thigh, FR_calf, FL_..., RR_..., RL_..."
    )]
    JointCount {
        /// Header line.
        line: usize,
        /// Which per-joint quantity ("q", "qd", "tau_cmd").
        quantity: &'static str,
        /// How many matching columns were found.
        found: usize,
        /// Columns that look like joint columns of this quantity but are not the A1's 12.
        columns: Vec<String>,
    },
    /// A column the format does not define (typos would otherwise silently drop data).
    #[error("line {line}: unknown column '{column}' (prefix extra columns with 'x_' to keep them)")]
    UnknownColumn {
        /// Header line.
        line: usize,
        /// The column.
        column: String,
    },
    /// A data row has the wrong number of fields.
    #[error("line {line}: expected {expected} fields, found {found}")]
    RowLength {
        /// Line of the row.
        line: usize,
        /// Number of header columns.
        expected: usize,
        /// Number of fields in the row.
        found: usize,
    },
    /// A field is not a number.
    #[error("line {line}, column '{column}': cannot parse {text:?} as a number")]
    Parse {
        /// Line of the row.
        line: usize,
        /// Column name.
        column: String,
        /// The text found.
        text: String,
    },
    /// A field is NaN or infinite.
    #[error("line {line}, column '{column}': non-finite value {text:?}")]
    NonFinite {
        /// Line of the row.
        line: usize,
        /// Column name.
        column: String,
        /// The text found.
        text: String,
    },
    /// A value is outside what its unit allows (e.g. degrees in a radian column).
    #[error("line {line}, column '{column}': implausible value {value} ({reason})")]
    Implausible {
        /// Line of the row.
        line: usize,
        /// Column name.
        column: String,
        /// The value.
        value: f64,
        /// Why it is implausible.
        reason: &'static str,
    },
    /// Time does not increase strictly.
    #[error(
        "line {line}, column 'time_s': time {time_s} does not increase (previous row: {previous_s})"
    )]
    NonMonotonicTime {
        /// Line of the row.
        line: usize,
        /// Its time.
        time_s: f64,
        /// The previous row's time.
        previous_s: f64,
    },
    /// A log (or its decompressed text) is larger than the reader accepts.
    #[error(
        "{path}: the log {what} more than {limit_bytes} bytes (ReadOptions::max_bytes); split \
         it, or raise the limit"
    )]
    LogTooLarge {
        /// The file.
        path: std::path::PathBuf,
        /// "is" (plain text) or "decompresses to" (gzip).
        what: &'static str,
        /// The limit.
        limit_bytes: u64,
    },
    /// More rows were corrupt than the reader was allowed to skip.
    #[error("{skipped} corrupt rows exceed the allowed maximum {max}; first: {first}")]
    TooManyCorruptRows {
        /// Rows that were corrupt.
        skipped: usize,
        /// The allowed maximum.
        max: usize,
        /// Description of the first corrupt row.
        first: String,
    },
    /// The log holds too little data for the requested operation.
    #[error("not enough data: {what}")]
    NotEnoughData {
        /// What was missing.
        what: String,
    },
    /// The CSV layer failed (e.g. invalid UTF-8).
    #[error("line {line}: malformed CSV: {message}")]
    Csv {
        /// Line where the problem was found.
        line: usize,
        /// The CSV reader's message.
        message: String,
    },
    /// A metadata line the workflow reads (`# base=...`) holds a value it does not know.
    #[error("line {line}: metadata {key}={value:?}: {reason}")]
    BadMetadata {
        /// Line of the file (1-based; 0 when the log did not come from a file).
        line: usize,
        /// The key.
        key: String,
        /// The value found.
        value: String,
        /// What is expected.
        reason: String,
    },
    /// A length of the comparison settings (the shooting window, the compare interval, the
    /// smoothing half-width, the noise-floor lead) does not fit the log it is applied to.
    #[error(
        "{setting} = {value_s} s does not fit the log ({duration_s:.3} s, {rows} rows at \
         {rate_hz:.1} Hz): {reason}"
    )]
    WindowDoesNotFit {
        /// The setting, e.g. `window_s`.
        setting: &'static str,
        /// Its value (s).
        value_s: f64,
        /// The log's duration, first to last row (s).
        duration_s: f64,
        /// The log's number of rows.
        rows: usize,
        /// The log's rate (Hz): one over its median time step.
        rate_hz: f64,
        /// What is required.
        reason: String,
    },
    /// A `name=value` effect specification is malformed or names an unknown effect.
    #[error("effect specification {spec:?}: {reason}")]
    EffectSpec {
        /// The offending text.
        spec: String,
        /// What is wrong.
        reason: String,
    },
    /// A setting is out of range.
    #[error("invalid setting {field}: {reason}")]
    InvalidSetting {
        /// The setting.
        field: &'static str,
        /// Why.
        reason: String,
    },
    /// The simulator failed.
    #[error("simulator: {0}")]
    Sim(#[from] sim_mujoco::Error),
    /// The motor-limit model rejected its input.
    #[error("motor limits: {0}")]
    MotorLimits(#[from] motor_limits::Error),
    /// Serializing or parsing an overlay or report file failed.
    #[error("{path}: {message}")]
    Format {
        /// The file.
        path: PathBuf,
        /// What went wrong.
        message: String,
    },
    /// A jump trajectory file cannot be loaded or tracked.
    #[error("trajectory {path}: {message}")]
    Trajectory {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// Drawing a plot failed.
    #[error("plot {path}: {message}")]
    Plot {
        /// The PNG file.
        path: PathBuf,
        /// The backend's message.
        message: String,
    },
}

/// Result alias of this crate.
pub type Result<T> = std::result::Result<T, Error>;

impl Error {
    pub(crate) fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        Self::Io {
            path: path.into(),
            source,
        }
    }
}
