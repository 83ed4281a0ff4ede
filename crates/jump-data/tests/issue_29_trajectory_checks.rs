//! Issue 29, point 4: a trajectory file is checked against what it claims: its joint names are
//! the robot's in the robot's order (not only twelve of them), its time increases, and its joint
//! angles are radians inside the robot's limits.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use std::path::Path;

use a1_model::{JointId, Robot};
use jump_data::{Error, JumpTrajectory};
use serde_json::Value;

fn library() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/trajectories")
}

fn committed_json() -> Value {
    let text = std::fs::read_to_string(library().join("jump_x0.60_z0.20.json")).unwrap();
    serde_json::from_str(&text).unwrap()
}

fn parse(v: &Value) -> jump_data::Result<JumpTrajectory> {
    JumpTrajectory::from_json_str(&v.to_string(), Path::new("edited.json"))
}

/// The edited file loads (its shapes are fine) but does not fit the A1.
fn robot_error(v: &Value) -> Error {
    parse(v)
        .unwrap()
        .check_robot(&Robot::a1(), "edited.json")
        .unwrap_err()
}

#[test]
fn every_committed_trajectory_fits_the_a1() {
    let robot = Robot::a1();
    let mut n = 0;
    for entry in std::fs::read_dir(library()).unwrap() {
        let p = entry.unwrap().path();
        if p.extension().is_some_and(|x| x == "json") {
            let t = JumpTrajectory::load(&p).unwrap();
            t.check_robot(&robot, &p.display().to_string()).unwrap();
            n += 1;
        }
    }
    assert!(n >= 10, "{n} files");
}

#[test]
fn a_permuted_joint_order_is_refused() {
    let mut v = committed_json();
    let names = v["joint_names"].as_array_mut().unwrap();
    names.swap(1, 2); // FR thigh <-> FR calf: same names, other order
    let err = robot_error(&v);
    let text = err.to_string();
    match &err {
        Error::JointNames {
            index,
            found,
            expected,
            ..
        } => {
            assert_eq!(*index, 1);
            assert_eq!(found, "FR_calf_joint");
            assert_eq!(expected, "FR_thigh_joint");
        }
        other => panic!("expected JointNames, got {other:?}"),
    }
    assert!(
        text.contains("edited.json") && text.contains("permuted"),
        "{text}"
    );
}

#[test]
fn another_robots_joint_names_are_refused() {
    let mut v = committed_json();
    let anymal = [
        "RF_HAA", "RF_HFE", "RF_KFE", "LF_HAA", "LF_HFE", "LF_KFE", "RH_HAA", "RH_HFE", "RH_KFE",
        "LH_HAA", "LH_HFE", "LH_KFE",
    ];
    v["joint_names"] = anymal.iter().map(|s| Value::from(*s)).collect();
    let text = robot_error(&v).to_string();
    assert!(
        text.contains("joint_names[0] is `RF_HAA`")
            && text.contains("FR_hip_joint")
            && text.contains("not a joint of robot"),
        "{text}"
    );
}

#[test]
fn reversed_time_is_refused() {
    let mut v = committed_json();
    let t = v["coarse"]["t_s"].as_array_mut().unwrap();
    t.reverse();
    let err = parse(&v).unwrap_err();
    let text = err.to_string();
    assert!(matches!(err, Error::NonIncreasingTime { .. }), "{err:?}");
    assert!(
        text.contains("edited.json") && text.contains("coarse.t_s") && text.contains("sample 1"),
        "{text}"
    );
    // A repeated time in the fine samples.
    let mut v = committed_json();
    let t1 = v["fine"]["t_s"][10].clone();
    v["fine"]["t_s"][11] = t1;
    let text = parse(&v).unwrap_err().to_string();
    assert!(
        text.contains("fine.t_s") && text.contains("sample 11"),
        "{text}"
    );
}

#[test]
fn joint_angles_in_degrees_are_refused_naming_joint_and_sample() {
    let mut v = committed_json();
    for q in v["fine"]["q_rad"].as_array_mut().unwrap() {
        for x in q.as_array_mut().unwrap() {
            *x = Value::from(x.as_f64().unwrap().to_degrees());
        }
    }
    let err = robot_error(&v);
    let text = err.to_string();
    match &err {
        Error::JointOutOfLimits {
            field,
            sample,
            joint,
            ..
        } => {
            assert_eq!(field, "fine");
            assert_eq!(*sample, 0);
            // Hips are 0 in either unit: the FR thigh is the first joint out of its limits.
            assert_eq!(joint, &Robot::a1().joint(JointId::ALL[1]).name);
        }
        other => panic!("expected JointOutOfLimits, got {other:?}"),
    }
    assert!(
        text.contains("edited.json")
            && text.contains("sample 0")
            && text.contains("FR_thigh_joint")
            && text.contains("degrees"),
        "{text}"
    );
}
