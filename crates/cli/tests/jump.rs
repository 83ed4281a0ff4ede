//! `jumpctl jump` end to end (simulator build): a goal between the library's is planned,
//! tracked and written; the files agree with each other; a goal outside the optimizer's range
//! is refused by name before anything is written.
#![cfg(feature = "mujoco")]
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::process::Command;

fn jumpctl() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_jumpctl"));
    c.current_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/../.."));
    c
}

#[test]
fn a_goal_between_the_library_goals_is_planned_tracked_and_written() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("j");
    let o = jumpctl()
        .args(["jump", "--x", "0.65", "--z", "0.05", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        o.status.success(),
        "{stdout}{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(stdout.contains("Converged"), "{stdout}");
    let traj = jump_trajopt::JumpTrajectory::load(out.join("trajectory.json")).unwrap();
    assert_eq!((traj.goal.x_m, traj.goal.z_m), (0.65, 0.05));
    assert_eq!(traj.status, jump_trajopt::SolveStatus::Converged);
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("report.json")).unwrap()).unwrap();
    assert_eq!(report["reference"], "jump_x0.650_z0.050");
    // The feed-forward controller lands a freshly planned jump under ideal conditions.
    assert_eq!(report["landed"], true, "{report}");
    assert!(report["reward"].as_f64().unwrap() > 85.0, "{report}");
    assert!(
        report["landing_error_m"].as_f64().unwrap() < 0.05,
        "{report}"
    );
    let trace = std::fs::read_to_string(out.join("trace/episode_0.csv")).unwrap();
    assert!(trace.lines().count() > 1000, "a whole jump at 1 kHz");
    let png = std::fs::read(out.join("strip.png")).unwrap();
    assert_eq!(&png[1..4], b"PNG");
}

#[test]
fn a_goal_outside_the_range_is_refused_by_name_and_writes_nothing() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("j");
    let o = jumpctl()
        .args(["jump", "--x", "3.0", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("x 3 m"), "{err}");
    assert!(!out.exists());
    let o = jumpctl()
        .args(["jump", "--x", "0.6", "--noise", "bumpy", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && err.contains("bumpy"), "{err}");
}
