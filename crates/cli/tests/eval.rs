//! `jumpctl eval` end to end (simulator build): a reference filter, traces that agree with the
//! episode table, a model overlay from `jumpctl gap`, and clear errors.
#![cfg(feature = "mujoco")]
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::Path;
use std::process::Command;

fn jumpctl() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_jumpctl"));
    c.current_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/../.."));
    c
}

fn eval(out: &Path, extra: &[&str]) -> std::process::Output {
    jumpctl()
        .args([
            "eval",
            "--reference",
            "jump_x0.60_z0.00",
            "--episodes",
            "2",
            "--threads",
            "1",
        ])
        .arg("--out")
        .arg(out)
        .args(extra)
        .output()
        .unwrap()
}

fn rewards(out: &Path) -> Vec<f64> {
    let text = std::fs::read_to_string(out.join("episodes.csv")).unwrap();
    text.lines()
        .skip(1)
        .map(|l| l.split(',').nth(2).unwrap().parse().unwrap())
        .collect()
}

#[test]
fn traces_match_the_episode_table() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("e");
    let o = eval(&out, &["--traces", "2", "--noise", "blocks-5cm"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let r = rewards(&out);
    assert_eq!(r.len(), 2);
    for (k, reward) in r.iter().enumerate() {
        let meta: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(out.join(format!("traces/episode_{k}.json"))).unwrap(),
        )
        .unwrap();
        assert_eq!(meta["reference"], "jump_x0.60_z0.00");
        assert_eq!(meta["policy"], "feedforward");
        assert_eq!(meta["report"]["reward"].as_f64().unwrap(), *reward);
        let csv = std::fs::read_to_string(out.join(format!("traces/episode_{k}.csv"))).unwrap();
        assert!(
            csv.lines().count() > 1000,
            "a jump is more than 1 s of ticks"
        );
    }
}

#[test]
fn an_unknown_reference_names_the_known_ones() {
    let dir = tempfile::tempdir().unwrap();
    let o = jumpctl()
        .args(["eval", "--reference", "jump_x9", "--episodes", "1", "--out"])
        .arg(dir.path())
        .output()
        .unwrap();
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("jump_x9") && err.contains("jump_x0.60_z0.00"),
        "{err}"
    );
}

#[test]
fn a_model_overlay_changes_the_simulated_robot_and_unsupported_effects_are_named() {
    let dir = tempfile::tempdir().unwrap();
    let write = |name: &str, effects: &str| {
        let p = dir.path().join(name);
        std::fs::write(
            &p,
            format!("schema_version = 1\nsource = \"test\"\n[effects]\n{effects}\n[scene]\n"),
        )
        .unwrap();
        p
    };
    let nominal = dir.path().join("nominal");
    assert!(eval(&nominal, &[]).status.success());
    // Heavy joint damping (2 N m s/rad against the URDF's 0.01) slows the push-off.
    let damped = write("damped.toml", "joint-damping = 2.0");
    let out = dir.path().join("damped");
    let o = eval(&out, &["--model-overlay", damped.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(String::from_utf8_lossy(&o.stderr).contains("JointDamping"));
    assert_ne!(rewards(&out), rewards(&nominal));
    // Actuator effects act on the plant: a 20 ms delay and a weak motor change the episodes.
    let slow = write("slow.toml", "actuation-delay = 0.02\nmotor-strength = 0.7");
    let out_slow = dir.path().join("slow");
    let o = eval(&out_slow, &["--model-overlay", slow.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("ActuationDelay") && err.contains("MotorStrength"),
        "{err}"
    );
    assert_ne!(rewards(&out_slow), rewards(&nominal));
    // A plant-only test effect is not representable by the env: an error naming it, or a
    // warning with --partial-overlay.
    let delay = write(
        "offset.toml",
        "fr-calf-torque-offset = 1.0\njoint-damping = 2.0",
    );
    let o = eval(
        &dir.path().join("d1"),
        &["--model-overlay", delay.to_str().unwrap()],
    );
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("FrCalfTorqueOffset") && err.contains("--partial-overlay"),
        "{err}"
    );
    let d2 = dir.path().join("d2");
    let o = eval(
        &d2,
        &[
            "--model-overlay",
            delay.to_str().unwrap(),
            "--partial-overlay",
        ],
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(rewards(&d2), rewards(&out));
}
