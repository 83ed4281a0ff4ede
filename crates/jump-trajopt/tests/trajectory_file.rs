//! The trajectory file: 12-joint mapping, 10 ms and 1 ms grids, round trip, loader errors.
#![allow(clippy::needless_range_loop, clippy::unwrap_used, clippy::expect_used)]

use jump_data::Error;
use jump_trajopt::{
    JOINT_NAMES, JumpGoal, JumpTrajectory, PlanarModel, SCHEMA_VERSION, Solution, TrajoptSettings,
    solve,
};

fn quick_solution() -> Solution {
    let mut s = TrajoptSettings::default();
    s.sqp.max_iterations = 3; // the file format does not need a converged jump
    solve(
        &PlanarModel::a1(),
        &s,
        JumpGoal { x_m: 0.6, z_m: 0.2 },
        None,
    )
    .unwrap()
}

#[test]
fn twelve_joint_mapping_and_grids() {
    let m = PlanarModel::a1();
    let sol = quick_solution();
    let t = sol.to_trajectory(&a1_model::Robot::a1(), 0.001).unwrap();
    assert_eq!(t.schema_version, SCHEMA_VERSION);
    // the file records the motor limits and the platform margin it was planned with
    let planned = t.planned_with.expect("limits recorded");
    assert_eq!(planned, sol.planned_with);
    assert_eq!(planned.motor, motor_limits::MotorParams::a1());
    assert!(planned.voltage_limit && planned.power_limit);
    assert_eq!(
        planned.platform_margin_m,
        TrajoptSettings::default().platform_margin_m
    );
    assert_eq!(t.joint_names, JOINT_NAMES);
    assert_eq!(t.coarse.len(), 121);
    assert_eq!(t.fine.len(), 1201);
    assert!((t.fine.t_s[1200] - 1.2).abs() < 1e-9 && (t.fine.t_s[7] - 0.007).abs() < 1e-9);
    for (a, b) in t.phase_end_s.iter().zip([0.5, 0.8, 1.2]) {
        assert!((a - b).abs() < 1e-9, "{:?}", t.phase_end_s);
    }
    // grid knot 10 of the plan (no phase switch before it; with the Hermite-Simpson midpoint
    // knots it is solution knot 20)
    let k = &sol.knots[20];
    assert!(!k.midpoint && (k.t_s - 0.1).abs() < 1e-12);
    let q = &t.coarse.q_rad[10];
    for leg in 0..4 {
        assert_eq!(q[3 * leg], 0.0, "hips are zero");
    }
    assert_eq!((q[1], q[2]), (k.q[3], k.q[4]), "FR = planar front");
    assert_eq!((q[4], q[5]), (k.q[3], k.q[4]), "FL = FR");
    assert_eq!((q[7], q[8]), (k.q[5], k.q[6]), "RR = planar rear");
    assert_eq!((q[10], q[11]), (k.q[5], k.q[6]), "RL = RR");
    let tau = &t.coarse.tau_nm[10];
    assert!(
        (tau[1] - 0.5 * k.tau_nm[0]).abs() < 1e-12 && (tau[11] - 0.5 * k.tau_nm[3]).abs() < 1e-12
    );
    // hips in contact: the abduction torque that balances the moment of the planned ground
    // force about the hip axis (trunk x through the hip origin), half the pair's force per leg,
    // computed here from the cross product, not the Jacobian
    let robot = a1_model::Robot::a1();
    for (leg, pair) in [(0, 0), (1, 0), (2, 1), (3, 1)] {
        let f = k.force_n[pair].expect("double contact at 0.1 s");
        let (sp, cp) = k.q[2].sin_cos();
        // world -> trunk for a rotation by pitch about +y
        let f_trunk =
            nalgebra::Vector3::new(cp * f[0] - sp * f[1], 0.0, sp * f[0] + cp * f[1]) * 0.5;
        let g = robot.leg_geometry(a1_model::Leg::ALL[leg]);
        let r = nalgebra::Vector3::from(t.coarse.foot_pos_trunk_m[10][leg]) - g.hip_origin_m;
        let moment_x = r.cross(&f_trunk).x;
        assert!(
            (tau[3 * leg] + moment_x).abs() < 1e-9,
            "leg {leg}: hip torque {} vs -moment {}",
            tau[3 * leg],
            -moment_x
        );
        assert!(tau[3 * leg].abs() > 1.0, "a real moment: {}", tau[3 * leg]);
    }
    assert!(
        tau[0] * tau[3] < 0.0,
        "left and right hips mirror each other"
    );
    let flight = t
        .coarse
        .phase
        .iter()
        .position(|p| *p == jump_trajopt::Phase::Flight)
        .unwrap();
    assert!(
        t.coarse.tau_nm[flight..]
            .iter()
            .all(|row| (0..4).all(|l| row[3 * l] == 0.0))
    );
    assert!(
        t.coarse.tau_nm[flight - 1][6] != 0.0,
        "rear hips until lift-off"
    );
    // foot in the trunk frame agrees with the planar foot (world) at zero pitch offset
    let pw = m.foot_position(&k.q, 0);
    let (s, c) = k.q[2].sin_cos();
    let ft = t.coarse.foot_pos_trunk_m[10][0];
    assert!((pw[0] - (k.q[0] + c * ft[0] + s * ft[2])).abs() < 1e-9);
    assert!((pw[1] - (k.q[1] - s * ft[0] + c * ft[2])).abs() < 1e-9);
    assert!(
        ft[1] < 0.0 && t.coarse.foot_pos_trunk_m[10][1][1] > 0.0,
        "right foot y < 0"
    );
    // the fine grid interpolates q as the cubic Hermite polynomial of the interval: at its
    // midpoint (fine index 105) (q0 + q1)/2 + h/8 (qd0 - qd1)
    let (c0, c1) = (&t.coarse, 10);
    let mid = 0.5 * (c0.q_rad[c1][2] + c0.q_rad[c1 + 1][2])
        + 0.01 / 8.0 * (c0.qd_rad_s[c1][2] - c0.qd_rad_s[c1 + 1][2]);
    assert!((t.fine.q_rad[105][2] - mid).abs() < 1e-12);
    // and the torque quadratically through the midpoint knot: exactly its torque there
    let km = &sol.knots[21];
    assert!(km.midpoint);
    assert!((t.fine.tau_nm[105][2] - 0.5 * km.tau_nm[1]).abs() < 1e-9);
    // foot velocity = d/dt foot position (finite difference over the coarse grid, loose)
    let dp = (t.coarse.foot_pos_trunk_m[61][2][0] - t.coarse.foot_pos_trunk_m[59][2][0]) / 0.02;
    let v = t.coarse.foot_vel_trunk_m_s[60][2][0];
    assert!((dp - v).abs() < 0.05 * (1.0 + v.abs()), "{dp} vs {v}");
}

#[test]
fn save_load_round_trip_and_loader_errors() {
    let t = quick_solution()
        .to_trajectory(&a1_model::Robot::a1(), 0.001)
        .unwrap();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("jump.json");
    t.save(&path).unwrap();
    let back = JumpTrajectory::load(&path).unwrap();
    assert_eq!(back, t);

    let text = std::fs::read_to_string(&path).unwrap();
    let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
    v["schema_version"] = serde_json::json!(99);
    let err = JumpTrajectory::from_json_str(&v.to_string(), &path).unwrap_err();
    assert!(
        matches!(
            err,
            Error::UnknownSchemaVersion {
                found: 99,
                supported: 1,
                ..
            }
        ),
        "{err}"
    );

    let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
    v["fine"]["tau_nm"].as_array_mut().unwrap().pop();
    let err = JumpTrajectory::from_json_str(&v.to_string(), &path).unwrap_err();
    assert!(
        matches!(&err, Error::ShapeMismatch { field, expected: 1201, got: 1200, .. } if field == "fine.tau_nm"),
        "{err}"
    );

    let mut v: serde_json::Value = serde_json::from_str(&text).unwrap();
    v["coarse"]["q_rad"][3].as_array_mut().unwrap().pop();
    let err = JumpTrajectory::from_json_str(&v.to_string(), &path).unwrap_err();
    assert!(matches!(err, Error::Json { .. }), "11 joints: {err}");

    let err = JumpTrajectory::load(dir.path().join("missing.json")).unwrap_err();
    assert!(matches!(err, Error::Io { .. }));
}

/// The committed files, written before the limits were recorded, still load (without them).
#[test]
fn committed_files_without_planned_limits_load() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../assets/trajectories/jump_x0.60_z0.20.json");
    let text = std::fs::read_to_string(&path).unwrap();
    assert!(!text.contains("planned_with"));
    assert_eq!(JumpTrajectory::load(&path).unwrap().planned_with, None);
}

/// The committed library keeps all twelve motors, hips included, within the battery power at
/// every 10 ms knot, as the controller's power stage counts them (files from an optimizer that
/// counted only the eight thigh and calf motors, drew up to 1343 W at the knots of
/// (0.7, 0.4)). Between knots the 1 ms file interpolates, which may exceed it by a few watts.
#[test]
fn library_files_keep_twelve_motors_within_the_battery_power_at_the_knots() {
    let motor = motor_limits::MotorModel::new(motor_limits::MotorParams::a1()).unwrap();
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/trajectories");
    let mut files = 0;
    for entry in std::fs::read_dir(&dir).unwrap() {
        let path = entry.unwrap().path();
        if path.extension().and_then(|e| e.to_str()) != Some("json") {
            continue;
        }
        let t = JumpTrajectory::load(&path).unwrap();
        let mut peak = 0.0f64;
        for (tau, qd) in t.coarse.tau_nm.iter().zip(&t.coarse.qd_rad_s) {
            let p: f64 = (0..12).map(|j| motor.power_w(tau[j], qd[j])).sum();
            peak = peak.max(p);
        }
        let limit = motor.battery_power_w();
        assert!(
            peak <= limit + 1e-3,
            "{}: {peak} W > {limit} W",
            path.display()
        );
        assert!(
            peak <= t.peak_power_w + 1e-3,
            "{}: {peak} W above the file's peak {} W",
            path.display(),
            t.peak_power_w
        );
        files += 1;
    }
    assert_eq!(files, 13);
}
