//! The checkpoint container: one file with a version, a JSON header and raw little-endian arrays,
//! protected by a checksum and written atomically.
//!
//! Layout (all integers little-endian):
//!
//! | bytes | content |
//! |-------|---------|
//! | 8 | magic `JSACCKPT` |
//! | 4 | format version `u32` ([`FORMAT_VERSION`]) |
//! | 8 | header length `n` (`u64`) |
//! | n | header, UTF-8 JSON: `{"kind": .., "arrays": [{"name", "dtype", "len"}, ..], "body": ..}` |
//! | .. | the arrays in header order, `len` elements each of `dtype` (`"f32"` or `"f64"`) |
//! | 8 | checksum (`u64`) of every preceding byte (see [`checksum`]) |
//!
//! Writing goes to `<file>.tmp` in the same folder, is flushed to disk, then renamed over the
//! target, so a reader never sees a half-written file.

use std::fs::File;
use std::io::{BufReader, BufWriter, Read, Write};
use std::path::{Path, PathBuf};

use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};

use crate::{Error, Result};

/// Version of the container and of the bodies this build writes and reads.
pub const FORMAT_VERSION: u32 = 1;
const MAGIC: &[u8; 8] = b"JSACCKPT";

/// Streaming checksum: 64-bit words (zero-padded tail) mixed by multiply-rotate, then the length.
#[derive(Clone, Debug)]
struct Checksum {
    h: u64,
    pending: [u8; 8],
    n_pending: usize,
    total: u64,
}

impl Checksum {
    fn new() -> Self {
        Self {
            h: 0xCBF2_9CE4_8422_2325,
            pending: [0; 8],
            n_pending: 0,
            total: 0,
        }
    }
    fn mix(&mut self, w: u64) {
        self.h = (self.h ^ w)
            .wrapping_mul(0x0000_0100_0000_01B3)
            .rotate_left(29);
    }
    fn update(&mut self, mut data: &[u8]) {
        self.total += data.len() as u64;
        if self.n_pending > 0 {
            let take = (8 - self.n_pending).min(data.len());
            self.pending[self.n_pending..self.n_pending + take].copy_from_slice(&data[..take]);
            self.n_pending += take;
            data = &data[take..];
            if self.n_pending < 8 {
                return;
            }
            let w = u64::from_le_bytes(self.pending);
            self.mix(w);
            self.n_pending = 0;
        }
        let mut words = data.chunks_exact(8);
        for c in &mut words {
            let mut b = [0u8; 8];
            b.copy_from_slice(c);
            self.mix(u64::from_le_bytes(b));
        }
        let rest = words.remainder();
        self.pending[..rest.len()].copy_from_slice(rest);
        self.n_pending = rest.len();
    }
    fn finish(&self) -> u64 {
        let mut c = self.clone();
        if c.n_pending > 0 {
            c.pending[c.n_pending..].fill(0);
            let w = u64::from_le_bytes(c.pending);
            c.mix(w);
        }
        let t = c.total;
        c.mix(t);
        c.h
    }
}

/// The checksum the container stores, over `bytes` (exposed for readers in other languages and
/// for tests).
pub fn checksum(bytes: &[u8]) -> u64 {
    let mut c = Checksum::new();
    c.update(bytes);
    c.finish()
}

/// Element type of an array.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum DType {
    /// 32-bit float.
    F32,
    /// 64-bit float.
    F64,
}

/// One entry of the header's array table.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ArrayInfo {
    /// Array name.
    pub name: String,
    /// Element type.
    pub dtype: DType,
    /// Number of elements.
    pub len: u64,
}

#[derive(Serialize, Deserialize)]
struct Header<B> {
    kind: String,
    arrays: Vec<ArrayInfo>,
    body: B,
}

/// A borrowed array to write.
#[derive(Clone, Copy, Debug)]
pub(crate) enum ArrayRef<'a> {
    F32(&'a [f32]),
    F64(&'a [f64]),
}

struct HashWriter<W> {
    inner: W,
    sum: Checksum,
}

impl<W: Write> HashWriter<W> {
    fn put(&mut self, data: &[u8]) -> std::io::Result<()> {
        self.sum.update(data);
        self.inner.write_all(data)
    }
}

/// Writes a container atomically.
pub(crate) fn write<B: Serialize>(
    path: &Path,
    kind: &str,
    body: &B,
    arrays: &[(&str, ArrayRef<'_>)],
) -> Result<()> {
    let table = arrays
        .iter()
        .map(|(name, a)| {
            let (dtype, len) = match a {
                ArrayRef::F32(s) => (DType::F32, s.len()),
                ArrayRef::F64(s) => (DType::F64, s.len()),
            };
            ArrayInfo {
                name: (*name).to_owned(),
                dtype,
                len: len as u64,
            }
        })
        .collect();
    let header = Header {
        kind: kind.to_owned(),
        arrays: table,
        body,
    };
    let json = serde_json::to_vec(&header).map_err(|e| Error::CorruptCheckpoint {
        path: path.to_owned(),
        reason: format!("cannot encode header: {e}"),
    })?;
    let mut tmp = path.as_os_str().to_owned();
    tmp.push(".tmp");
    let tmp = PathBuf::from(tmp);
    let io = |e| Error::io(&tmp, e);
    let file = File::create(&tmp).map_err(io)?;
    let mut w = HashWriter {
        inner: BufWriter::with_capacity(1 << 20, file),
        sum: Checksum::new(),
    };
    w.put(MAGIC).map_err(io)?;
    w.put(&FORMAT_VERSION.to_le_bytes()).map_err(io)?;
    w.put(&(json.len() as u64).to_le_bytes()).map_err(io)?;
    w.put(&json).map_err(io)?;
    let mut buf = Vec::with_capacity(1 << 16);
    for (_, a) in arrays {
        match a {
            ArrayRef::F32(s) => {
                for chunk in s.chunks(1 << 14) {
                    buf.clear();
                    buf.extend(chunk.iter().flat_map(|x| x.to_le_bytes()));
                    w.put(&buf).map_err(io)?;
                }
            }
            ArrayRef::F64(s) => {
                for chunk in s.chunks(1 << 13) {
                    buf.clear();
                    buf.extend(chunk.iter().flat_map(|x| x.to_le_bytes()));
                    w.put(&buf).map_err(io)?;
                }
            }
        }
    }
    let sum = w.sum.finish();
    let mut inner = w.inner;
    inner.write_all(&sum.to_le_bytes()).map_err(io)?;
    let file = inner
        .into_inner()
        .map_err(|e| Error::io(&tmp, e.into_error()))?;
    file.sync_all().map_err(io)?;
    drop(file);
    std::fs::rename(&tmp, path).map_err(|e| Error::io(path, e))?;
    Ok(())
}

/// Reads a container's arrays in order after its header was parsed by [`open`].
pub(crate) struct Reader {
    path: PathBuf,
    inner: BufReader<File>,
    sum: Checksum,
    arrays: Vec<ArrayInfo>,
    next: usize,
}

fn corrupt(path: &Path, reason: impl Into<String>) -> Error {
    Error::CorruptCheckpoint {
        path: path.to_owned(),
        reason: reason.into(),
    }
}

impl Reader {
    fn take(&mut self, buf: &mut [u8]) -> Result<()> {
        self.inner.read_exact(buf).map_err(|e| {
            if e.kind() == std::io::ErrorKind::UnexpectedEof {
                corrupt(&self.path, "file is truncated")
            } else {
                Error::io(&self.path, e)
            }
        })?;
        self.sum.update(buf);
        Ok(())
    }

    fn entry(&mut self, name: &str, dtype: DType, expected_len: usize) -> Result<()> {
        let info = self.arrays.get(self.next).cloned().ok_or_else(|| {
            corrupt(
                &self.path,
                format!("array `{name}` missing from the array table"),
            )
        })?;
        if info.name != name || info.dtype != dtype {
            return Err(corrupt(
                &self.path,
                format!("expected array `{name}` ({dtype:?}), found `{}`", info.name),
            ));
        }
        if info.len != expected_len as u64 {
            return Err(Error::ShapeMismatch {
                what: "array length",
                found: format!("{name}: {}", info.len),
                expected: format!("{name}: {expected_len}"),
            });
        }
        self.next += 1;
        Ok(())
    }

    pub(crate) fn f32(&mut self, name: &str, len: usize) -> Result<Vec<f32>> {
        self.entry(name, DType::F32, len)?;
        let mut out = Vec::with_capacity(len);
        let mut buf = vec![0u8; 4 << 14];
        let mut left = len;
        while left > 0 {
            let n = left.min(1 << 14);
            self.take(&mut buf[..4 * n])?;
            out.extend(
                buf[..4 * n]
                    .chunks_exact(4)
                    .map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]])),
            );
            left -= n;
        }
        Ok(out)
    }

    pub(crate) fn f64(&mut self, name: &str, len: usize) -> Result<Vec<f64>> {
        self.entry(name, DType::F64, len)?;
        let mut out = Vec::with_capacity(len);
        let mut b = [0u8; 8];
        for _ in 0..len {
            self.take(&mut b)?;
            out.push(f64::from_le_bytes(b));
        }
        Ok(out)
    }

    /// Verifies that every array was read, the checksum, and the end of the file.
    pub(crate) fn finish(mut self) -> Result<()> {
        if self.next != self.arrays.len() {
            return Err(corrupt(&self.path, "unexpected extra arrays"));
        }
        let expected = self.sum.finish();
        let mut b = [0u8; 8];
        self.inner
            .read_exact(&mut b)
            .map_err(|_| corrupt(&self.path, "file is truncated"))?;
        if u64::from_le_bytes(b) != expected {
            return Err(corrupt(&self.path, "checksum mismatch"));
        }
        let mut extra = [0u8; 1];
        if self
            .inner
            .read(&mut extra)
            .map_err(|e| Error::io(&self.path, e))?
            != 0
        {
            return Err(corrupt(&self.path, "trailing bytes after the checksum"));
        }
        Ok(())
    }
}

/// Opens a container, checks magic, version and kind, parses the header body.
pub(crate) fn open<B: DeserializeOwned>(path: &Path, kind: &'static str) -> Result<(B, Reader)> {
    let file = File::open(path).map_err(|e| Error::io(path, e))?;
    let mut r = Reader {
        path: path.to_owned(),
        inner: BufReader::with_capacity(1 << 20, file),
        sum: Checksum::new(),
        arrays: Vec::new(),
        next: 0,
    };
    let mut magic = [0u8; 8];
    r.take(&mut magic).map_err(|_| Error::NotACheckpoint {
        path: path.to_owned(),
    })?;
    if &magic != MAGIC {
        return Err(Error::NotACheckpoint {
            path: path.to_owned(),
        });
    }
    let mut v = [0u8; 4];
    r.take(&mut v)?;
    let found = u32::from_le_bytes(v);
    if found != FORMAT_VERSION {
        return Err(Error::UnsupportedVersion {
            path: path.to_owned(),
            found,
            supported: FORMAT_VERSION,
        });
    }
    let mut n = [0u8; 8];
    r.take(&mut n)?;
    let n = u64::from_le_bytes(n);
    let size = std::fs::metadata(path)
        .map_err(|e| Error::io(path, e))?
        .len();
    if n > size {
        return Err(corrupt(path, "header length exceeds the file size"));
    }
    let mut json = vec![0u8; n as usize];
    r.take(&mut json)?;
    let header: Header<serde_json::Value> = serde_json::from_slice(&json)
        .map_err(|e| corrupt(path, format!("header does not parse: {e}")))?;
    if header.kind != kind {
        return Err(Error::WrongCheckpointKind {
            path: path.to_owned(),
            found: header.kind,
            expected: kind,
        });
    }
    let body: B = serde_json::from_value(header.body)
        .map_err(|e| corrupt(path, format!("header body does not parse: {e}")))?;
    r.arrays = header.arrays;
    Ok((body, r))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn checksum_is_chunking_independent() {
        let data: Vec<u8> = (0..1000u32).map(|i| (i * 37 % 251) as u8).collect();
        let mut c = Checksum::new();
        for chunk in data.chunks(7) {
            c.update(chunk);
        }
        assert_eq!(c.finish(), checksum(&data));
        let mut flipped = data.clone();
        flipped[500] ^= 1;
        assert_ne!(checksum(&flipped), checksum(&data));
        assert_ne!(checksum(&data[..999]), checksum(&data));
    }

    #[test]
    fn round_trip_and_rejections() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("x.sac");
        let a = [1.0f32, -2.5, 3.25];
        let b = [std::f64::consts::PI];
        write(
            &p,
            "test",
            &42u32,
            &[("a", ArrayRef::F32(&a)), ("b", ArrayRef::F64(&b))],
        )
        .unwrap();
        assert!(!dir.path().join("x.sac.tmp").exists());
        let (body, mut r) = open::<u32>(&p, "test").unwrap();
        assert_eq!(body, 42);
        assert_eq!(r.f32("a", 3).unwrap(), a);
        assert_eq!(r.f64("b", 1).unwrap(), b);
        r.finish().unwrap();
        // wrong kind
        assert!(matches!(
            open::<u32>(&p, "other"),
            Err(Error::WrongCheckpointKind { .. })
        ));
        // wrong shape
        let (_, mut r) = open::<u32>(&p, "test").unwrap();
        assert!(matches!(r.f32("a", 4), Err(Error::ShapeMismatch { .. })));
        // corrupt byte in the data
        let mut bytes = std::fs::read(&p).unwrap();
        let n = bytes.len();
        bytes[n - 12] ^= 0x40;
        std::fs::write(&p, &bytes).unwrap();
        let (_, mut r) = open::<u32>(&p, "test").unwrap();
        r.f32("a", 3).unwrap();
        r.f64("b", 1).unwrap();
        let e = r.finish().unwrap_err();
        assert!(e.to_string().contains("checksum"), "{e}");
        // truncated
        std::fs::write(&p, &bytes[..n - 12]).unwrap();
        let (_, mut r) = open::<u32>(&p, "test").unwrap();
        r.f32("a", 3).unwrap();
        assert!(matches!(
            r.f64("b", 1),
            Err(Error::CorruptCheckpoint { .. })
        ));
        // other version
        bytes[8] = 9;
        std::fs::write(&p, &bytes).unwrap();
        let e = open::<u32>(&p, "test").err().unwrap();
        assert!(
            matches!(
                e,
                Error::UnsupportedVersion {
                    found: 9,
                    supported: 1,
                    ..
                }
            ),
            "{e}"
        );
        // not a checkpoint
        std::fs::write(&p, b"hello world, not a checkpoint").unwrap();
        assert!(matches!(
            open::<u32>(&p, "test"),
            Err(Error::NotACheckpoint { .. })
        ));
    }
}
