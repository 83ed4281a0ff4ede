//! The bundled A1: names, limits, masses and the planar model, against hand computations from
//! shared/A1-FACTS.md.
#![allow(clippy::unwrap_used, clippy::expect_used)]
// The URDF's thigh limit -1.0472 is the literal number in the file, not pi/3.
#![allow(clippy::approx_constant)]

use a1_model::{A1_URDF_PATH, JointId, JointKind, JointNameMap, Leg, Robot};
use approx::assert_relative_eq;
use nalgebra::{Matrix3, Vector3};

#[test]
fn joints_are_in_unitree_order_with_urdf_limits() {
    let robot = Robot::a1();
    assert_eq!(robot.name(), "a1");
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
        assert_eq!(robot.joint_id(&j.name), Some(id));
        let (lo, hi) = match id.kind {
            JointKind::Hip => (-0.802851, 0.802851),
            JointKind::Thigh => (-1.0472, 4.18879),
            JointKind::Calf => (-2.69653, -0.916298),
        };
        assert_eq!((j.lower_rad, j.upper_rad), (lo, hi));
        assert_eq!(j.effort_nm, 33.5);
        assert_eq!(j.velocity_rad_s, 21.0);
        assert_eq!(j.damping_nm_s_per_rad, 0.01);
        assert_eq!(j.friction_nm, 0.2);
    }
    for leg in Leg::ALL {
        assert_eq!(robot.foot_link(leg), format!("{}_foot", leg.prefix()));
    }
    assert_eq!(robot.joint_id("FR_foot_fixed"), None);
}

#[test]
fn file_and_bundled_string_agree() {
    let from_file = Robot::from_urdf_file(A1_URDF_PATH, &JointNameMap::default()).unwrap();
    let bundled = Robot::a1();
    assert_eq!(from_file.links(), bundled.links());
    assert_eq!(from_file.joints(), bundled.joints());
    assert_eq!(from_file.planar_params(), bundled.planar_params());
}

#[test]
fn masses_and_inertias() {
    let robot = Robot::a1();
    // 4.713 + 4 x (0.696 + 1.013 + 0.166 + 0.06)
    assert_relative_eq!(robot.total_mass_kg(), 12.453, epsilon = 1e-12);
    assert_eq!(robot.links().len(), 17);
    let trunk = robot.link("trunk").unwrap();
    assert_eq!(trunk.mass_kg, 4.713);
    assert_eq!(trunk.com_m, Vector3::new(0.0, 0.0041, -0.0005));
    let expected = Matrix3::new(
        0.0158533, -3.66e-5, -6.11e-5, //
        -3.66e-5, 0.0377999, -2.75e-5, //
        -6.11e-5, -2.75e-5, 0.0456542,
    );
    assert_relative_eq!(trunk.inertia, expected, epsilon = 1e-15);
    let rl_hip = robot.link("RL_hip").unwrap();
    assert_eq!(rl_hip.com_m, Vector3::new(0.003311, 0.000635, 3.1e-5));
    let fl_thigh = robot.link("FL_thigh").unwrap();
    assert_eq!(fl_thigh.mass_kg, 1.013);
    assert_relative_eq!(
        fl_thigh.inertia,
        Matrix3::from_diagonal(&Vector3::new(0.005529, 0.005139, 0.001368)),
        epsilon = 1e-15
    );
    assert_eq!(robot.foot_radius_m(), 0.02);
}

#[test]
fn leg_geometry_from_the_urdf() {
    let robot = Robot::a1();
    for leg in Leg::ALL {
        let g = robot.leg_geometry(leg);
        let sx = if leg.is_front() { 1.0 } else { -1.0 };
        let sy = if leg.is_left() { 1.0 } else { -1.0 };
        assert_eq!(g.hip_origin_m, Vector3::new(sx * 0.1805, sy * 0.047, 0.0));
        assert_eq!(g.thigh_origin_m, Vector3::new(0.0, sy * 0.0838, 0.0));
        assert_eq!(g.calf_origin_m, Vector3::new(0.0, 0.0, -0.2));
        assert_eq!(g.foot_centre_m, Vector3::new(0.0, 0.0, -0.2));
    }
}

#[test]
fn home_pose_and_standing_height() {
    let robot = Robot::a1();
    let q = robot.home_pose();
    for leg in Leg::ALL {
        assert_eq!(leg.of(&q), [0.0, 0.9, -1.8]);
        // thigh at 0.9 and calf at -1.8: the foot is straight below the thigh joint.
        let p = robot.foot_position(leg, &leg.of(&q));
        let g = robot.leg_geometry(leg);
        assert_relative_eq!(p.x, g.hip_origin_m.x, epsilon = 1e-15);
        assert_relative_eq!(p.y, g.hip_origin_m.y + g.thigh_origin_m.y, epsilon = 1e-15);
        assert_relative_eq!(p.z, -0.4 * 0.9_f64.cos(), epsilon = 1e-15);
    }
    assert_relative_eq!(
        robot.nominal_standing_height_m(),
        0.4 * 0.9_f64.cos() + 0.02,
        epsilon = 1e-15
    );
    // A1-FACTS: base height about 0.27-0.30 m standing.
    assert!((0.26..0.30).contains(&robot.nominal_standing_height_m()));
}

#[test]
fn planar_params_match_hand_computation() {
    let p = Robot::a1().planar_params();
    assert!(Robot::a1().planar_is_exact());

    // Trunk + 4 hips. Hip COMs in the trunk frame: (+-(0.1805 - 0.003311), .., 3.1e-5).
    let m_trunk = 4.713;
    let m_hip = 0.696;
    let m = m_trunk + 4.0 * m_hip;
    let hip_x = 0.1805 - 0.003311;
    let zc = (m_trunk * -0.0005 + 4.0 * m_hip * 3.1e-5) / m;
    let iyy = 0.0377999
        + m_trunk * (-0.0005 - zc) * (-0.0005 - zc)
        + 4.0 * (0.000807 + m_hip * (hip_x * hip_x + (3.1e-5 - zc) * (3.1e-5 - zc)));
    assert_relative_eq!(p.trunk_mass_kg, 7.497, epsilon = 1e-12);
    assert_relative_eq!(p.trunk_com_m[0], 0.0, epsilon = 1e-15);
    assert_relative_eq!(p.trunk_com_m[1], zc, epsilon = 1e-15);
    assert_relative_eq!(p.trunk_inertia_kg_m2, iyy, epsilon = 1e-14);

    assert_relative_eq!(p.hip_front_m[0], 0.1805, epsilon = 1e-15);
    // thigh joint 0.0838 m beside the hip axis, calf and foot in the thigh's plane
    assert_relative_eq!(p.foot_lateral_offset_m, 0.0838, epsilon = 1e-15);
    assert_relative_eq!(p.hip_front_m[1], 0.0, epsilon = 1e-15);
    assert_relative_eq!(p.hip_rear_m[0], -0.1805, epsilon = 1e-15);
    assert_relative_eq!(p.hip_rear_m[1], 0.0, epsilon = 1e-15);
    assert_relative_eq!(p.thigh_length_m, 0.2, epsilon = 1e-15);
    assert_relative_eq!(p.calf_length_m, 0.2, epsilon = 1e-15);

    // Two thighs, same (x, z) COM, so no parallel-axis term.
    assert_relative_eq!(p.thigh_mass_kg, 2.026, epsilon = 1e-12);
    assert_relative_eq!(p.thigh_com_m[0], -0.003237, epsilon = 1e-15);
    assert_relative_eq!(p.thigh_com_m[1], -0.027326, epsilon = 1e-15);
    assert_relative_eq!(p.thigh_inertia_kg_m2, 2.0 * 0.005139, epsilon = 1e-15);

    // Two calves (0.166 kg, COM (0.006435, -0.107388)) + two feet (0.06 kg at (0, -0.2)).
    let (mc, mf) = (0.166_f64, 0.06_f64);
    let xc = mc * 0.006435 / (mc + mf);
    let zcf = (mc * -0.107388 + mf * -0.2) / (mc + mf);
    let i_calf = 2.0
        * (0.003014
            + mc * ((0.006435 - xc).powi(2) + (-0.107388 - zcf).powi(2))
            + 9.6e-6
            + mf * (xc.powi(2) + (-0.2 - zcf).powi(2)));
    assert_relative_eq!(p.calf_mass_kg, 0.452, epsilon = 1e-12);
    assert_relative_eq!(p.calf_com_m[0], xc, epsilon = 1e-15);
    assert_relative_eq!(p.calf_com_m[1], zcf, epsilon = 1e-15);
    assert_relative_eq!(p.calf_inertia_kg_m2, i_calf, epsilon = 1e-15);

    assert_eq!(p.foot_radius_m, 0.02);
    assert_eq!(p.joint_torque_limit_nm, 67.0);
    assert_eq!(p.joint_speed_limit_rad_s, 21.0);
    assert_eq!(p.thigh_limits_rad, [-1.0472, 4.18879]);
    assert_eq!(p.calf_limits_rad, [-2.69653, -0.916298]);

    // The planar bodies carry the whole robot.
    let total = p.trunk_mass_kg + 2.0 * (p.thigh_mass_kg + p.calf_mass_kg);
    assert_relative_eq!(total, Robot::a1().total_mass_kg(), epsilon = 1e-12);
}

#[test]
fn serde_round_trips() {
    let p = Robot::a1().planar_params();
    let json = serde_json::to_string(&p).unwrap();
    assert_eq!(
        serde_json::from_str::<a1_model::PlanarParams>(&json).unwrap(),
        p
    );
    assert_eq!(
        serde_json::to_string(&Leg::FrontRight).unwrap(),
        "\"front-right\""
    );
    let id: JointId = serde_json::from_str(r#"{"leg":"rear-left","kind":"calf"}"#).unwrap();
    assert_eq!(id.index(), 11);

    // JointNameMap from TOML: missing fields take the A1 defaults, unknown fields are errors.
    let names: JointNameMap = toml::from_str("trunk = \"base\"").unwrap();
    assert_eq!(names.trunk(), "base");
    assert_eq!(names.joint(JointId::ALL[0]), "FR_hip_joint");
    assert!(toml::from_str::<JointNameMap>("trunkk = \"base\"").is_err());
}
