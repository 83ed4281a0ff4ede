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
//! Writing goes through `atomic-file`'s [`AtomicWriter`] (a per-process temporary file in the same
//! folder, synced, renamed over the target, the folder synced; removed if the write fails), so a
//! reader never sees a half-written file and a failed write leaves nothing behind.
//!
//! Reading checks the file as a whole before anything is built from it: the array table must
//! account for every byte of the file and the checksum must match, so a header that claims
//! arrays larger than the file (a corrupt or hostile one) is refused before any allocation
//! beyond the file's own size.

use std::fs::File;
use std::io::{BufReader, Read, Seek, Write};
use std::path::{Path, PathBuf};

use atomic_file::AtomicWriter;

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
    let io = |e| Error::io(path, e);
    let file = AtomicWriter::create(path).map_err(io)?;
    let mut w = HashWriter {
        inner: file,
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
    inner.commit().map_err(io)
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

    /// The length the array table declares for the next arrays called `name` (for checking the
    /// sizes a header implies before building anything from them).
    pub(crate) fn declared_len(&self, name: &str) -> Option<u64> {
        self.arrays[self.next..]
            .iter()
            .find(|a| a.name == name)
            .map(|a| a.len)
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
    check_table_covers_file(path, &header.arrays, PREFIX_BYTES + n, size)?;
    verify_checksum(path, size)?;
    let body: B = serde_json::from_value(header.body)
        .map_err(|e| corrupt(path, format!("header body does not parse: {e}")))?;
    r.arrays = header.arrays;
    Ok((body, r))
}

/// Bytes before the header: magic, version, header length.
const PREFIX_BYTES: u64 = 8 + 4 + 8;

/// The array table must account for every byte between the header and the checksum.
fn check_table_covers_file(
    path: &Path,
    arrays: &[ArrayInfo],
    data_start: u64,
    size: u64,
) -> Result<()> {
    let mut need = data_start.checked_add(8);
    for a in arrays {
        let width = match a.dtype {
            DType::F32 => 4u64,
            DType::F64 => 8,
        };
        need = need.and_then(|n| a.len.checked_mul(width).and_then(|b| n.checked_add(b)));
    }
    match need {
        Some(need) if need == size => Ok(()),
        Some(need) if need > size => Err(corrupt(
            path,
            format!("file is truncated: its array table needs {need} bytes, the file has {size}"),
        )),
        Some(need) => Err(corrupt(
            path,
            format!(
                "{} trailing bytes after the arrays its table declares",
                size - need
            ),
        )),
        None => Err(corrupt(path, "the array table declares impossible sizes")),
    }
}

/// Streams the whole file once and compares its checksum, in constant memory.
fn verify_checksum(path: &Path, size: u64) -> Result<()> {
    let io = |e| Error::io(path, e);
    let mut f = File::open(path).map_err(io)?;
    let body = size.saturating_sub(8);
    let mut sum = Checksum::new();
    let mut buf = vec![0u8; 1 << 20];
    let mut left = body;
    while left > 0 {
        let n = left.min(buf.len() as u64) as usize;
        f.read_exact(&mut buf[..n]).map_err(io)?;
        sum.update(&buf[..n]);
        left -= n as u64;
    }
    f.seek(std::io::SeekFrom::Start(body)).map_err(io)?;
    let mut b = [0u8; 8];
    f.read_exact(&mut b)
        .map_err(|_| corrupt(path, "file is truncated"))?;
    if u64::from_le_bytes(b) != sum.finish() {
        return Err(corrupt(path, "checksum mismatch"));
    }
    Ok(())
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
        assert!(!atomic_file::temporary_sibling(&p).exists());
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
        // a corrupt byte in the data: refused when opened, before anything is read
        let mut bytes = std::fs::read(&p).unwrap();
        let n = bytes.len();
        bytes[n - 12] ^= 0x40;
        std::fs::write(&p, &bytes).unwrap();
        let e = open::<u32>(&p, "test").err().unwrap();
        assert!(e.to_string().contains("checksum"), "{e}");
        // truncated
        std::fs::write(&p, &bytes[..n - 12]).unwrap();
        let e = open::<u32>(&p, "test").err().unwrap();
        assert!(e.to_string().contains("truncated"), "{e}");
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

    /// A valid header whose table claims an array of 2^40 floats: refused by the size check,
    /// with the sizes in the message, before any allocation from the claim.
    #[test]
    fn a_header_claiming_more_than_the_file_holds_is_refused_before_allocating() {
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("x.sac");
        write(&p, "test", &1u32, &[("a", ArrayRef::F32(&[1.0, 2.0]))]).unwrap();
        let bytes = std::fs::read(&p).unwrap();
        let n = u64::from_le_bytes(bytes[12..20].try_into().unwrap()) as usize;
        let json = String::from_utf8(bytes[20..20 + n].to_vec()).unwrap();
        let huge = json.replace("\"len\":2", "\"len\":1099511627776");
        assert_ne!(huge, json);
        let mut forged = bytes[..12].to_vec();
        forged.extend((huge.len() as u64).to_le_bytes());
        forged.extend(huge.as_bytes());
        forged.extend(&bytes[20 + n..]);
        std::fs::write(&p, &forged).unwrap();
        let e = open::<u32>(&p, "test").err().unwrap();
        let msg = e.to_string();
        assert!(
            msg.contains("truncated") && msg.contains("4398046511"),
            "{msg}"
        );
        // and a table that declares less than the file holds
        let small = json.replace("\"len\":2", "\"len\":1");
        let mut forged = bytes[..12].to_vec();
        forged.extend((small.len() as u64).to_le_bytes());
        forged.extend(small.as_bytes());
        forged.extend(&bytes[20 + n..]);
        std::fs::write(&p, &forged).unwrap();
        let e = open::<u32>(&p, "test").err().unwrap();
        assert!(e.to_string().contains("4 trailing bytes"), "{e}");
    }

    /// A write that fails (here: the target is a folder) leaves no temporary file behind.
    #[test]
    fn a_failed_write_leaves_no_temporary_file() {
        let dir = tempfile::tempdir().unwrap();
        let target = dir.path().join("checkpoint.sac");
        std::fs::create_dir_all(target.join("inside")).unwrap();
        let e = write(
            &target,
            "test",
            &1u32,
            &[("a", ArrayRef::F32(&[1.0; 1000]))],
        );
        assert!(matches!(e, Err(Error::Io { .. })));
        let names: Vec<_> = std::fs::read_dir(dir.path())
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        assert_eq!(names, ["checkpoint.sac"]);
    }
}
