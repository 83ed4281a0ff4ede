//! Leg kinematics: FK against an independent transform chain, the analytic Jacobian against
//! finite differences, IK(FK(q)) = q, IK errors, and the planar-model formula.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use a1_model::{Error, JointKind, Leg, Robot};
use approx::assert_relative_eq;
use nalgebra::{Isometry3, Point3, Translation3, UnitQuaternion, Vector3};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// A configuration of `leg` drawn uniformly inside its joint limits.
fn random_q(robot: &Robot, leg: Leg, rng: &mut ChaCha8Rng) -> [f64; 3] {
    leg.joints().map(|id| {
        let j = robot.joint(id);
        rng.random_range(j.lower_rad..=j.upper_rad)
    })
}

/// FK the slow way: homogeneous transforms with nalgebra, joint axes as unit quaternions.
fn fk_by_transforms(robot: &Robot, leg: Leg, q: &[f64; 3]) -> Vector3<f64> {
    let g = robot.leg_geometry(leg);
    let t =
        |v: Vector3<f64>| Isometry3::from_parts(Translation3::from(v), UnitQuaternion::identity());
    let r = |axis: Vector3<f64>, a: f64| {
        Isometry3::from_parts(
            Translation3::identity(),
            UnitQuaternion::from_axis_angle(&nalgebra::Unit::new_normalize(axis), a),
        )
    };
    let chain = t(g.hip_origin_m)
        * r(Vector3::x(), q[0])
        * t(g.thigh_origin_m)
        * r(Vector3::y(), q[1])
        * t(g.calf_origin_m)
        * r(Vector3::y(), q[2]);
    (chain * Point3::from(g.foot_centre_m)).coords
}

#[test]
fn fk_matches_transform_chain() {
    let robot = Robot::a1();
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    for _ in 0..1000 {
        for leg in Leg::ALL {
            let q = random_q(&robot, leg, &mut rng);
            let p = robot.foot_position(leg, &q);
            assert_relative_eq!(p, fk_by_transforms(&robot, leg, &q), epsilon = 1e-15);
        }
    }
}

#[test]
fn fk_by_hand_at_two_poses() {
    let robot = Robot::a1();
    // Zero pose: legs straight down, 0.4 m below the thigh joints.
    assert_relative_eq!(
        robot.foot_position(Leg::FrontLeft, &[0.0, 0.0, 0.0]),
        Vector3::new(0.1805, 0.047 + 0.0838, -0.4),
        epsilon = 1e-15
    );
    // Hip rolled by 0.3 rad, thigh 0.5, calf -1.2 (rear right).
    let (h, t, c) = (0.3_f64, 0.5_f64, -1.2_f64);
    let x = -0.2 * t.sin() - 0.2 * (t + c).sin();
    let zs = -0.2 * t.cos() - 0.2 * (t + c).cos(); // sagittal z in the hip frame
    let y = -0.0838;
    let expected = Vector3::new(
        -0.1805 + x,
        -0.047 + h.cos() * y - h.sin() * zs,
        h.sin() * y + h.cos() * zs,
    );
    assert_relative_eq!(
        robot.foot_position(Leg::RearRight, &[h, t, c]),
        expected,
        epsilon = 1e-15
    );
}

#[test]
fn jacobian_matches_central_differences_on_1000_configurations() {
    let robot = Robot::a1();
    let mut rng = ChaCha8Rng::seed_from_u64(42);
    let step = 1e-6;
    let mut worst: f64 = 0.0;
    for _ in 0..1000 {
        for leg in Leg::ALL {
            let q = random_q(&robot, leg, &mut rng);
            let (p, jac) = robot.foot_position_and_jacobian(leg, &q);
            assert_eq!(p, robot.foot_position(leg, &q));
            assert_eq!(jac, robot.foot_jacobian(leg, &q));
            for k in 0..3 {
                let (mut qp, mut qm) = (q, q);
                qp[k] += step;
                qm[k] -= step;
                let fd =
                    (robot.foot_position(leg, &qp) - robot.foot_position(leg, &qm)) / (2.0 * step);
                worst = worst.max((fd - jac.column(k)).amax());
            }
        }
    }
    // Truncation error ~ h^2 |p'''| / 6 < 1e-13; rounding ~ 1e-16 / h = 1e-10.
    assert!(worst < 1e-9, "worst |J - J_fd| = {worst:e}");
}

/// The thigh-joint-frame z of the foot with the hip at 0 (negative = foot below the thigh axis).
fn foot_z_in_hip_frame(robot: &Robot, leg: Leg, q: &[f64; 3]) -> f64 {
    let g = robot.leg_geometry(leg);
    robot.foot_position(leg, &[0.0, q[1], q[2]]).z - g.hip_origin_m.z
}

#[test]
fn ik_inverts_fk_on_random_knee_backward_configurations() {
    let robot = Robot::a1();
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let mut tested = 0;
    let mut worst: f64 = 0.0;
    while tested < 2000 {
        let leg = Leg::ALL[tested % 4];
        let q = random_q(&robot, leg, &mut rng);
        // The A1's calf range is all knee-backward; keep the preferred (foot below) hip branch.
        if foot_z_in_hip_frame(&robot, leg, &q) >= 0.0 {
            continue;
        }
        let p = robot.foot_position(leg, &q);
        let q_ik = robot
            .leg_ik(leg, &p)
            .unwrap_or_else(|e| panic!("{q:?}: {e}"));
        for k in 0..3 {
            worst = worst.max((q_ik[k] - q[k]).abs());
        }
        tested += 1;
    }
    assert!(worst < 1e-9, "worst |q_ik - q| = {worst:e}");
}

#[test]
fn ik_finds_the_flipped_hip_branch_when_the_foot_is_above_the_thigh_axis() {
    // Thigh at 3.3 rad: the leg points up and back; IK must return this within-limits solution.
    let robot = Robot::a1();
    let q = [0.2, 3.3, -1.0];
    assert!(foot_z_in_hip_frame(&robot, Leg::FrontLeft, &q) > 0.0);
    let q_ik = robot
        .leg_ik(Leg::FrontLeft, &robot.foot_position(Leg::FrontLeft, &q))
        .unwrap();
    assert_relative_eq!(q_ik[0], q[0], epsilon = 1e-12);
    assert_relative_eq!(q_ik[1], q[1], epsilon = 1e-12);
    assert_relative_eq!(q_ik[2], q[2], epsilon = 1e-12);
}

#[test]
fn ik_of_home_pose_is_home_pose() {
    let robot = Robot::a1();
    let home = robot.home_pose();
    for leg in Leg::ALL {
        let q = robot
            .leg_ik(leg, &robot.foot_position(leg, &leg.of(&home)))
            .unwrap();
        assert_relative_eq!(q[0], 0.0, epsilon = 1e-12);
        assert_relative_eq!(q[1], 0.9, epsilon = 1e-12);
        assert_relative_eq!(q[2], -1.8, epsilon = 1e-12);
    }
}

#[test]
fn ik_errors() {
    let robot = Robot::a1();
    let leg = Leg::FrontRight;
    let hip = robot.leg_geometry(leg).hip_origin_m;
    // Too far: 0.5 m below the hip (leg length 0.4 m).
    let err = robot
        .leg_ik(leg, &(hip + Vector3::new(0.0, -0.0838, -0.5)))
        .unwrap_err();
    assert!(
        matches!(
            err,
            Error::Unreachable {
                leg: Leg::FrontRight,
                ..
            }
        ),
        "{err:?}"
    );
    // Inside the lateral-offset cylinder around the hip axis.
    let err = robot
        .leg_ik(leg, &(hip + Vector3::new(0.0, -0.01, -0.01)))
        .unwrap_err();
    assert!(matches!(err, Error::Unreachable { .. }), "{err:?}");
    // Not finite.
    let err = robot
        .leg_ik(leg, &Vector3::new(f64::NAN, 0.0, -0.3))
        .unwrap_err();
    assert!(matches!(err, Error::Unreachable { .. }), "{err:?}");
    // Reachable, but only with the knee straighter than the calf limit -0.916 rad.
    let target = hip + Vector3::new(0.0, -0.0838, -0.395);
    match robot.leg_ik(leg, &target).unwrap_err() {
        Error::OutsideJointLimits {
            kind,
            angle_rad,
            upper_rad,
            q_leg,
            ..
        } => {
            assert_eq!(kind, JointKind::Calf);
            assert!(angle_rad > upper_rad);
            assert_eq!(angle_rad, q_leg[2]);
            // The solution carried by the error does reach the target.
            assert_relative_eq!(robot.foot_position(leg, &q_leg), target, epsilon = 1e-12);
        }
        other => panic!("expected OutsideJointLimits, got {other:?}"),
    }
}

#[test]
fn planar_formula_matches_3d_fk_with_hip_at_zero() {
    let robot = Robot::a1();
    let p = robot.planar_params();
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    for _ in 0..200 {
        for leg in Leg::ALL {
            let q = random_q(&robot, leg, &mut rng);
            let (t, c) = (q[1], q[2]);
            let hip = if leg.is_front() {
                p.hip_front_m
            } else {
                p.hip_rear_m
            };
            let planar_x = hip[0] - p.thigh_length_m * t.sin() - p.calf_length_m * (t + c).sin();
            let planar_z = hip[1] - p.thigh_length_m * t.cos() - p.calf_length_m * (t + c).cos();
            let foot = robot.foot_position(leg, &[0.0, t, c]);
            assert_relative_eq!(foot.x, planar_x, epsilon = 1e-15);
            assert_relative_eq!(foot.z, planar_z, epsilon = 1e-15);
        }
    }
}
