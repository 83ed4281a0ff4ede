//! `jumpctl record` and `jumpctl gap` end to end (needs libmujoco: run with
//! `cargo test -p cli --features mujoco --test gap_cli`).
#![cfg(feature = "mujoco")]
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::Path;
use std::process::{Command, Output};

fn jumpctl(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_jumpctl"))
        .args(args)
        .output()
        .unwrap()
}

fn ok(o: &Output) -> String {
    let out = String::from_utf8_lossy(&o.stdout).into_owned();
    assert!(
        o.status.success(),
        "{out}\n{}",
        String::from_utf8_lossy(&o.stderr)
    );
    out
}

fn p(path: &Path) -> &str {
    path.to_str().unwrap()
}

#[test]
fn record_then_gap_names_the_effect_and_the_overlay_closes_the_gap() {
    let dir = tempfile::tempdir().unwrap();
    let log = dir.path().join("damped.csv");
    ok(&jumpctl(&[
        "record",
        "--out",
        p(&log),
        "--duration-s",
        "2.5",
        "--seed",
        "11",
        "--plant-effect",
        "joint-damping=0.5",
    ]));
    let out1 = dir.path().join("gap1");
    let s = ok(&jumpctl(&["gap", "--measured", p(&log), "--out", p(&out1)]));
    assert!(s.contains("identified joint-damping"), "{s}");
    let overlay = out1.join("model-overlay.toml");
    assert!(out1.join("report.md").exists() && overlay.exists());
    // Starting from the overlay, nothing is missing any more.
    let out2 = dir.path().join("gap2");
    let s = ok(&jumpctl(&[
        "gap",
        "--measured",
        p(&log),
        "--out",
        p(&out2),
        "--model-overlay",
        p(&overlay),
    ]));
    assert!(s.contains("no significant missing effect"), "{s}");
}

#[test]
fn record_jump_needs_a_trajectory_and_writes_the_chosen_rate_and_columns() {
    let dir = tempfile::tempdir().unwrap();
    let log = dir.path().join("jump.csv");
    let o = jumpctl(&["record", "--protocol", "jump", "--out", p(&log)]);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("--trajectory"), "{err}");

    let traj = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../assets/trajectories/jump_x0.50_z0.00.json"
    );
    ok(&jumpctl(&[
        "record",
        "--protocol",
        "jump",
        "--trajectory",
        traj,
        "--rate-hz",
        "500",
        "--no-contacts",
        "--landing-hold-s",
        "0.3",
        "--controller-limits",
        "voltage-and-power",
        "--out",
        p(&log),
    ]));
    let text = std::fs::read_to_string(&log).unwrap();
    let header = text.lines().find(|l| l.starts_with("time_s")).unwrap();
    assert!(!header.contains("contact_"), "{header}");
    assert!(text.contains("# protocol=jump"), "{}", &text[..300]);
    let rows: Vec<&str> = text
        .lines()
        .filter(|l| !l.starts_with('#'))
        .skip(1)
        .collect();
    // 0.2 s lead-in (100 rows), the 1.2 s trajectory (601 rows, both ends), 0.3 s hold
    // (150 rows) and the final state, at 500 Hz.
    assert_eq!(rows.len(), 852);
    let t1: f64 = rows[1].split(',').next().unwrap().parse().unwrap();
    assert!((t1 - 0.002).abs() < 1e-9, "{t1}");
}
