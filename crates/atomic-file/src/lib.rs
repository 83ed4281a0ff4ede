#![doc = include_str!("../README.md")]

use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

/// Writes `bytes` to `path` atomically. The folder must exist.
///
/// # Errors
/// The I/O error of creating, writing, syncing or renaming the temporary file.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let mut w = AtomicWriter::create(path)?;
    w.write_all(bytes)?;
    w.commit()
}

/// A file being written atomically, for writers that stream: the bytes go to
/// [`temporary_sibling`], [`AtomicWriter::commit`] syncs it and renames it over the target (then
/// syncs the folder). Dropped without `commit` (an error half-way, a panic), it removes the
/// temporary file, so a failed write leaves nothing behind and the old target as it was.
#[derive(Debug)]
pub struct AtomicWriter {
    target: PathBuf,
    tmp: PathBuf,
    file: Option<BufWriter<File>>,
}

impl AtomicWriter {
    /// Starts writing `path` (the folder must exist).
    ///
    /// # Errors
    /// The I/O error of creating the temporary file.
    pub fn create(path: &Path) -> std::io::Result<Self> {
        let tmp = temporary_sibling(path);
        let file = File::create(&tmp)?;
        Ok(Self {
            target: path.to_owned(),
            tmp,
            file: Some(BufWriter::with_capacity(1 << 20, file)),
        })
    }

    /// The temporary file being written.
    pub fn temporary_path(&self) -> &Path {
        &self.tmp
    }

    /// Flushes and syncs the temporary file, renames it over the target and syncs the folder, so
    /// that the new file survives a power loss once this returns.
    ///
    /// # Errors
    /// The I/O error of flushing, syncing or renaming (the temporary file is then removed).
    pub fn commit(mut self) -> std::io::Result<()> {
        let Some(w) = self.file.take() else {
            return Err(std::io::Error::other("atomic write already finished"));
        };
        let result = (|| {
            let file = w
                .into_inner()
                .map_err(std::io::IntoInnerError::into_error)?;
            file.sync_all()?;
            drop(file);
            std::fs::rename(&self.tmp, &self.target)?;
            sync_parent(&self.target)
        })();
        if result.is_err() {
            let _ = std::fs::remove_file(&self.tmp);
        }
        result
    }
}

impl Write for AtomicWriter {
    fn write(&mut self, buf: &[u8]) -> std::io::Result<usize> {
        match &mut self.file {
            Some(f) => f.write(buf),
            None => Err(std::io::Error::other("atomic write already finished")),
        }
    }

    fn flush(&mut self) -> std::io::Result<()> {
        match &mut self.file {
            Some(f) => f.flush(),
            None => Ok(()),
        }
    }
}

impl Drop for AtomicWriter {
    fn drop(&mut self) {
        if self.file.take().is_some() {
            // not committed: do not leave the temporary file behind
            let _ = std::fs::remove_file(&self.tmp);
        }
    }
}

/// Syncs the folder holding `path`, so that a rename into it is on disk (a no-op where folders
/// cannot be opened for syncing).
///
/// # Errors
/// The I/O error of syncing the folder.
pub fn sync_parent(path: &Path) -> std::io::Result<()> {
    #[cfg(unix)]
    {
        let dir = parent_or_dot(path);
        File::open(dir)?.sync_all()
    }
    #[cfg(not(unix))]
    {
        let _ = path;
        Ok(())
    }
}

fn parent_or_dot(path: &Path) -> &Path {
    path.parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."))
}

/// The temporary file [`write_atomic`] writes first: `.<name>.tmp-<pid>` in the target's
/// folder (hidden, and distinct per process so two writers do not share one).
pub fn temporary_sibling(path: &Path) -> PathBuf {
    let name = path
        .file_name()
        .map_or("out".into(), |n| n.to_string_lossy().into_owned());
    parent_or_dot(path).join(format!(".{name}.tmp-{}", std::process::id()))
}

/// Whether a file name is one of [`temporary_sibling`]'s, of any process.
pub fn is_temporary_name(name: &str) -> bool {
    name.starts_with('.')
        && name
            .rsplit_once(".tmp-")
            .is_some_and(|(_, pid)| !pid.is_empty() && pid.bytes().all(|b| b.is_ascii_digit()))
}

/// Removes the temporary files that writers killed half-way left in `dir` (names as
/// [`is_temporary_name`], and the names in `extra`). Call it only while no other process
/// writes into `dir`, e.g. while holding its [`DirLock`]. Returns the removed paths.
///
/// # Errors
/// The I/O error of listing the folder or removing a file.
pub fn remove_stale_temporaries(dir: &Path, extra: &[&str]) -> std::io::Result<Vec<PathBuf>> {
    let mut removed = Vec::new();
    for entry in std::fs::read_dir(dir)? {
        let entry = entry?;
        let name = entry.file_name().to_string_lossy().into_owned();
        if (is_temporary_name(&name) || extra.contains(&name.as_str()))
            && entry.file_type()?.is_file()
        {
            std::fs::remove_file(entry.path())?;
            removed.push(entry.path());
        }
    }
    removed.sort();
    Ok(removed)
}

/// An exclusive lock on a folder, held while the value lives: one process at a time writes into
/// the folder (e.g. a training run). It is an OS lock on the file `.lock` inside the folder
/// (`flock` on Unix), so it is released when the process ends, however it ends; the file holds
/// the owner's process id for the message of whoever is refused.
#[derive(Debug)]
pub struct DirLock {
    path: PathBuf,
    _file: File,
}

/// Why a [`DirLock`] was not taken.
#[derive(Debug)]
pub enum LockError {
    /// Another process holds the lock.
    Held {
        /// The lock file.
        path: PathBuf,
        /// The holder's process id, as it wrote it (if readable).
        pid: Option<u32>,
    },
    /// The lock file could not be created or locked.
    Io {
        /// The lock file.
        path: PathBuf,
        /// The underlying error.
        source: std::io::Error,
    },
}

impl std::fmt::Display for LockError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            LockError::Held { path, pid } => {
                let dir = parent_or_dot(path).display();
                match pid {
                    Some(p) => write!(f, "{dir} is in use by another process (pid {p})"),
                    None => write!(f, "{dir} is in use by another process"),
                }
            }
            LockError::Io { path, source } => {
                write!(f, "cannot lock {}: {source}", path.display())
            }
        }
    }
}

impl std::error::Error for LockError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            LockError::Held { .. } => None,
            LockError::Io { source, .. } => Some(source),
        }
    }
}

impl DirLock {
    /// Name of the lock file inside the folder.
    pub const FILE_NAME: &'static str = ".lock";

    /// Takes the lock on `dir` (which must exist) without waiting.
    ///
    /// # Errors
    /// [`LockError::Held`] if another process (or another `DirLock` of this one) holds it,
    /// [`LockError::Io`] if the lock file cannot be opened.
    pub fn try_acquire(dir: &Path) -> Result<Self, LockError> {
        let path = dir.join(Self::FILE_NAME);
        let io = |source| LockError::Io {
            path: path.clone(),
            source,
        };
        let mut file = std::fs::OpenOptions::new()
            .read(true)
            .write(true)
            .create(true)
            .truncate(false)
            .open(&path)
            .map_err(io)?;
        match file.try_lock() {
            Ok(()) => {}
            Err(std::fs::TryLockError::WouldBlock) => {
                let pid = std::fs::read_to_string(&path)
                    .ok()
                    .and_then(|s| s.trim().parse().ok());
                return Err(LockError::Held { path, pid });
            }
            Err(std::fs::TryLockError::Error(e)) => return Err(io(e)),
        }
        file.set_len(0).map_err(io)?;
        writeln!(file, "{}", std::process::id()).map_err(io)?;
        file.flush().map_err(io)?;
        Ok(Self { path, _file: file })
    }

    /// The lock file.
    pub fn path(&self) -> &Path {
        &self.path
    }
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    fn scratch(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("atomic-file-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    fn replaces_the_file_and_leaves_no_temporary() {
        let d = scratch("replace");
        let p = d.join("a.txt");
        std::fs::write(&p, "old").unwrap();
        write_atomic(&p, b"new contents").unwrap();
        assert_eq!(std::fs::read_to_string(&p).unwrap(), "new contents");
        let names: Vec<_> = std::fs::read_dir(&d)
            .unwrap()
            .map(|e| e.unwrap().file_name())
            .collect();
        assert_eq!(names, vec![std::ffi::OsString::from("a.txt")]);
        std::fs::remove_dir_all(&d).unwrap();
    }

    /// Renaming onto a folder fails: the error comes back, the folder (the "old file") is
    /// untouched and no temporary file is left.
    #[test]
    fn a_failed_write_keeps_the_old_target_and_cleans_up() {
        let d = scratch("fail");
        let target = d.join("taken");
        std::fs::create_dir_all(target.join("inside")).unwrap();
        assert!(write_atomic(&target, b"x").is_err());
        assert!(target.join("inside").is_dir());
        assert!(!temporary_sibling(&target).exists());
        std::fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn a_missing_folder_is_an_error() {
        let d = scratch("missing");
        let e = write_atomic(&d.join("no/such/dir/f"), b"x").unwrap_err();
        assert_eq!(e.kind(), std::io::ErrorKind::NotFound);
        std::fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn the_temporary_file_is_a_hidden_sibling() {
        let t = temporary_sibling(Path::new("runs/x/log.csv"));
        assert_eq!(t.parent(), Some(Path::new("runs/x")));
        let name = t.file_name().unwrap().to_string_lossy().into_owned();
        assert!(name.starts_with(".log.csv.tmp-"), "{name}");
        assert_eq!(
            temporary_sibling(Path::new("f")).parent(),
            Some(Path::new("."))
        );
    }

    #[test]
    fn a_streamed_write_dropped_before_commit_leaves_the_old_file_and_no_temporary() {
        let d = scratch("stream");
        let p = d.join("checkpoint.sac");
        std::fs::write(&p, "old").unwrap();
        {
            let mut w = AtomicWriter::create(&p).unwrap();
            w.write_all(b"half of a new").unwrap();
            assert!(w.temporary_path().exists());
        } // an error half-way: the writer is dropped
        assert_eq!(std::fs::read_to_string(&p).unwrap(), "old");
        assert!(!temporary_sibling(&p).exists());
        let mut w = AtomicWriter::create(&p).unwrap();
        w.write_all(b"new").unwrap();
        w.commit().unwrap();
        assert_eq!(std::fs::read_to_string(&p).unwrap(), "new");
        assert!(!temporary_sibling(&p).exists());
        std::fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn stale_temporaries_of_killed_writers_are_removed_and_nothing_else() {
        let d = scratch("stale");
        for name in [
            ".checkpoint.sac.tmp-4242",
            "checkpoint.sac.tmp",
            "checkpoint.sac",
            ".lock",
            ".notes.tmp-",
            "a.tmp-12",
        ] {
            std::fs::write(d.join(name), "x").unwrap();
        }
        let removed = remove_stale_temporaries(&d, &["checkpoint.sac.tmp"]).unwrap();
        let names: Vec<_> = removed
            .iter()
            .map(|p| p.file_name().unwrap().to_string_lossy().into_owned())
            .collect();
        assert_eq!(names, [".checkpoint.sac.tmp-4242", "checkpoint.sac.tmp"]);
        for kept in ["checkpoint.sac", ".lock", ".notes.tmp-", "a.tmp-12"] {
            assert!(d.join(kept).exists(), "{kept}");
        }
        std::fs::remove_dir_all(&d).unwrap();
    }

    #[test]
    fn a_folder_lock_is_exclusive_names_its_holder_and_is_released_on_drop() {
        let d = scratch("lock");
        let lock = DirLock::try_acquire(&d).unwrap();
        let err = DirLock::try_acquire(&d).unwrap_err();
        match &err {
            LockError::Held { pid, .. } => assert_eq!(*pid, Some(std::process::id())),
            LockError::Io { source, .. } => panic!("expected Held, got {source}"),
        }
        assert!(
            err.to_string().contains("in use by another process"),
            "{err}"
        );
        drop(lock);
        let again = DirLock::try_acquire(&d).unwrap();
        assert_eq!(again.path(), d.join(".lock"));
        std::fs::remove_dir_all(&d).unwrap();
    }
}
