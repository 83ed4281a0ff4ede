//! The Go1 description `assets/go1/go1.urdf`: names, limits, masses, leg geometry, standing
//! height and the planar model, against hand computations from shared/GO1-FACTS.md.
#![allow(clippy::unwrap_used, clippy::expect_used)]
// The URDF's hip limit 1.0472 is the literal number in the file, not pi/3.
#![allow(clippy::approx_constant)]

use a1_model::{JointId, JointKind, JointNameMap, Leg, Robot};
use approx::assert_relative_eq;
use nalgebra::{Matrix3, Vector3};

const GO1_URDF_PATH: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/go1/go1.urdf");

fn go1() -> Robot {
    // The Go1 uses Unitree's names, which are the default map's.
    Robot::from_urdf_file(GO1_URDF_PATH, &JointNameMap::default()).unwrap()
}

fn inertia(ixx: f64, iyy: f64, izz: f64, ixy: f64, ixz: f64, iyz: f64) -> Matrix3<f64> {
    Matrix3::new(
        ixx, ixy, ixz, //
        ixy, iyy, iyz, //
        ixz, iyz, izz,
    )
}

#[test]
fn names_and_joint_limits() {
    let robot = go1();
    assert_eq!(robot.name(), "go1");
    assert_eq!(robot.trunk_link(), "trunk");
    for id in JointId::ALL {
        let j = robot.joint(id);
        assert_eq!(
            j.name,
            format!("{}_{}_joint", id.leg.prefix(), id.kind.name())
        );
        assert_eq!(
            j.child_link,
            format!("{}_{}", id.leg.prefix(), id.kind.name())
        );
        let (lo, hi) = match id.kind {
            JointKind::Hip => (-1.0472, 1.0472),
            JointKind::Thigh => (-0.6632, 2.9671),
            JointKind::Calf => (-2.7227, -0.8378),
        };
        assert_eq!((j.lower_rad, j.upper_rad), (lo, hi), "{}", j.name);
        // One torque and one speed limit on every joint (the knee's spec-sheet 35.55 N m and
        // 20.06 rad/s are not used; see assets/go1/README.md).
        assert_eq!(j.effort_nm, 23.7);
        assert_eq!(j.velocity_rad_s, 30.1);
        assert_eq!(j.damping_nm_s_per_rad, 0.01);
        assert_eq!(j.friction_nm, 0.2);
    }
    for leg in Leg::ALL {
        assert_eq!(robot.foot_link(leg), format!("{}_foot", leg.prefix()));
    }
    // The home pose lies inside every joint's limits.
    let q = robot.home_pose();
    for id in JointId::ALL {
        assert!(robot.joint(id).within_limits(q[id.index()]), "{id:?}");
    }
}

#[test]
fn masses_and_mirrored_inertias() {
    let robot = go1();
    assert_eq!(robot.links().len(), 17);
    // trunk 5.204 + 4 x (hip 0.591 + thigh 0.92 + calf 0.131 + foot 0.06)
    assert_relative_eq!(robot.total_mass_kg(), 12.012, epsilon = 1e-9);
    let sum: f64 = robot.links().iter().map(|l| l.mass_kg).sum();
    assert_eq!(robot.total_mass_kg(), sum);

    let trunk = robot.link("trunk").unwrap();
    assert_eq!(trunk.mass_kg, 5.204);
    assert_eq!(trunk.com_m, Vector3::new(0.0223, 0.002, -0.0005));
    let t = inertia(0.016835, 0.065607, 0.074272, 0.000464, 0.000237, 3.67e-5);
    assert_relative_eq!(trunk.inertia, t, epsilon = 1e-15);

    // Hip: FR as given; mirroring y (left) flips COM y, ixy and iyz; mirroring x (rear) flips
    // COM x, ixy and ixz.
    let (ixx, iyy, izz) = (0.000374, 0.000636, 0.000458);
    let (ixy, ixz, iyz) = (-3.68e-5, -9.9e-7, 1.2e-6);
    for leg in Leg::ALL {
        let sx = if leg.is_front() { 1.0 } else { -1.0 };
        let sy = if leg.is_left() { -1.0 } else { 1.0 };
        let hip = robot.link(&format!("{}_hip", leg.prefix())).unwrap();
        assert_eq!(hip.mass_kg, 0.591);
        assert_eq!(hip.com_m, Vector3::new(sx * -0.00541, sy * 0.00074, 6e-6));
        let expected = inertia(ixx, iyy, izz, sx * sy * ixy, sx * ixz, sy * iyz);
        assert_relative_eq!(hip.inertia, expected, epsilon = 1e-15);

        // Thigh: right as given, left mirrored in y.
        let thigh = robot.link(&format!("{}_thigh", leg.prefix())).unwrap();
        assert_eq!(thigh.mass_kg, 0.92);
        assert_eq!(
            thigh.com_m,
            Vector3::new(-0.003468, sy * 0.018947, -0.032736)
        );
        let expected = inertia(
            0.005852,
            0.005596,
            0.001072,
            sy * -1.8e-6,
            0.000328,
            sy * -2.14e-5,
        );
        assert_relative_eq!(thigh.inertia, expected, epsilon = 1e-15);

        // Calf: the same on every leg (GO1-FACTS gives one, unmirrored).
        let calf = robot.link(&format!("{}_calf", leg.prefix())).unwrap();
        assert_eq!(calf.mass_kg, 0.131);
        assert_eq!(calf.com_m, Vector3::new(0.006286, 0.001307, -0.122269));
        let expected = inertia(0.002939, 0.002956, 3.03e-5, 1.4e-6, -0.000105, -2.44e-5);
        assert_relative_eq!(calf.inertia, expected, epsilon = 1e-15);

        // Foot: a solid 0.06 kg sphere of radius 0.02, 2/5 m r^2 = 9.6e-6 kg m^2.
        let foot = robot.link(robot.foot_link(leg)).unwrap();
        assert_eq!(foot.mass_kg, 0.06);
        assert_eq!(foot.com_m, Vector3::zeros());
        assert_relative_eq!(
            foot.inertia,
            Matrix3::from_diagonal_element(0.4 * 0.06 * 0.02 * 0.02),
            epsilon = 1e-15
        );
    }
    assert_eq!(robot.foot_radius_m(), 0.02);
}

#[test]
fn leg_geometry_from_the_urdf() {
    let robot = go1();
    for leg in Leg::ALL {
        let g = robot.leg_geometry(leg);
        let sx = if leg.is_front() { 1.0 } else { -1.0 };
        let sy = if leg.is_left() { 1.0 } else { -1.0 };
        assert_eq!(g.hip_origin_m, Vector3::new(sx * 0.1881, sy * 0.04675, 0.0));
        assert_eq!(g.thigh_origin_m, Vector3::new(0.0, sy * 0.08, 0.0));
        assert_eq!(g.calf_origin_m, Vector3::new(0.0, 0.0, -0.213));
        assert_eq!(g.foot_centre_m, Vector3::new(0.0, 0.0, -0.213));
    }
}

#[test]
fn home_pose_and_standing_height() {
    let robot = go1();
    let q = robot.home_pose();
    for leg in Leg::ALL {
        assert_eq!(leg.of(&q), [0.0, 0.9, -1.8]);
        // Equal segments, thigh at 0.9 and calf at -1.8: the foot is straight below the thigh
        // joint, 2 x 0.213 cos 0.9 down.
        let p = robot.foot_position(leg, &leg.of(&q));
        let g = robot.leg_geometry(leg);
        assert_relative_eq!(p.x, g.hip_origin_m.x, epsilon = 1e-15);
        assert_relative_eq!(p.y, g.hip_origin_m.y + g.thigh_origin_m.y, epsilon = 1e-15);
        assert_relative_eq!(p.z, -0.426 * 0.9_f64.cos(), epsilon = 1e-15);
    }
    // 0.426 cos 0.9 + 0.02 = 0.284806 m
    let h = robot.nominal_standing_height_m();
    assert_relative_eq!(h, 0.426 * 0.9_f64.cos() + 0.02, epsilon = 1e-9);
    assert_relative_eq!(h, 0.284806, epsilon = 1e-6);
    // GO1-FACTS: Unitree's examples stand the trunk about 0.27-0.30 m high.
    assert!((0.27..0.30).contains(&h));
}

#[test]
fn planar_model_is_exact_for_the_go1() {
    let robot = go1();
    // True, as for the A1. The Go1's off-diagonal inertias, its hips' COM y offsets and its
    // thigh COM y offset (+-0.018947) do not break it: the planar derivation drops y and uses
    // only each link's Iyy, and every condition it checks holds, since both segments point
    // straight down at zero angles, left and right thigh joints coincide in x-z (the mirror
    // flips only y), the four legs have the same 0.213 m segments, and the front and rear
    // thigh and calf bodies are equal (the thighs are mirrored only in y, the calves not at
    // all; the rear hips' mirrored x goes to the trunk body, which is not compared).
    assert!(robot.planar_is_exact());
    let p = robot.planar_params();
    assert_relative_eq!(p.thigh_length_m, 0.213, epsilon = 1e-15);
    assert_relative_eq!(p.calf_length_m, 0.213, epsilon = 1e-15);
    assert_relative_eq!(p.hip_front_m[0], 0.1881, epsilon = 1e-15);
    assert_relative_eq!(p.hip_rear_m[0], -0.1881, epsilon = 1e-15);
    assert_relative_eq!(p.foot_lateral_offset_m, 0.08, epsilon = 1e-15);
    // Trunk + 4 hips; two thighs; two calves + two feet.
    assert_relative_eq!(p.trunk_mass_kg, 5.204 + 4.0 * 0.591, epsilon = 1e-12);
    assert_relative_eq!(p.thigh_mass_kg, 2.0 * 0.92, epsilon = 1e-12);
    assert_relative_eq!(p.calf_mass_kg, 2.0 * (0.131 + 0.06), epsilon = 1e-12);
    assert_relative_eq!(p.thigh_com_m[0], -0.003468, epsilon = 1e-15);
    assert_relative_eq!(p.thigh_com_m[1], -0.032736, epsilon = 1e-15);
    assert_relative_eq!(p.thigh_inertia_kg_m2, 2.0 * 0.005596, epsilon = 1e-15);
    assert_eq!(p.joint_torque_limit_nm, 2.0 * 23.7);
    assert_eq!(p.joint_speed_limit_rad_s, 30.1);
    assert_eq!(p.thigh_limits_rad, [-0.6632, 2.9671]);
    assert_eq!(p.calf_limits_rad, [-2.7227, -0.8378]);
    let total = p.trunk_mass_kg + 2.0 * (p.thigh_mass_kg + p.calf_mass_kg);
    assert_relative_eq!(total, robot.total_mass_kg(), epsilon = 1e-12);
}
