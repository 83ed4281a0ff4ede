//! The planar jump model (jump-trajopt) against MuJoCo's 3-D A1 in flight: the same state and
//! joint torques must give the same accelerations, since the optimizer plans with the first and
//! the env tracks in the second. Joint damping and friction are off in the scene (the planar
//! model has neither), the robot is high above the floor, hips at zero, left = right. It needs
//! both the optimizer and the simulator, which only the composers link (simulator build).
#![cfg(feature = "mujoco")]
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::print_stderr)]

use a1_model::{JointId, Leg, NUM_JOINTS};
use jump_trajopt::{NQ, PlanarModel};
use nalgebra::{SMatrix, SVector, UnitQuaternion, Vector3};
use sim_mujoco::{InitialState, Scene, SceneSettings};

/// Planar forward dynamics in flight: M qdd = S tau - h.
fn planar_qdd(m: &PlanarModel, q: &[f64; NQ], v: &[f64; NQ], tau: &[f64; 4]) -> [f64; NQ] {
    let rb = m.rigid_body_terms(q, v);
    let mass = SMatrix::<f64, NQ, NQ>::from_fn(|i, j| rb.mass[i][j]);
    let rhs =
        SVector::<f64, NQ>::from_fn(|i, _| (if i >= 3 { tau[i - 3] } else { 0.0 }) - rb.bias[i]);
    let qdd = mass.lu().solve(&rhs).expect("mass matrix is invertible");
    std::array::from_fn(|i| qdd[i])
}

/// (planar joint index of thigh, calf) for a leg: front legs 3, 4; rear 5, 6.
fn planar_joints(leg: Leg) -> (usize, usize) {
    if leg.index() < 2 { (3, 4) } else { (5, 6) }
}

#[test]
fn planar_model_matches_mujoco_in_flight() {
    let planar = PlanarModel::a1();
    let settings = SceneSettings {
        joint_damping_nm_s_per_rad: Some(0.0),
        joint_friction_nm: Some(0.0),
        ..SceneSettings::default()
    };
    let scene = Scene::a1(&settings).unwrap();
    let mut sim = scene.sim().unwrap();
    let cases: [([f64; NQ], [f64; NQ], [f64; 4]); 3] = [
        (
            [0.1, 1.5, -0.4, 0.9, -1.8, 1.2, -2.0],
            [0.8, 1.2, -2.0, 3.0, -4.0, -2.0, 5.0],
            [10.0, -20.0, 30.0, 15.0],
        ),
        (
            [0.0, 1.5, 0.3, 1.3, -2.3, 0.7, -1.2],
            [0.0, 0.0, 1.0, -5.0, 6.0, 8.0, -3.0],
            [-12.0, 8.0, -6.0, 40.0],
        ),
        ([0.0, 1.5, 0.0, 0.9, -1.8, 0.9, -1.8], [0.0; NQ], [0.0; 4]),
    ];
    for (q, v, tau) in cases {
        let mut q12 = [0.0; NUM_JOINTS];
        let mut qd12 = [0.0; NUM_JOINTS];
        let mut tau12 = [0.0; NUM_JOINTS];
        for leg in Leg::ALL {
            let (jt, jc) = planar_joints(leg);
            let base = 3 * leg.index();
            q12[base + 1] = q[jt];
            q12[base + 2] = q[jc];
            qd12[base + 1] = v[jt];
            qd12[base + 2] = v[jc];
            tau12[base + 1] = tau[jt - 3] / 2.0;
            tau12[base + 2] = tau[jc - 3] / 2.0;
        }
        sim.reset(&InitialState {
            base_pos_world: Vector3::new(q[0], 0.0, q[1]),
            base_quat: UnitQuaternion::from_euler_angles(0.0, q[2], 0.0),
            base_lin_vel_world: Vector3::new(v[0], 0.0, v[1]),
            base_ang_vel_body: Vector3::new(0.0, v[2], 0.0),
            q: q12,
            qdot: qd12,
        })
        .unwrap();
        // The planar model locks the hips; MuJoCo's hips are free joints, which the sagittal
        // motion accelerates (the legs' lateral offsets). Accelerations are affine in the
        // torques, so find the four hip torques that hold the hips (what the env's stiff hip PD
        // approximates) and compare the rest with them applied.
        let hip = |l: Leg| JointId::new(l, a1_model::JointKind::Hip).index();
        let a0 = sim.accelerations(&tau12).unwrap();
        let mut b = SMatrix::<f64, 4, 4>::zeros();
        for (c, lc) in Leg::ALL.iter().enumerate() {
            let mut t = tau12;
            t[hip(*lc)] += 1.0;
            let a = sim.accelerations(&t).unwrap();
            for (r, lr) in Leg::ALL.iter().enumerate() {
                b[(r, c)] = a.qddot[hip(*lr)] - a0.qddot[hip(*lr)];
            }
        }
        let h0 = SVector::<f64, 4>::from_fn(|r, _| -a0.qddot[hip(Leg::ALL[r])]);
        let hold = b.lu().solve(&h0).expect("hip response is invertible");
        for (r, l) in Leg::ALL.iter().enumerate() {
            tau12[hip(*l)] = hold[r];
        }
        let acc = sim.accelerations(&tau12).unwrap();
        let want = planar_qdd(&planar, &q, &v, &tau);
        let mut got = [0.0; NQ];
        got[0] = acc.base_lin_acc_world.x;
        got[1] = acc.base_lin_acc_world.z;
        got[2] = acc.base_ang_acc_body.y;
        for leg in [Leg::FrontRight, Leg::RearRight] {
            let (jt, jc) = planar_joints(leg);
            got[jt] = acc.qddot[3 * leg.index() + 1];
            got[jc] = acc.qddot[3 * leg.index() + 2];
        }
        let hips: Vec<f64> = Leg::ALL
            .iter()
            .map(|l| acc.qddot[JointId::new(*l, a1_model::JointKind::Hip).index()])
            .collect();
        eprintln!(
            "q {q:?}\n  planar {want:?}\n  mujoco {got:?}\n  hips {hips:?} (held by {:?} N m)",
            hold.as_slice()
        );
        for i in 0..NQ {
            // up to 0.6 % measured (the lumping drops the legs' lateral offsets and products of
            // inertia); a free hip, by contrast, changes the pitch acceleration by 45 %
            let tol = 1e-2 * (1.0 + want[i].abs());
            assert!(
                (got[i] - want[i]).abs() <= tol,
                "coordinate {i}: MuJoCo {} vs planar {} at q {q:?}",
                got[i],
                want[i]
            );
        }
    }
}
