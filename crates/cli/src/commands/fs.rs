//! Files the CLI writes: atomically (temporary file in the same folder, then rename), so a
//! killed run never leaves a half-written file in place of a good one.

use std::path::Path;

use anyhow::Context;

/// Writes `bytes` to `path` atomically (`atomic_file::write_atomic`), creating its folder.
pub(crate) fn write_atomic(path: &Path, bytes: &[u8]) -> anyhow::Result<()> {
    let dir = path
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
    atomic_file::write_atomic(path, bytes)
        .with_context(|| format!("writing {} (through a temporary file)", path.display()))
}

/// The git revision of the working tree, with `-dirty` when tracked files differ from it (the
/// run did not come from that commit alone), if git is available.
pub(crate) fn git_revision() -> Option<String> {
    git_revision_in(Path::new("."))
}

/// [`git_revision`] of the repository that holds `dir`.
fn git_revision_in(dir: &Path) -> Option<String> {
    let git = |args: &[&str]| {
        let out = std::process::Command::new("git")
            .args(args)
            .current_dir(dir)
            .output()
            .ok()?;
        out.status
            .success()
            .then(|| String::from_utf8_lossy(&out.stdout).trim().to_owned())
    };
    let head = git(&["rev-parse", "HEAD"])?;
    // Tracked files changed since that commit: the run did not come from `head` alone.
    let dirty =
        git(&["status", "--porcelain", "--untracked-files=no"]).is_some_and(|s| !s.is_empty());
    Some(if dirty { format!("{head}-dirty") } else { head })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A clean checkout gives the bare commit, a changed tracked file adds `-dirty`, an
    /// untracked file does not, and a folder outside any repository gives nothing.
    #[test]
    fn the_revision_says_dirty_only_for_changed_tracked_files() {
        let run = |dir: &Path, args: &[&str]| {
            std::process::Command::new("git")
                .args(args)
                .current_dir(dir)
                .output()
                .is_ok_and(|o| o.status.success())
        };
        let tmp = std::env::temp_dir().join(format!("jumpctl-git-{}", std::process::id()));
        let repo = tmp.join("repo");
        std::fs::create_dir_all(&repo).unwrap();
        if !run(&repo, &["init", "-q"]) {
            // No git on this machine: git_revision is then None by design.
            assert_eq!(git_revision_in(&repo), None);
            return;
        }
        std::fs::write(repo.join("a.txt"), "one").unwrap();
        assert!(run(&repo, &["add", "a.txt"]));
        assert!(run(
            &repo,
            &[
                "-c",
                "user.name=t",
                "-c",
                "user.email=t@t",
                "commit",
                "-qm",
                "first"
            ]
        ));
        let clean = git_revision_in(&repo).unwrap();
        assert_eq!(clean.len(), 40, "{clean}");
        assert!(clean.chars().all(|c| c.is_ascii_hexdigit()), "{clean}");
        std::fs::write(repo.join("b.txt"), "untracked").unwrap();
        assert_eq!(git_revision_in(&repo).as_deref(), Some(clean.as_str()));
        std::fs::write(repo.join("a.txt"), "two").unwrap();
        assert_eq!(git_revision_in(&repo), Some(format!("{clean}-dirty")));
        let outside = tmp.join("plain");
        std::fs::create_dir_all(&outside).unwrap();
        // The temporary folder itself is not in a repository on a normal machine; if it is
        // (a checkout under /tmp), the answer is that repository's, so only check for Some/None
        // consistency with `git rev-parse` there.
        let expect = run(&outside, &["rev-parse", "HEAD"]);
        assert_eq!(git_revision_in(&outside).is_some(), expect);
        let _ = std::fs::remove_dir_all(&tmp);
    }
}
