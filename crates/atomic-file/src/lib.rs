#![doc = include_str!("../README.md")]

use std::io::Write;
use std::path::{Path, PathBuf};

/// Writes `bytes` to `path` atomically. The folder must exist.
///
/// # Errors
/// The I/O error of creating, writing, syncing or renaming the temporary file.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let tmp = temporary_sibling(path);
    let result = (|| {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(bytes)?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)
    })();
    if result.is_err() {
        // best effort: do not leave the temporary file behind
        let _ = std::fs::remove_file(&tmp);
    }
    result
}

/// The temporary file [`write_atomic`] writes first: `.<name>.tmp-<pid>` in the target's
/// folder (hidden, and distinct per process so two writers do not share one).
pub fn temporary_sibling(path: &Path) -> PathBuf {
    let dir = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let name = path
        .file_name()
        .map_or("out".into(), |n| n.to_string_lossy().into_owned());
    dir.join(format!(".{name}.tmp-{}", std::process::id()))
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
}
