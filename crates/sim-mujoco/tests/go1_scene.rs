//! The Go1 (`assets/go1/go1.urdf`) in MuJoCo: the scene builds from the same URDF text, its
//! masses are the URDF's, and joint PD holds the stand pose on flat ground.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use a1_model::{JointNameMap, NUM_JOINTS, Robot};
use nalgebra::Vector3;
use sim_mujoco::{InitialState, Scene, SceneSettings};

const GO1_URDF_PATH: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/go1/go1.urdf");

fn go1_scene() -> Scene {
    let urdf_text = std::fs::read_to_string(GO1_URDF_PATH).unwrap();
    let robot = Robot::from_urdf_str(&urdf_text, &JointNameMap::default()).unwrap();
    Scene::build(&robot, &urdf_text, &SceneSettings::default()).unwrap()
}

/// Joint PD towards `target`: Kp 300 N m/rad, Kd 3 N m s/rad.
fn pd(target: &[f64; NUM_JOINTS], q: &[f64; NUM_JOINTS], qd: &[f64; NUM_JOINTS]) -> [f64; 12] {
    std::array::from_fn(|i| 300.0 * (target[i] - q[i]) - 3.0 * qd[i])
}

#[test]
fn masses_in_mujoco_equal_the_urdf() {
    let scene = go1_scene();
    let robot = scene.robot();
    assert_eq!(robot.name(), "go1");
    for link in robot.links() {
        let m = scene
            .body_mass_kg(&link.name)
            .unwrap_or_else(|| panic!("no body {}", link.name));
        assert!(
            (m - link.mass_kg).abs() < 1e-12,
            "{}: MuJoCo {m} vs URDF {}",
            link.name,
            link.mass_kg
        );
    }
    assert!((scene.total_mass_kg() - robot.total_mass_kg()).abs() < 1e-9);
    // trunk 5.204 + 4 x (0.591 + 0.92 + 0.131 + 0.06)
    assert!(
        (scene.total_mass_kg() - 12.012).abs() < 1e-9,
        "{}",
        scene.total_mass_kg()
    );
}

#[test]
fn the_go1_stands_for_1_s_at_its_nominal_height() {
    let scene = go1_scene();
    let robot = scene.robot();
    let home = robot.home_pose();
    let nominal = robot.nominal_standing_height_m();
    assert!((nominal - (0.426 * 0.9_f64.cos() + 0.02)).abs() < 1e-9);
    let mut sim = scene.sim().unwrap();
    sim.reset(&InitialState::at_rest(nominal, home)).unwrap();

    let mut state = sim.state();
    let mut worst_height_m = 0.0_f64;
    let mut worst_tilt_rad = 0.0_f64;
    for _ in 0..1000 {
        sim.step(&pd(&home, &state.q, &state.qdot)).unwrap();
        sim.read_state(&mut state);
        worst_height_m = worst_height_m.max((state.base_pos_world.z - nominal).abs());
        // Angle between the trunk's z axis and the world's.
        let up = state.base_quat * Vector3::z();
        worst_tilt_rad = worst_tilt_rad.max(up.z.clamp(-1.0, 1.0).acos());
    }
    assert!(
        worst_height_m < 0.02,
        "trunk height off nominal {nominal} m by up to {worst_height_m} m"
    );
    assert!(
        worst_tilt_rad < 2.0_f64.to_radians(),
        "trunk tilted by up to {} deg",
        worst_tilt_rad.to_degrees()
    );
    assert!(
        state.foot_contact.iter().all(|&c| c),
        "{:?}",
        state.foot_contact
    );
    // At the end the feet carry the weight: total vertical force = m g within 1 %.
    let fz: f64 = state.foot_force_world.iter().map(|f| f.z).sum();
    let mg = scene.total_mass_kg() * 9.81;
    assert!(
        (fz - mg).abs() < 0.01 * mg,
        "sum of foot forces {fz} N vs m g {mg} N"
    );
}
