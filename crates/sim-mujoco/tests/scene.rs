//! The adapter against a1-model: kinematics, masses, standing, scene edits, bad input, threads.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use a1_model::{JointId, Leg, NUM_JOINTS, Robot};
use nalgebra::{UnitQuaternion, Vector3};
use sim_mujoco::{Block, Error, InitialState, Platform, Scene, SceneSettings, Sim};

/// A small deterministic generator (SplitMix64) so the test needs no RNG crate.
struct Rng(u64);
impl Rng {
    fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }
}

fn a1_scene() -> Scene {
    Scene::a1(&SceneSettings::default()).unwrap()
}

fn pd(robot_home: &[f64; NUM_JOINTS], q: &[f64; NUM_JOINTS], qd: &[f64; NUM_JOINTS]) -> [f64; 12] {
    std::array::from_fn(|i| 300.0 * (robot_home[i] - q[i]) - 3.0 * qd[i])
}

#[test]
fn foot_positions_and_jacobians_equal_mujoco_on_1000_random_configurations() {
    let scene = a1_scene();
    let robot = scene.robot().clone();
    let mut sim = scene.sim().unwrap();
    let mut rng = Rng(7);
    let mut worst_pos = 0.0_f64;
    let mut worst_jac = 0.0_f64;
    for _ in 0..1000 {
        let q: [f64; NUM_JOINTS] = std::array::from_fn(|i| {
            let j = robot.joint(JointId::from_index(i).unwrap());
            rng.uniform(j.lower_rad, j.upper_rad)
        });
        let pos = Vector3::new(
            rng.uniform(-1.0, 1.0),
            rng.uniform(-1.0, 1.0),
            rng.uniform(0.5, 2.0),
        );
        let rot = UnitQuaternion::from_euler_angles(
            rng.uniform(-3.0, 3.0),
            rng.uniform(-1.5, 1.5),
            rng.uniform(-3.0, 3.0),
        );
        sim.reset(&InitialState {
            base_pos_world: pos,
            base_quat: rot,
            ..InitialState::at_rest(0.0, q)
        })
        .unwrap();
        let state = sim.state();
        for leg in Leg::ALL {
            let ql: [f64; 3] = std::array::from_fn(|k| q[3 * leg.index() + k]);
            let p_model = pos + rot * robot.foot_position(leg, &ql);
            worst_pos = worst_pos.max((p_model - state.foot_pos_world[leg.index()]).amax());

            let (jacp, r_world) = sim.foot_jacobian_world(leg);
            let nv = sim.nv();
            let j_model = robot.foot_jacobian(leg, &ql);
            for k in 0..3 {
                let id = JointId {
                    leg,
                    kind: a1_model::JointKind::ALL[k],
                };
                let dof = scene.joint_dof(id);
                let col_world = Vector3::new(jacp[dof], jacp[nv + dof], jacp[2 * nv + dof]);
                let col_body = r_world.transpose() * col_world;
                worst_jac = worst_jac.max((col_body - j_model.column(k)).amax());
            }
        }
    }
    assert!(
        worst_pos < 1e-9,
        "worst foot-position difference {worst_pos:e} m"
    );
    assert!(worst_jac < 1e-9, "worst Jacobian difference {worst_jac:e}");
}

/// For both robot folders (the A1, 12.453 kg; the Go1, 5.204 + 4 x (0.591 + 0.92 + 0.131 +
/// 0.06) = 12.012 kg), MuJoCo's body masses are the URDF's.
#[test]
fn masses_in_mujoco_equal_the_urdf() {
    let root = concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets");
    for (dir, total_kg) in [("a1", 12.453), ("go1", 12.012)] {
        let folder = a1_model::RobotFolder::load(format!("{root}/{dir}")).unwrap();
        let scene =
            Scene::build(folder.robot(), folder.urdf_xml(), &SceneSettings::default()).unwrap();
        let robot = scene.robot();
        assert_eq!(robot.name(), dir);
        for link in robot.links() {
            let m = scene
                .body_mass_kg(&link.name)
                .unwrap_or_else(|| panic!("{dir}: no body {}", link.name));
            assert!(
                (m - link.mass_kg).abs() < 1e-12,
                "{dir} {}: MuJoCo {m} vs URDF {}",
                link.name,
                link.mass_kg
            );
        }
        assert!((scene.total_mass_kg() - robot.total_mass_kg()).abs() < 1e-9);
        assert!(
            (scene.total_mass_kg() - total_kg).abs() < 1e-9,
            "{dir}: {}",
            scene.total_mass_kg()
        );
    }
}

#[test]
fn trunk_mass_scale_changes_the_model() {
    let s = SceneSettings {
        trunk_mass_scale: 1.05,
        ..SceneSettings::default()
    };
    let scene = Scene::a1(&s).unwrap();
    let trunk = scene.robot().trunk_link().to_owned();
    let nominal = a1_scene().body_mass_kg(&trunk).unwrap();
    assert!((scene.body_mass_kg(&trunk).unwrap() - 1.05 * nominal).abs() < 1e-12);
}

#[test]
fn a_payload_adds_its_mass_at_its_place() {
    let s = SceneSettings {
        payload: Some(sim_mujoco::Payload {
            mass_kg: 1.5,
            pos_trunk_m: [0.1, 0.0, 0.05],
        }),
        ..SceneSettings::default()
    };
    let scene = Scene::a1(&s).unwrap();
    assert!((scene.total_mass_kg() - (12.453 + 1.5)).abs() < 1e-9);
    assert!((scene.body_mass_kg(sim_mujoco::PAYLOAD_BODY).unwrap() - 1.5).abs() < 1e-12);
    // The payload rides with the trunk: 10 cm ahead of the trunk origin in the world.
    let mut sim = scene.sim().unwrap();
    sim.reset(&InitialState::at_rest(0.5, scene.robot().home_pose()))
        .unwrap();
    let id = scene
        .model()
        .name_to_id(mujoco_rs::mujoco_c::_mjtObjBase::mjOBJ_BODY, "payload")
        .unwrap();
    let p = sim.data().xpos()[id];
    assert!(
        (p[0] - 0.1).abs() < 1e-12 && (p[2] - 0.55).abs() < 1e-12,
        "{p:?}"
    );
}

fn stand(sim: &mut Sim, home: &[f64; 12], seconds: f64) -> Vec<sim_mujoco::RobotState> {
    let mut out = Vec::new();
    let mut state = sim.state();
    for _ in 0..(seconds * 1000.0) as usize {
        sim.step(&pd(home, &state.q, &state.qdot)).unwrap();
        sim.read_state(&mut state);
        out.push(state.clone());
    }
    out
}

#[test]
fn the_a1_stands_for_5_s_at_its_nominal_height_without_drift() {
    let scene = a1_scene();
    let robot = scene.robot();
    let home = robot.home_pose();
    let nominal = robot.nominal_standing_height_m();
    let mut sim = scene.sim().unwrap();
    sim.reset(&InitialState::at_rest(nominal, home)).unwrap();
    let traj = stand(&mut sim, &home, 5.0);
    let last = traj.last().unwrap();
    assert!(
        (last.base_pos_world.z - nominal).abs() < 0.01,
        "height {} vs {nominal}",
        last.base_pos_world.z
    );
    // No drift over the last 4 s: the base moves less than 1 mm in any direction.
    let at1 = &traj[999];
    let drift = (last.base_pos_world - at1.base_pos_world).amax();
    assert!(drift < 1e-3, "drift {drift} m");
    assert!(
        last.foot_contact.iter().all(|&c| c),
        "{:?}",
        last.foot_contact
    );
    // The feet carry the weight: total vertical force = m g within 1 %.
    let fz: f64 = last.foot_force_world.iter().map(|f| f.z).sum();
    let mg = scene.total_mass_kg() * 9.81;
    assert!(
        (fz - mg).abs() < 0.01 * mg,
        "sum of foot forces {fz} N vs m g {mg} N"
    );
}

#[test]
fn blocks_and_platform_appear_where_asked() {
    let robot = Robot::a1();
    let home = robot.home_pose();
    let nominal = robot.nominal_standing_height_m();
    let r = robot.foot_radius_m();
    // Where the FR foot is when standing at the origin.
    let fr = robot.foot_position(Leg::FrontRight, &[home[0], home[1], home[2]]);
    let h_block = 0.05;
    let platform = Platform::new(1.0, 0.2);
    let settings = SceneSettings {
        blocks: vec![Block::new([fr.x, fr.y], h_block)],
        platform: Some(platform.clone()),
        ..SceneSettings::default()
    };
    let scene = Scene::a1(&settings).unwrap();
    // MuJoCo's contacts are soft: a loaded foot sinks a few millimetres into what it stands on.
    let tol = 4e-3;

    // Robot at the origin, dropped from 6 cm higher: the FR foot rests on the block.
    let mut sim = scene.sim().unwrap();
    sim.reset(&InitialState::at_rest(nominal + h_block + 0.01, home))
        .unwrap();
    let traj = stand(&mut sim, &home, 1.5);
    let s = traj.last().unwrap();
    assert!(s.foot_contact[Leg::FrontRight.index()]);
    let z_fr = s.foot_pos_world[Leg::FrontRight.index()].z;
    assert!(
        (z_fr - (h_block + r)).abs() < tol,
        "FR foot centre at {z_fr}"
    );
    // With stiff legs the robot rests on three feet: the FR foot on the block and two of the
    // others on the floor; no foot is below the floor.
    let on_floor = [Leg::FrontLeft, Leg::RearRight, Leg::RearLeft]
        .iter()
        .filter(|leg| {
            let z = s.foot_pos_world[leg.index()].z;
            assert!(z > r - tol, "{leg:?} foot centre at {z}, below the floor");
            (z - r).abs() < tol
        })
        .count();
    assert!(
        on_floor >= 2,
        "{on_floor} feet on the floor: {:?}",
        s.foot_pos_world
    );

    // Robot over the platform: every foot rests at the platform's height.
    let mut sim = scene.sim().unwrap();
    let mut init = InitialState::at_rest(nominal + platform.height_m + 0.01, home);
    init.base_pos_world.x = platform.near_edge_x_m + 0.5;
    sim.reset(&init).unwrap();
    let s = stand(&mut sim, &home, 1.5).pop().unwrap();
    for leg in Leg::ALL {
        let z = s.foot_pos_world[leg.index()].z;
        assert!(s.foot_contact[leg.index()]);
        assert!(
            (z - (platform.height_m + r)).abs() < tol,
            "{leg:?} foot centre at {z}"
        );
    }
}

#[test]
fn bad_input_gives_clear_errors() {
    let scene = a1_scene();
    let robot = scene.robot().clone();
    let mut sim = scene.sim().unwrap();
    sim.reset(&InitialState::at_rest(0.27, robot.home_pose()))
        .unwrap();

    let mut tau = [0.0; 12];
    tau[4] = f64::NAN;
    match sim.step(&tau) {
        Err(Error::NonFiniteTorque { joint, .. }) => assert_eq!(joint.index(), 4),
        other => panic!("expected NonFiniteTorque, got {other:?}"),
    }
    match sim.accelerations(&tau) {
        Err(Error::NonFiniteTorque { joint, .. }) => assert_eq!(joint.index(), 4),
        other => panic!("expected NonFiniteTorque, got {other:?}"),
    }
    for (bad, field) in [
        (
            SceneSettings {
                impratio: 0.0,
                ..SceneSettings::default()
            },
            "impratio",
        ),
        (
            SceneSettings {
                noslip_iterations: 5000,
                ..SceneSettings::default()
            },
            "noslip_iterations",
        ),
    ] {
        match Scene::a1(&bad) {
            Err(Error::InvalidSetting { field: f, .. }) => assert_eq!(f, field),
            other => panic!("expected InvalidSetting {field}, got {:?}", other.err()),
        }
    }
    let mut init = InitialState::at_rest(0.27, robot.home_pose());
    init.q[0] = f64::INFINITY;
    assert!(matches!(
        sim.reset(&init),
        Err(Error::NonFiniteState { field: "q" })
    ));

    let bad = SceneSettings {
        timestep_s: 0.0,
        ..SceneSettings::default()
    };
    assert!(matches!(
        Scene::a1(&bad),
        Err(Error::InvalidSetting {
            field: "timestep_s",
            ..
        })
    ));
    let bad = SceneSettings {
        blocks: vec![Block::new([0.0, 0.0], -0.1)],
        ..SceneSettings::default()
    };
    assert!(matches!(
        Scene::a1(&bad),
        Err(Error::InvalidSetting {
            field: "blocks",
            ..
        })
    ));

    // A URDF text that lacks a joint the robot description names.
    let renamed = a1_model::A1_URDF.replace("\"FL_calf_joint\"", "\"FL_knee\"");
    let err = Scene::build(&robot, &renamed, &SceneSettings::default()).unwrap_err();
    assert!(
        matches!(&err, Error::MissingElement { kind: "joint", name } if name == "FL_calf_joint"),
        "{err}"
    );
    // Malformed XML.
    let err = Scene::build(&robot, "<robot name='x'><link", &SceneSettings::default()).unwrap_err();
    assert!(matches!(err, Error::Model { stage: "parse", .. }), "{err}");
}

#[test]
fn an_exploding_simulation_is_an_error_value() {
    let scene = a1_scene();
    let robot = scene.robot();
    let mut sim = scene.sim().unwrap();
    let mut init = InitialState::at_rest(0.5, robot.home_pose());
    init.qdot = [5.0e3; 12];
    sim.reset(&init).unwrap();
    let err = sim.step(&[0.0; 12]).unwrap_err();
    assert!(matches!(err, Error::Unstable { .. }), "{err}");
}

fn rollout(scene: &Scene, seed: u64) -> Vec<f64> {
    let robot = scene.robot();
    let home = robot.home_pose();
    let mut sim = scene.sim().unwrap();
    sim.reset(&InitialState::at_rest(
        robot.nominal_standing_height_m() + 0.02,
        home,
    ))
    .unwrap();
    let mut rng = Rng(seed);
    let mut state = sim.state();
    for _ in 0..500 {
        let mut tau = pd(&home, &state.q, &state.qdot);
        for t in &mut tau {
            *t += rng.uniform(-5.0, 5.0);
        }
        sim.step(&tau).unwrap();
        sim.read_state(&mut state);
    }
    let mut out = state.q.to_vec();
    out.extend(state.base_pos_world.iter());
    out.extend(state.base_lin_vel_world.iter());
    out
}

#[test]
fn two_threads_give_the_same_results_as_one_after_the_other() {
    let scene = a1_scene();
    let seq: Vec<Vec<f64>> = (0..2).map(|s| rollout(&scene, s)).collect();
    let par: Vec<Vec<f64>> = std::thread::scope(|sc| {
        let hs: Vec<_> = (0..2)
            .map(|s| {
                let scene = &scene;
                sc.spawn(move || rollout(scene, s))
            })
            .collect();
        hs.into_iter().map(|h| h.join().unwrap()).collect()
    });
    for (a, b) in seq.iter().zip(&par) {
        let same = a.iter().zip(b).all(|(x, y)| x.to_bits() == y.to_bits());
        assert!(same, "thread result differs from sequential");
    }
    // Different seeds give different rollouts (the comparison above is not vacuous).
    assert_ne!(seq[0], seq[1]);
}
