//! The crate's error type.

use std::path::PathBuf;

/// Everything that can go wrong in this crate.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A setting is out of its valid range.
    #[error("invalid setting `{name}`: {reason}")]
    InvalidSetting {
        /// Name of the setting as written in TOML.
        name: &'static str,
        /// What is wrong with it.
        reason: String,
    },
    /// A vector or matrix has the wrong length.
    #[error("length mismatch for {what}: expected {expected}, got {got}")]
    LengthMismatch {
        /// What was being checked.
        what: &'static str,
        /// Expected length.
        expected: usize,
        /// Actual length.
        got: usize,
    },
    /// The environment returned a non-finite observation or reward.
    #[error("environment returned a non-finite {what} at step {step}")]
    NonFinite {
        /// `"observation"` or `"reward"`.
        what: &'static str,
        /// Environment step counter at which it happened.
        step: u64,
    },
    /// The environment reported an error.
    #[error("environment error")]
    Env {
        /// The environment's own error.
        #[source]
        source: Box<dyn std::error::Error + Send + Sync + 'static>,
    },
    /// Reading or writing a file failed.
    #[error("I/O error on {path}")]
    Io {
        /// The file involved.
        path: PathBuf,
        /// The underlying error.
        #[source]
        source: std::io::Error,
    },
    /// The settings TOML could not be parsed.
    #[error("cannot parse settings TOML")]
    Toml {
        /// The parser's error (names the line and the unknown or bad field).
        #[source]
        source: toml::de::Error,
    },
    /// The file is not a checkpoint of this crate (bad magic bytes).
    #[error("{path} is not a sac checkpoint (bad magic bytes)")]
    NotACheckpoint {
        /// The file involved.
        path: PathBuf,
    },
    /// The checkpoint was written with a format version this build cannot read.
    #[error("{path}: checkpoint format version {found}, this build reads version {supported}")]
    UnsupportedVersion {
        /// The file involved.
        path: PathBuf,
        /// Version found in the file.
        found: u32,
        /// Version this build reads and writes.
        supported: u32,
    },
    /// The checkpoint is truncated or its checksum does not match.
    #[error("{path}: corrupt checkpoint: {reason}")]
    CorruptCheckpoint {
        /// The file involved.
        path: PathBuf,
        /// What check failed.
        reason: String,
    },
    /// The checkpoint is of a different kind (full vs policy-only) than requested.
    #[error("{path}: checkpoint kind `{found}`, expected `{expected}`")]
    WrongCheckpointKind {
        /// The file involved.
        path: PathBuf,
        /// Kind found in the file.
        found: String,
        /// Kind that was requested.
        expected: &'static str,
    },
    /// A checkpoint or policy file made for one environment is used with another
    /// ([`crate::Env::id`]).
    #[error("{path}: made for environment `{recorded}`, not for `{found}`")]
    OtherEnvironment {
        /// The file involved.
        path: PathBuf,
        /// The environment id the file records.
        recorded: String,
        /// The environment it was used with.
        found: String,
    },
    /// The checkpoint's network or environment shapes differ from the ones expected.
    #[error("checkpoint shape mismatch for {what}: checkpoint has {found}, expected {expected}")]
    ShapeMismatch {
        /// What differs (e.g. `"observation dimension"`).
        what: &'static str,
        /// Value in the checkpoint.
        found: String,
        /// Value expected by the caller.
        expected: String,
    },
    /// A run folder has no checkpoint to resume from.
    #[error("no checkpoint to resume from in {dir}")]
    NoCheckpoint {
        /// The run folder.
        dir: PathBuf,
    },
    /// Another process holds the run folder's lock (or it cannot be taken).
    #[error(transparent)]
    RunFolderLock(#[from] atomic_file::LockError),
    /// The replay buffer at its capacity would not fit in the machine's memory.
    #[error(
        "invalid setting `buffer_size`: {capacity} transitions of {bytes_per_transition} bytes \
         need {need_gib:.1} GiB at capacity, the machine has {have_gib:.1} GiB"
    )]
    ReplayTooLarge {
        /// Requested capacity.
        capacity: usize,
        /// Bytes one stored transition takes.
        bytes_per_transition: usize,
        /// GiB the full buffer needs.
        need_gib: f64,
        /// GiB of memory the machine has.
        have_gib: f64,
    },
    /// The rayon thread pool could not be built.
    #[error("cannot build a thread pool with {threads} threads")]
    ThreadPool {
        /// Requested thread count.
        threads: usize,
        /// The underlying error.
        #[source]
        source: rayon::ThreadPoolBuildError,
    },
}

/// Result type of this crate.
pub type Result<T> = std::result::Result<T, Error>;

impl Error {
    pub(crate) fn io(path: impl Into<PathBuf>, source: std::io::Error) -> Self {
        Self::Io {
            path: path.into(),
            source,
        }
    }
}
