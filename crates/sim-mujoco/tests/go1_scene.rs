//! The Go1 (`assets/go1`) in MuJoCo: joint PD holds the stand pose on flat ground (its masses
//! are checked with the A1's in `scene.rs`).
#![allow(clippy::unwrap_used, clippy::expect_used)]

use a1_model::NUM_JOINTS;
use nalgebra::Vector3;
use sim_mujoco::{InitialState, Scene, SceneSettings};

const GO1_DIR: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/go1");

fn go1_scene() -> Scene {
    let folder = a1_model::RobotFolder::load(GO1_DIR).unwrap();
    Scene::build(folder.robot(), folder.urdf_xml(), &SceneSettings::default()).unwrap()
}

/// Joint PD towards `target`: Kp 300 N m/rad, Kd 3 N m s/rad.
fn pd(target: &[f64; NUM_JOINTS], q: &[f64; NUM_JOINTS], qd: &[f64; NUM_JOINTS]) -> [f64; 12] {
    std::array::from_fn(|i| 300.0 * (target[i] - q[i]) - 3.0 * qd[i])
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
