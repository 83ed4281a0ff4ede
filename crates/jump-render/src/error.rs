//! The crate's error type.

use std::path::PathBuf;

/// What can go wrong when drawing or writing a picture.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// A pose, obstacle or view value is NaN or infinite.
    #[error("{what} is not finite")]
    NonFinite {
        /// The value, e.g. `frame 3 base_pos_world_m`.
        what: String,
    },
    /// The base quaternion has (nearly) zero norm, so it names no orientation.
    #[error("frame {index}: base_quat_wxyz has zero norm")]
    ZeroQuaternion {
        /// Index of the frame in the slice given.
        index: usize,
    },
    /// An image side is zero.
    #[error("image size {width_px}x{height_px} px: both sides must be > 0")]
    ZeroSize {
        /// Asked width, px.
        width_px: u32,
        /// Asked height, px.
        height_px: u32,
    },
    /// An image side is too large (GIF stores sizes as 16 bits; this crate caps every image there).
    #[error("image size {width_px}x{height_px} px: each side must be at most {max_px}")]
    TooLarge {
        /// Asked width, px.
        width_px: u64,
        /// Asked height, px.
        height_px: u64,
        /// The largest side, px.
        max_px: u32,
    },
    /// A scale, margin, line width or size in the view is negative or zero where it must not be.
    #[error("view setting {field} = {value}: {rule}")]
    BadViewSetting {
        /// The field of `View`, e.g. `framing.m_per_px`.
        field: &'static str,
        /// Its value.
        value: f64,
        /// What it must be.
        rule: &'static str,
    },
    /// An obstacle has `x_min_m >= x_max_m` or a height that is not > 0.
    #[error(
        "obstacle {index}: x_min_m {x_min_m} must be < x_max_m {x_max_m} and height_m {height_m} > 0"
    )]
    BadObstacle {
        /// Index of the obstacle in the slice given.
        index: usize,
        /// Its left edge, m.
        x_min_m: f64,
        /// Its right edge, m.
        x_max_m: f64,
        /// Its height, m.
        height_m: f64,
    },
    /// No frames were given.
    #[error("no frames to draw")]
    NoFrames,
    /// A snapshot strip asked for more frames than there are (or for none).
    #[error("snapshot strip of {asked} frames out of {available}: ask for 1 to {available}")]
    StripCount {
        /// Frames asked for.
        asked: usize,
        /// Frames available.
        available: usize,
    },
    /// An image's data does not have `width * height * 3` bytes.
    #[error("image of {width}x{height} px has {got} bytes of data, expected {expected}")]
    DataLength {
        /// Width, px.
        width: u32,
        /// Height, px.
        height: u32,
        /// `width * height * 3`.
        expected: usize,
        /// Bytes present.
        got: usize,
    },
    /// The frames of an animation differ in size.
    #[error("animation frame {index} is {got_width}x{got_height} px, frame 0 is {width}x{height}")]
    FrameSizeMismatch {
        /// Index of the odd frame.
        index: usize,
        /// Width of frame 0, px.
        width: u32,
        /// Height of frame 0, px.
        height: u32,
        /// Width of the odd frame, px.
        got_width: u32,
        /// Height of the odd frame, px.
        got_height: u32,
    },
    /// A frame rate that is not finite and > 0.
    #[error("frame rate {fps} fps: must be finite and > 0")]
    BadFrameRate {
        /// The rate asked for, frames per second.
        fps: f64,
    },
    /// A file could not be written (or renamed into place).
    #[error("writing {path}")]
    Io {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        #[source]
        source: std::io::Error,
    },
    /// The PNG or GIF encoder failed.
    #[error("encoding {format}")]
    Encode {
        /// `"PNG"` or `"GIF"`.
        format: &'static str,
        /// The encoder's error (boxed so the encoders' types stay out of this crate's API).
        #[source]
        source: Box<dyn std::error::Error + Send + Sync>,
    },
}

/// `Result` with this crate's [`Error`].
pub type Result<T> = std::result::Result<T, Error>;
