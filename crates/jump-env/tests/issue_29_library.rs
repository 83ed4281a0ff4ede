//! Issue 29, points 4 and 6: the trajectory library refuses a file of another robot or with a
//! permuted joint order (not only a wrong joint count), says why when every file of a folder is
//! left out, and refuses a NaN `max_violation`.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use std::path::{Path, PathBuf};

use a1_model::Robot;
use jump_env::{Error, MAX_ACCEPTED_VIOLATION, load_library, load_library_skipping};
use serde_json::Value;

fn committed(name: &str) -> Value {
    let p = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../assets/trajectories")
        .join(name);
    serde_json::from_str(&std::fs::read_to_string(p).unwrap()).unwrap()
}

/// A fresh folder holding `files` (name, JSON).
fn folder(tag: &str, files: &[(&str, &Value)]) -> PathBuf {
    let d = std::env::temp_dir().join(format!("jump-env-issue29-{tag}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    std::fs::create_dir_all(&d).unwrap();
    for (name, v) in files {
        std::fs::write(d.join(name), v.to_string()).unwrap();
    }
    d
}

#[test]
fn a_permuted_joint_order_is_refused_naming_the_file() {
    let good = committed("jump_x0.60_z0.20.json");
    let mut permuted = good.clone();
    // The rear-right and rear-left legs swapped: twelve A1 names, another order.
    let names = permuted["joint_names"].as_array_mut().unwrap();
    for i in 0..3 {
        names.swap(6 + i, 9 + i);
    }
    let dir = folder(
        "permuted",
        &[("a_good.json", &good), ("b_swapped.json", &permuted)],
    );
    for err in [
        load_library(&Robot::a1(), &dir, MAX_ACCEPTED_VIOLATION).unwrap_err(),
        load_library_skipping(&Robot::a1(), &dir, MAX_ACCEPTED_VIOLATION).unwrap_err(),
    ] {
        let text = err.to_string();
        assert!(matches!(err, Error::Library { .. }), "{text}");
        assert!(
            text.contains("b_swapped.json")
                && text.contains("joint_names[6] is `RL_hip_joint`")
                && text.contains("permuted"),
            "{text}"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn another_robots_joint_names_are_refused() {
    let mut other = committed("jump_x0.60_z0.20.json");
    other["joint_names"] = (0..12).map(|i| Value::from(format!("joint{i}"))).collect();
    let dir = folder("other-robot", &[("other.json", &other)]);
    let text = load_library(&Robot::a1(), &dir, MAX_ACCEPTED_VIOLATION)
        .unwrap_err()
        .to_string();
    assert!(
        text.contains("other.json") && text.contains("`joint0` is not a joint of robot"),
        "{text}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn when_every_file_is_left_out_the_error_says_why_for_each() {
    let mut a = committed("jump_x0.60_z0.20.json");
    a["status"] = Value::from("max-iterations");
    a["stats"]["violation_inf"] = Value::from(0.25);
    let mut b = committed("jump_x0.50_z0.00.json");
    b["status"] = Value::from("stalled");
    b["stats"]["violation_inf"] = Value::from(0.5);
    let dir = folder("all-unsolved", &[("a.json", &a), ("b.json", &b)]);
    let text = load_library_skipping(&Robot::a1(), &dir, MAX_ACCEPTED_VIOLATION)
        .unwrap_err()
        .to_string();
    assert!(
        text.contains("all 2 left out")
            && text.contains("'a'")
            && text.contains("MaxIterations")
            && text.contains("'b'")
            && text.contains("Stalled"),
        "{text}"
    );
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn a_nan_or_negative_max_violation_is_refused() {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/trajectories");
    for bad in [f64::NAN, -1e-5] {
        let err = load_library_skipping(&Robot::a1(), &dir, bad).unwrap_err();
        let text = err.to_string();
        assert!(
            matches!(
                err,
                Error::InvalidSetting {
                    field: "max_violation",
                    ..
                }
            ),
            "{text}"
        );
        assert!(
            text.contains("max_violation") && text.contains(&bad.to_string()),
            "{text}"
        );
    }
}
