//! `jumpctl train` and its run folder: one run per folder, nothing written for a refused run,
//! a resume that keeps its seed and config, and a second process refused while one trains.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn jumpctl() -> Command {
    Command::new(env!("CARGO_BIN_EXE_jumpctl"))
}

fn config(dir: &Path, name: &str, steps: u64, extra_sac: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(
        &p,
        format!(
            "seed = 3\nenv = \"pendulum\"\n[sac]\nhidden_sizes = [16, 16]\nlearning_starts = 100\n\
             {extra_sac}\n[train]\ntotal_steps = {steps}\neval_every_steps = 0\n\
             checkpoint_every_steps = 200\n"
        ),
    )
    .unwrap();
    p
}

fn train(args: &[&str], cfg: Option<&Path>, out: &Path) -> Output {
    let mut c = jumpctl();
    c.arg("train").args(args);
    if let Some(cfg) = cfg {
        c.arg("--config").arg(cfg);
    }
    c.arg("--out").arg(out).output().unwrap()
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

#[test]
fn an_existing_run_is_refused_without_resume_or_overwrite_and_a_rejected_config_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    let cfg = config(dir.path(), "a.toml", 400, "");
    let first = train(&[], Some(&cfg), &out);
    assert!(first.status.success(), "{}", stderr(&first));
    let checkpoint = std::fs::read(out.join("checkpoint.sac")).unwrap();
    let recorded = std::fs::read_to_string(out.join("config.toml")).unwrap();

    let again = train(&[], Some(&cfg), &out);
    assert!(!again.status.success());
    let err = stderr(&again);
    assert!(
        err.contains("already holds a run")
            && err.contains("--resume")
            && err.contains("--overwrite"),
        "{err}"
    );
    assert_eq!(
        std::fs::read(out.join("checkpoint.sac")).unwrap(),
        checkpoint
    );

    // a setting out of range is refused before the folder is touched, even with --overwrite
    let bad = config(dir.path(), "bad.toml", 400, "threads = 100000");
    let refused = train(&["--overwrite"], Some(&bad), &out);
    assert!(!refused.status.success());
    let err = stderr(&refused);
    assert!(err.contains("threads") && err.contains("bad.toml"), "{err}");
    assert_eq!(
        std::fs::read_to_string(out.join("config.toml")).unwrap(),
        recorded
    );
    assert_eq!(
        std::fs::read(out.join("checkpoint.sac")).unwrap(),
        checkpoint
    );

    // --overwrite starts over: another seed, a new checkpoint
    let over = train(&["--overwrite", "--seed", "4"], Some(&cfg), &out);
    assert!(over.status.success(), "{}", stderr(&over));
    assert_ne!(
        std::fs::read(out.join("checkpoint.sac")).unwrap(),
        checkpoint
    );
    let now = std::fs::read_to_string(out.join("config.toml")).unwrap();
    assert!(now.contains("seed = 4"), "{now}");
}

#[test]
fn a_resume_keeps_its_seed_and_refuses_a_changed_config_unless_allowed() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    let cfg = config(dir.path(), "a.toml", 400, "");
    assert!(train(&[], Some(&cfg), &out).status.success());

    let seed = train(&["--resume", "--seed", "9"], Some(&cfg), &out);
    assert!(!seed.status.success());
    let err = stderr(&seed);
    assert!(err.contains("--seed 9") && err.contains("seed 3"), "{err}");

    let changed = config(dir.path(), "b.toml", 600, "batch_size = 32");
    let refused = train(&["--resume"], Some(&changed), &out);
    assert!(!refused.status.success());
    let err = stderr(&refused);
    assert!(
        err.contains("sac.batch_size") && err.contains("--allow-config-change"),
        "{err}"
    );
    assert!(
        !err.contains("total_steps"),
        "a longer run is not a change: {err}"
    );

    // only total_steps differs: resumed, with the recorded config or the given one
    let longer = config(dir.path(), "c.toml", 600, "");
    let ok = train(&["--resume"], Some(&longer), &out);
    assert!(ok.status.success(), "{}", stderr(&ok));
    assert!(String::from_utf8_lossy(&ok.stdout).contains("done: 600 steps"));
    let ok = train(&["--resume", "--total-steps", "800"], None, &out);
    assert!(ok.status.success(), "{}", stderr(&ok));
    assert!(String::from_utf8_lossy(&ok.stdout).contains("done: 800 steps"));

    let changed = config(dir.path(), "d.toml", 1000, "batch_size = 32");
    let allowed = train(&["--resume", "--allow-config-change"], Some(&changed), &out);
    assert!(allowed.status.success(), "{}", stderr(&allowed));
    let kept = std::fs::read_to_string(out.join("config.before-800.toml")).unwrap();
    assert!(!kept.contains("batch_size = 32"), "{kept}");
    let now = std::fs::read_to_string(out.join("config.toml")).unwrap();
    assert!(now.contains("batch_size = 32"), "{now}");
}

#[test]
fn a_config_without_env_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    let empty = dir.path().join("empty.toml");
    std::fs::write(&empty, "").unwrap();
    let out = dir.path().join("run");
    let o = train(&[], Some(&empty), &out);
    assert!(!o.status.success());
    let err = stderr(&o);
    assert!(
        err.contains("empty.toml") && err.contains("no `env` key"),
        "{err}"
    );
    assert!(!out.exists());
}

#[test]
fn a_second_process_on_a_folder_in_training_is_refused_and_a_killed_run_resumes() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("run");
    let cfg = config(dir.path(), "long.toml", 1_000_000, "");
    let mut first = jumpctl()
        .args(["train", "--config"])
        .arg(&cfg)
        .arg("--out")
        .arg(&out)
        .stdout(std::process::Stdio::null())
        .stderr(std::process::Stdio::null())
        .spawn()
        .unwrap();
    // the first process holds the lock from before it writes anything; wait for its first
    // checkpoint (at 200 steps)
    let t0 = std::time::Instant::now();
    while !out.join("checkpoint.sac").exists() {
        assert!(t0.elapsed().as_secs() < 60, "the first run did not start");
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    let second = train(&["--overwrite"], Some(&cfg), &out);
    let third = train(&["--resume"], Some(&cfg), &out);
    first.kill().unwrap();
    first.wait().unwrap();
    for o in [&second, &third] {
        assert!(!o.status.success());
        let err = stderr(o);
        assert!(
            err.contains("in use by another process")
                && err.contains(&format!("pid {}", first.id())),
            "{err}"
        );
    }
    // The killed run resumes (its lock ended with its process).
    let r = train(&["--resume", "--total-steps", "1000"], None, &out);
    assert!(r.status.success(), "{}", stderr(&r));
    assert!(String::from_utf8_lossy(&r.stdout).contains("done: "));
}
