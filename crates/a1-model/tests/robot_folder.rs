//! Robot folders: the bundled A1 and the Go1 load and agree with their URDFs; a broken
//! description is refused with an error that names the file and the field.
#![allow(clippy::unwrap_used, clippy::expect_used)] // a failed set-up is a failed test

use std::path::{Path, PathBuf};

use a1_model::{A1_DIR, A1_URDF, Error, JointGains, RobotFolder};
use motor_limits::MotorParams;

fn go1_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/go1")
}

/// The A1 folder states the paper's numbers: Table I's motor constants (`MotorParams::a1`) and
/// the two gain sets, and the paper's 13 library goals.
#[test]
fn the_a1_folder_states_the_papers_motor_gains_and_goals() {
    let a1 = RobotFolder::a1();
    let d = a1.description();
    assert_eq!(a1.name(), "a1");
    assert_eq!(d.motor, MotorParams::a1());
    assert_eq!(d.gains.high, JointGains::HIGH);
    assert_eq!(d.gains.low, JointGains::LOW);
    assert_eq!(d.library.goals_m.len(), 13);
    assert_eq!(a1.robot().home_pose()[..3], [0.0, 0.9, -1.8]);
    // the same files from disk give the same robot
    let loaded = RobotFolder::load(A1_DIR).expect("assets/a1 loads");
    assert_eq!(loaded.description(), d);
    assert_eq!(loaded.urdf_xml(), A1_URDF);
}

#[test]
fn the_go1_folder_loads_with_its_own_numbers() {
    let go1 = RobotFolder::load(go1_dir()).expect("assets/go1 loads");
    let d = go1.description();
    assert_eq!(go1.name(), "go1");
    assert_eq!(go1.robot().name(), "go1");
    assert_eq!(d.motor.torque_limit_nm, 23.7);
    // the assumed gear ratio gives the Go1's ~30 rad/s no-load joint speed
    let no_load =
        d.motor.battery_voltage_v / (d.motor.velocity_constant_v_s_per_rad * d.motor.gear_ratio);
    assert!(
        (no_load - 30.0).abs() < 0.1,
        "no-load speed {no_load} rad/s"
    );
    assert!((go1.robot().total_mass_kg() - 12.012).abs() < 1e-9);
    assert!(
        d.library
            .goals_m
            .iter()
            .all(|&[x, z]| d.library.contains(x, z))
    );
}

/// Writes a copy of the A1 folder whose `robot.toml` is `edit(text)`, and loads it.
fn load_edited(edit: impl Fn(&str) -> String) -> Result<RobotFolder, Error> {
    let dir = tempfile::tempdir().expect("tempdir");
    let text = std::fs::read_to_string(Path::new(A1_DIR).join("robot.toml")).expect("read");
    std::fs::write(dir.path().join("robot.toml"), edit(&text)).expect("write");
    std::fs::write(dir.path().join("a1.urdf"), A1_URDF).expect("write");
    RobotFolder::load(dir.path())
}

fn message(r: Result<RobotFolder, Error>) -> String {
    match r {
        Ok(f) => panic!("loaded {}", f.name()),
        Err(e) => e.to_string(),
    }
}

#[test]
fn a_missing_motor_constant_is_an_error_not_the_a1s_value() {
    let m = message(load_edited(|t| t.replace("gear_ratio = 9.0\n", "")));
    assert!(
        m.contains("robot.toml") && m.contains("[motor] lacks `gear_ratio`"),
        "{m}"
    );
    let m = message(load_edited(|t| t.replace("kd_nm_s_per_rad = 2.0\n", "")));
    assert!(m.contains("[gains.low] lacks `kd_nm_s_per_rad`"), "{m}");
    let m = message(load_edited(|t| t.replace("kd_nm_s_per_rad = 4.0\n", "")));
    assert!(m.contains("[gains.landing] lacks `kd_nm_s_per_rad`"), "{m}");
    let m = message(load_edited(|t| {
        let i = t.find("[gains.landing]").expect("the A1 has landing gains");
        t[..i].to_owned() + &t[i..].replacen("[gains.landing]", "[gains.spare]", 1)
    }));
    assert!(m.contains("landing"), "{m}");
}

#[test]
fn an_unknown_key_is_named() {
    let m = message(load_edited(|t| {
        t.replace("foot_radius_m = 0.02", "foot_radius_m = 0.02\nfeet = 4")
    }));
    assert!(m.contains("unknown field `feet`"), "{m}");
}

#[test]
fn a_description_that_disagrees_with_its_urdf_names_both_values() {
    let m = message(load_edited(|t| {
        t.replace("name = \"a1\"", "name = \"go1\"")
    }));
    assert!(
        m.contains("`name` is `go1` but the URDF `a1.urdf` is robot `a1`"),
        "{m}"
    );
    let m = message(load_edited(|t| {
        t.replace("foot_radius_m = 0.02", "foot_radius_m = 0.025")
    }));
    assert!(
        m.contains("`foot_radius_m` is 0.025 m but the URDF's foot spheres have 0.02 m"),
        "{m}"
    );
    let m = message(load_edited(|t| {
        t.replace("torque_limit_nm = 33.5", "torque_limit_nm = 40.0")
    }));
    assert!(
        m.contains("`motor.torque_limit_nm` is 40 N m, above the URDF's effort limit 33.5 N m of `FR_hip_joint`"),
        "{m}"
    );
    let m = message(load_edited(|t| {
        t.replace("[0.0, 0.9, -1.8]", "[0.0, 0.9, -0.5]")
    }));
    assert!(
        m.contains("`stand_pose_rad[2]` is -0.5 rad, outside the URDF's limits"),
        "{m}"
    );
}

#[test]
fn bad_values_are_refused_by_field() {
    let m = message(load_edited(|t| {
        t.replace("gear_ratio = 9.0", "gear_ratio = -9.0")
    }));
    assert!(
        m.contains("`motor.gear_ratio` is -9: must be finite and > 0"),
        "{m}"
    );
    let m = message(load_edited(|t| {
        t.replace("kp_nm_per_rad = 300.0", "kp_nm_per_rad = nan")
    }));
    assert!(m.contains("`gains.high.kp_nm_per_rad` is NaN"), "{m}");
    let m = message(load_edited(|t| {
        t.replace("[0.7, 0.4],", "[0.7, 0.4], [0.9, 0.0],")
    }));
    assert!(
        m.contains("`library.goals_m[13]` is (0.9, 0) m, outside the range 0.5 <= x <= 0.8 m"),
        "{m}"
    );
    let m = message(load_edited(|t| {
        t.replace("[0.7, 0.4],", "[0.7, 0.4], [0.5, 0.0],")
    }));
    assert!(
        m.contains("`library.goals_m[13]` (0.5, 0) m is listed twice"),
        "{m}"
    );
    let m = message(load_edited(|t| {
        t.replace("urdf = \"a1.urdf\"", "urdf = \"../a1.urdf\"")
    }));
    assert!(
        m.contains("`urdf` is `../a1.urdf`: name a file inside the robot folder"),
        "{m}"
    );
    let m = message(load_edited(|t| t.replace("name = \"a1\"", "name = [1]")));
    assert!(
        m.contains("robot.toml") && m.contains("invalid type"),
        "{m}"
    );
}

#[test]
fn a_folder_without_a_description_is_not_a_robot_folder() {
    let dir = tempfile::tempdir().expect("tempdir");
    let m = message(RobotFolder::load(dir.path()));
    assert!(
        m.contains("robot.toml") && m.contains("cannot read it"),
        "{m}"
    );
    let m = message(RobotFolder::load(dir.path().join("nowhere")));
    assert!(m.contains("is not a robot folder"), "{m}");
}
