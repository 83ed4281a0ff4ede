//! PNG and animated GIF output, written atomically (temporary file in the same folder, then
//! rename), so a killed run never leaves a half-written picture in place of a good one.

use std::path::Path;

use crate::error::{Error, Result};
use crate::image::RgbImage;

fn io_error(path: &Path, source: std::io::Error) -> Error {
    Error::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// Writes `bytes` to `path` through a temporary file beside it and a rename.
///
/// # Errors
///
/// [`Error::Io`] if the folder cannot be created or the file written or renamed.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let dir = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    std::fs::create_dir_all(dir).map_err(|e| io_error(dir, e))?;
    atomic_file::write_atomic(path, bytes).map_err(|e| io_error(path, e))
}

fn encode_error<E: std::error::Error + Send + Sync + 'static>(
    format: &'static str,
) -> impl Fn(E) -> Error {
    move |e| Error::Encode {
        format,
        source: Box::new(e),
    }
}

impl RgbImage {
    /// The image as PNG bytes (RGB, 8 bits).
    ///
    /// # Errors
    ///
    /// [`Error::DataLength`]/[`Error::ZeroSize`] for a malformed image, [`Error::Encode`] if
    /// the encoder fails.
    pub fn encode_png(&self) -> Result<Vec<u8>> {
        self.check()?;
        let mut out = Vec::new();
        {
            let mut enc = png::Encoder::new(&mut out, self.width, self.height);
            enc.set_color(png::ColorType::Rgb);
            enc.set_depth(png::BitDepth::Eight);
            let mut writer = enc.write_header().map_err(encode_error("PNG"))?;
            writer
                .write_image_data(&self.data)
                .map_err(encode_error("PNG"))?;
            writer.finish().map_err(encode_error("PNG"))?;
        }
        Ok(out)
    }

    /// Writes the image as a PNG file, atomically.
    ///
    /// # Errors
    ///
    /// As [`RgbImage::encode_png`] and [`write_atomic`].
    pub fn write_png(&self, path: impl AsRef<Path>) -> Result<()> {
        write_atomic(path.as_ref(), &self.encode_png()?)
    }
}

/// The GIF frame delay for `fps`, in the format's unit of 1/100 s (at least 1): 25 fps gives
/// 4 (exact), 30 fps gives 3 (played at 33.3 fps).
///
/// # Errors
///
/// [`Error::BadFrameRate`] unless `fps` is finite and > 0.
pub fn gif_delay_cs(fps: f64) -> Result<u16> {
    if !(fps.is_finite() && fps > 0.0) {
        return Err(Error::BadFrameRate { fps });
    }
    Ok((100.0 / fps).round().clamp(1.0, f64::from(u16::MAX)) as u16)
}

/// The frames as an animated GIF (looping forever) at `fps` (rounded to the format's 1/100 s
/// delays, see [`gif_delay_cs`]). Colours are quantized to 256 per frame (NeuQuant).
///
/// # Errors
///
/// [`Error::NoFrames`], [`Error::FrameSizeMismatch`], [`Error::BadFrameRate`], the errors of
/// [`RgbImage::check`], and [`Error::Encode`] if the encoder fails.
pub fn encode_gif(frames: &[RgbImage], fps: f64) -> Result<Vec<u8>> {
    let delay = gif_delay_cs(fps)?;
    let first = frames.first().ok_or(Error::NoFrames)?;
    for (index, f) in frames.iter().enumerate() {
        f.check()?;
        if (f.width, f.height) != (first.width, first.height) {
            return Err(Error::FrameSizeMismatch {
                index,
                width: first.width,
                height: first.height,
                got_width: f.width,
                got_height: f.height,
            });
        }
    }
    // `RgbImage::check` caps sides at 65 535, so these conversions cannot fail
    let w = u16::try_from(first.width).unwrap_or(u16::MAX);
    let h = u16::try_from(first.height).unwrap_or(u16::MAX);
    let mut out = Vec::new();
    {
        let mut enc = gif::Encoder::new(&mut out, w, h, &[]).map_err(encode_error("GIF"))?;
        enc.set_repeat(gif::Repeat::Infinite)
            .map_err(encode_error("GIF"))?;
        for f in frames {
            let mut frame = gif::Frame::from_rgb_speed(w, h, &f.data, 10);
            frame.delay = delay;
            enc.write_frame(&frame).map_err(encode_error("GIF"))?;
        }
    }
    Ok(out)
}

/// Writes the frames as an animated GIF file, atomically (see [`encode_gif`]).
///
/// # Errors
///
/// As [`encode_gif`] and [`write_atomic`].
pub fn write_gif(path: impl AsRef<Path>, frames: &[RgbImage], fps: f64) -> Result<()> {
    write_atomic(path.as_ref(), &encode_gif(frames, fps)?)
}
