//! Issue 29 through the binary: inputs that used to panic, or to give a silent or meaningless
//! result, are clear errors that name the problem, and nothing is written.
//! `cargo test -p cli --features mujoco --test issue_29_inputs`.
#![cfg(feature = "mujoco")]
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use std::path::Path;
use std::process::Output;

fn jumpctl(args: &[&str]) -> Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_jumpctl"))
        .current_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/../.."))
        .args(args)
        .output()
        .unwrap()
}

fn p(path: &Path) -> &str {
    path.to_str().unwrap()
}

/// The stderr of a run that must fail with exit code 1 (an error, not a panic's 101).
fn fails(o: &Output) -> String {
    let err = String::from_utf8_lossy(&o.stderr).into_owned();
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    err
}

fn ok(o: &Output) {
    assert!(
        o.status.success(),
        "{}\n{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
}

#[test]
fn gap_with_a_window_that_does_not_fit_the_log_is_an_error_not_a_panic() {
    let dir = tempfile::tempdir().unwrap();
    let log = dir.path().join("sweep.csv");
    ok(&jumpctl(&[
        "record",
        "--out",
        p(&log),
        "--duration-s",
        "0.5",
    ]));
    for (window, says) in [
        ("1e19", "longer than the log"),
        ("1e-9", "at least 2 rows"),
        ("0.4", "too short for two windows"),
    ] {
        let out = dir.path().join(format!("gap_{window}"));
        let err = fails(&jumpctl(&[
            "gap",
            "--measured",
            p(&log),
            "--window-s",
            window,
            "--out",
            p(&out),
        ]));
        assert!(
            err.contains("window_s")
                && err.contains(says)
                && err.contains("0.500 s")
                && err.contains("1000.0 Hz"),
            "--window-s {window}: {err}"
        );
        assert!(!out.exists(), "--window-s {window} wrote {}", out.display());
    }
}

#[test]
fn eval_refuses_zero_episodes_and_a_nan_max_violation_before_writing() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("eval");
    let err = fails(&jumpctl(&["eval", "--episodes", "0", "--out", p(&out)]));
    assert!(
        err.contains("--episodes 0") && err.contains("at least one episode"),
        "{err}"
    );
    assert!(!out.exists());
    let err = fails(&jumpctl(&[
        "eval",
        "--episodes",
        "1000000000000000",
        "--out",
        p(&out),
    ]));
    assert!(
        err.contains("--episodes 1000000000000000") && err.contains("at most 100000"),
        "{err}"
    );
    assert!(!out.exists());
    for bad in ["NaN", "-1"] {
        let flag = format!("--max-violation={bad}");
        let err = fails(&jumpctl(&[
            "eval",
            "--episodes",
            "1",
            &flag,
            "--out",
            p(&out),
        ]));
        assert!(err.contains("--max-violation"), "{err}");
        assert!(!out.exists());
    }
}

#[test]
fn record_refuses_a_nan_negative_or_absurd_duration() {
    let dir = tempfile::tempdir().unwrap();
    let log = dir.path().join("x.csv");
    for bad in ["NaN", "-5", "0", "1e9"] {
        let flag = format!("--duration-s={bad}");
        let err = fails(&jumpctl(&["record", "--out", p(&log), &flag]));
        assert!(
            err.contains("duration_s") && err.contains("at most 600 s"),
            "--duration-s {bad}: {err}"
        );
        assert!(!log.exists(), "--duration-s {bad} wrote a log");
    }
}

#[test]
fn a_payload_outside_its_range_is_refused_from_the_flag_and_from_an_overlay() {
    let dir = tempfile::tempdir().unwrap();
    let log = dir.path().join("x.csv");
    let err = fails(&jumpctl(&[
        "record",
        "--out",
        p(&log),
        "--plant-effect",
        "payload=1e7",
    ]));
    assert!(
        err.contains("payload") && err.contains("[0, 10] kg"),
        "{err}"
    );
    // The same payload in a model overlay (as `jumpctl gap` writes them).
    let overlay = dir.path().join("model-overlay.toml");
    std::fs::write(
        &overlay,
        "schema_version = 1\nsource = \"hand-written\"\n\n[effects]\npayload = 1e7\n\n[scene]\n",
    )
    .unwrap();
    for cmd in [
        vec!["record", "--out", p(&log), "--model-overlay", p(&overlay)],
        vec![
            "eval",
            "--episodes",
            "1",
            "--model-overlay",
            p(&overlay),
            "--out",
            p(&dir.path().join("eval")),
        ],
    ] {
        let err = fails(&jumpctl(&cmd));
        assert!(
            err.contains("model-overlay.toml")
                && err.contains("payload")
                && err.contains("[0, 10] kg"),
            "{cmd:?}: {err}"
        );
    }
    assert!(!log.exists());
    assert!(!dir.path().join("eval").exists());
}

#[test]
fn render_refuses_a_trajectory_with_a_permuted_joint_order() {
    let dir = tempfile::tempdir().unwrap();
    let src = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../assets/trajectories/jump_x0.60_z0.00.json"
    );
    let mut v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(src).unwrap()).unwrap();
    v["joint_names"].as_array_mut().unwrap().swap(0, 3);
    let traj = dir.path().join("swapped.json");
    std::fs::write(&traj, v.to_string()).unwrap();
    let out = dir.path().join("render");
    let err = fails(&jumpctl(&[
        "render",
        "--trajectory",
        p(&traj),
        "--out",
        p(&out),
    ]));
    assert!(
        err.contains("swapped.json") && err.contains("permuted"),
        "{err}"
    );
}
