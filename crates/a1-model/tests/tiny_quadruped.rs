//! A second, small quadruped with other names and dimensions (tests/fixtures/urdf/tiny_quadruped.urdf)
//! loads through a custom JointNameMap, and its kinematics follow its own numbers.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use a1_model::{JointId, JointKind, JointNameMap, Leg, Robot};
use approx::assert_relative_eq;
use nalgebra::{Matrix3, Vector3};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

const TINY: &str = include_str!("../../../tests/fixtures/urdf/tiny_quadruped.urdf");

fn prefix(leg: Leg) -> &'static str {
    match leg {
        Leg::FrontRight => "rf",
        Leg::FrontLeft => "lf",
        Leg::RearRight => "rh",
        Leg::RearLeft => "lh",
    }
}

fn names() -> JointNameMap {
    JointNameMap::from_fn(
        "body",
        |id| {
            let kind = match id.kind {
                JointKind::Hip => "haa",
                JointKind::Thigh => "hfe",
                JointKind::Calf => "kfe",
            };
            format!("{}_{kind}", prefix(id.leg))
        },
        |leg| format!("{}_toe", prefix(leg)),
    )
}

fn tiny() -> Robot {
    Robot::from_urdf_str(TINY, &names()).unwrap()
}

/// Foot-sphere centre in the shank frame: ankle joint (0, 0, -0.2) rotated by pitch 0.3, then the
/// toe joint (0, 0, -0.04) and the sphere offset (0.003, 0, -0.001).
fn foot_centre() -> Vector3<f64> {
    let (s, c) = 0.3_f64.sin_cos();
    let (x, z) = (0.003, -0.04 - 0.001);
    Vector3::new(x * c + z * s, 0.0, -0.2 - x * s + z * c)
}

#[test]
fn loads_with_its_own_names_and_numbers() {
    let robot = tiny();
    assert_eq!(robot.name(), "tiny_quadruped");
    assert_eq!(robot.trunk_link(), "body");
    assert_eq!(robot.foot_link(Leg::RearLeft), "lh_toe");
    let knee = robot.joint(JointId::new(Leg::FrontLeft, JointKind::Calf));
    assert_eq!(knee.name, "lf_kfe");
    assert_eq!(knee.child_link, "lf_shank");
    assert_eq!((knee.lower_rad, knee.upper_rad), (-2.8, -0.5));
    assert_eq!((knee.effort_nm, knee.velocity_rad_s), (30.0, 16.0));
    assert_eq!((knee.damping_nm_s_per_rad, knee.friction_nm), (0.05, 0.1));
    let haa = robot.joint(JointId::new(Leg::RearRight, JointKind::Hip));
    assert_eq!((haa.damping_nm_s_per_rad, haa.friction_nm), (0.0, 0.0)); // no <dynamics>
    assert_eq!(robot.foot_radius_m(), 0.025);
    // 3.0 body + 0.1 IMU + 4 x (0.4 + 0.8 + 0.15 + 0.05)
    assert_relative_eq!(robot.total_mass_kg(), 8.7, epsilon = 1e-12);

    let g = robot.leg_geometry(Leg::FrontRight);
    assert_eq!(g.hip_origin_m, Vector3::new(0.25, -0.08, 0.01));
    assert_eq!(g.thigh_origin_m, Vector3::new(0.01, -0.06, -0.005));
    assert_eq!(g.calf_origin_m, Vector3::new(0.0, 0.0, -0.25));
    assert_relative_eq!(g.foot_centre_m, foot_centre(), epsilon = 1e-15);
}

#[test]
fn inertial_rpy_is_rotated_into_the_link_frame() {
    let body = tiny().link("body").unwrap().clone();
    let (s, c) = 0.5_f64.sin_cos();
    let (a, b, e) = (0.01, 0.03, 0.035);
    let expected = Matrix3::new(
        a * c * c + b * s * s,
        (a - b) * c * s,
        0.0,
        (a - b) * c * s,
        a * s * s + b * c * c,
        0.0,
        0.0,
        0.0,
        e,
    );
    assert_relative_eq!(body.inertia, expected, epsilon = 1e-15);
    assert_eq!(body.com_m, Vector3::new(0.01, 0.0, 0.02));
}

#[test]
fn fk_follows_the_fixture_dimensions_and_differs_from_the_a1() {
    let robot = tiny();
    let a1 = Robot::a1();
    let f = foot_centre();
    for leg in Leg::ALL {
        let sx = if leg.is_front() { 1.0 } else { -1.0 };
        let sy = if leg.is_left() { 1.0 } else { -1.0 };
        let expected = Vector3::new(0.25 * sx + 0.01 + f.x, sy * 0.14, 0.01 - 0.005 - 0.25 + f.z);
        let p = robot.foot_position(leg, &[0.0, 0.0, 0.0]);
        assert_relative_eq!(p, expected, epsilon = 1e-15);
        let q = [0.1, 0.7, -1.5];
        let diff = (robot.foot_position(leg, &q) - a1.foot_position(leg, &q)).norm();
        assert!(diff > 0.05, "{leg:?}: tiny and A1 feet only {diff} m apart");
    }
    // Thigh 0.9 / calf -1.8 no longer puts the foot under the thigh joint (legs 0.25 / ~0.24 m).
    let q = [0.0, 0.9, -1.8];
    let p = robot.foot_position(Leg::FrontLeft, &q);
    let (t, cq) = (0.9_f64, -1.8_f64);
    let knee = Vector3::new(0.26 - 0.25 * t.sin(), 0.14, 0.005 - 0.25 * t.cos());
    let (s, c) = (t + cq).sin_cos();
    let expected = knee + Vector3::new(f.x * c + f.z * s, 0.0, -f.x * s + f.z * c);
    assert_relative_eq!(p, expected, epsilon = 1e-15);
    assert_relative_eq!(
        robot.nominal_standing_height_m(),
        -p.z + 0.025,
        epsilon = 1e-15
    );
}

#[test]
fn jacobian_and_ik_hold_for_the_general_geometry() {
    let robot = tiny();
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let step = 1e-6;
    let (mut worst_jac, mut worst_ik): (f64, f64) = (0.0, 0.0);
    let mut ik_tested = 0;
    for i in 0..4000 {
        let leg = Leg::ALL[i % 4];
        let q = leg.joints().map(|id| {
            let j = robot.joint(id);
            rng.random_range(j.lower_rad..=j.upper_rad)
        });
        let jac = robot.foot_jacobian(leg, &q);
        for k in 0..3 {
            let (mut qp, mut qm) = (q, q);
            qp[k] += step;
            qm[k] -= step;
            let fd = (robot.foot_position(leg, &qp) - robot.foot_position(leg, &qm)) / (2.0 * step);
            worst_jac = worst_jac.max((fd - jac.column(k)).amax());
        }
        let below =
            robot.foot_position(leg, &[0.0, q[1], q[2]]).z - robot.leg_geometry(leg).hip_origin_m.z;
        if below < 0.0 {
            let q_ik = robot.leg_ik(leg, &robot.foot_position(leg, &q)).unwrap();
            for k in 0..3 {
                worst_ik = worst_ik.max((q_ik[k] - q[k]).abs());
            }
            ik_tested += 1;
        }
    }
    assert!(worst_jac < 1e-9, "worst |J - J_fd| = {worst_jac:e}");
    assert!(ik_tested > 1000, "only {ik_tested} IK cases");
    assert!(worst_ik < 1e-9, "worst |q_ik - q| = {worst_ik:e}");
}

#[test]
fn planar_params_follow_the_fixture_and_report_inexactness() {
    let robot = tiny();
    // The toe sphere is off the shank's z axis, so the planar model is only approximate.
    assert!(!robot.planar_is_exact());
    let p = robot.planar_params();
    // body + IMU + 4 hips
    assert_relative_eq!(p.trunk_mass_kg, 3.0 + 0.1 + 4.0 * 0.4, epsilon = 1e-12);
    // COM x: body at 0.01, IMU at -0.05; hips cancel front/rear. z: body 0.02, IMU 0.04, hips 0.01.
    let m = 4.7;
    assert_relative_eq!(
        p.trunk_com_m[0],
        (3.0 * 0.01 + 0.1 * -0.05) / m,
        epsilon = 1e-15
    );
    assert_relative_eq!(
        p.trunk_com_m[1],
        (3.0 * 0.02 + 0.1 * 0.04 + 1.6 * 0.01) / m,
        epsilon = 1e-15
    );
    assert_relative_eq!(p.hip_front_m[0], 0.26, epsilon = 1e-15);
    assert_relative_eq!(p.hip_rear_m[0], -0.24, epsilon = 1e-15);
    assert_relative_eq!(p.hip_front_m[1], 0.005, epsilon = 1e-15);
    assert_relative_eq!(p.thigh_length_m, 0.25, epsilon = 1e-15);
    // thigh joints 0.06 m beside the hip axes; shank and toe in the thigh's plane
    assert_relative_eq!(p.foot_lateral_offset_m, 0.06, epsilon = 1e-15);
    let f = foot_centre();
    assert_relative_eq!(p.calf_length_m, f.x.hypot(f.z), epsilon = 1e-15);
    assert_relative_eq!(p.thigh_mass_kg, 1.6, epsilon = 1e-12);
    assert_relative_eq!(p.calf_mass_kg, 0.4, epsilon = 1e-12);
    assert_eq!(p.joint_torque_limit_nm, 50.0); // 2 x min(25, 30)
    assert_eq!(p.joint_speed_limit_rad_s, 16.0);
    assert_eq!(p.thigh_limits_rad, [-1.5, 3.5]);
    assert_eq!(p.calf_limits_rad, [-2.8, -0.5]);
}

#[test]
fn the_a1_names_do_not_fit_the_tiny_robot() {
    match Robot::from_urdf_str(TINY, &JointNameMap::default()).unwrap_err() {
        a1_model::Error::MissingLink { name } => assert_eq!(name, "trunk"),
        other => panic!("expected MissingLink, got {other:?}"),
    }
}
