#![allow(clippy::unwrap_used, clippy::needless_range_loop, missing_docs)]
//! Closed-loop checks on a **toy plant** (not MuJoCo): a fixed-base A1 with each joint a
//! decoupled inertia, no gravity, no contact. They check signs and tracking of the controller
//! in a loop; the MuJoCo tests of the issue live in the crates that own the simulator.

use a1_model::{Leg, Robot};
use jump_control::{
    ControllerSettings, FootOffsets, JointOffsetMap, JointState, Phase, ReferenceSample,
    TrackingController,
};
use nalgebra::Vector3;

const DT: f64 = 1e-3;
/// Joint inertia (kg m^2), about a rotor's reflected inertia plus a light link.
const INERTIA: f64 = 0.03;

/// Reference for a foot target trajectory: q_d by IK, qdot_d by a central difference of IK.
fn reference_for(
    robot: &Robot,
    targets: impl Fn(f64) -> [Vector3<f64>; 4],
    t: f64,
) -> ReferenceSample {
    let ik = |t: f64| {
        let p = targets(t);
        let mut q = [0.0; 12];
        for leg in Leg::ALL {
            let ql = robot.leg_ik(leg, &p[leg.index()]).unwrap();
            q[3 * leg.index()..3 * leg.index() + 3].copy_from_slice(&ql);
        }
        q
    };
    let (q, qp, qm) = (ik(t), ik(t + 1e-5), ik(t - 1e-5));
    let qdot: [f64; 12] = std::array::from_fn(|i| (qp[i] - qm[i]) / 2e-5);
    ReferenceSample::from_joints(robot, q, qdot, [0.0; 12])
}

fn step(state: &mut JointState, tau: &[f64; 12]) {
    for i in 0..12 {
        state.qdot_rad_s[i] += DT * tau[i] / INERTIA;
        state.q_rad[i] += DT * state.qdot_rad_s[i];
    }
}

#[test]
fn a_foot_follows_a_moving_reference_on_the_toy_plant() {
    let robot = Robot::a1();
    let home = robot.foot_positions(&robot.home_pose());
    // FR foot: 3 cm circle-ish motion at 1 Hz; the other feet hold.
    let targets = |t: f64| {
        let mut p = home;
        let w = 2.0 * std::f64::consts::PI;
        p[0] += Vector3::new(0.03 * (w * t).sin(), 0.0, 0.03 * (w * t).cos() - 0.03);
        p
    };
    for settings in [
        ControllerSettings::high_gains(),
        ControllerSettings::low_gains(),
    ] {
        let ctrl = TrackingController::new(robot.clone(), settings).unwrap();
        let mut state = JointState {
            q_rad: robot.home_pose(),
            qdot_rad_s: [0.0; 12],
        };
        let (mut sq_err, mut n, mut max_err) = (0.0, 0, 0.0f64);
        for k in 0..3000 {
            let t = k as f64 * DT;
            let reference = reference_for(&robot, targets, t);
            let out = ctrl
                .compute(&reference, &state, None, Phase::Contact)
                .unwrap();
            step(&mut state, &out.torque_nm);
            if t >= 1.0 {
                let p = robot.foot_position(Leg::FrontRight, &Leg::FrontRight.of(&state.q_rad));
                let e = (p - targets(t + DT)[0]).norm();
                sq_err += e * e;
                n += 1;
                max_err = max_err.max(e);
            }
        }
        let rms = (sq_err / n as f64).sqrt();
        println!(
            "kp {}: foot rms {rms:.2e} m, max {max_err:.2e} m",
            settings.joint.kp_nm_per_rad
        );
        // The reference moves the foot by up to 6 cm; the tracking error stays below 0.5 mm rms
        // (measured: 0.10 mm at Kp 300, 0.27 mm at Kp 100).
        assert!(
            rms < 5e-4 && max_err < 1e-3,
            "kp {}: rms {rms}, max {max_err}",
            settings.joint.kp_nm_per_rad
        );
        // The still feet stay put.
        let p = robot.foot_position(Leg::RearLeft, &Leg::RearLeft.of(&state.q_rad));
        assert!((p - home[3]).norm() < 1e-3);
    }
}

/// The foot offsets of the offset tests (m, per leg).
const OFFSETS_M: [[f64; 3]; 4] = [
    [0.02, 0.0, -0.01],
    [0.0, 0.02, 0.01],
    [-0.02, 0.0, 0.02],
    [0.01, -0.01, 0.0],
];

/// Runs the controller with [`OFFSETS_M`] on a held home pose for 2 s in `phase` and returns,
/// per leg, the offset and how far the foot moved from the reference.
fn settle_with_offsets(
    map: JointOffsetMap,
    phase: Phase,
) -> Vec<(Leg, Vector3<f64>, Vector3<f64>)> {
    let robot = Robot::a1();
    let settings = ControllerSettings {
        joint_offset_map: map,
        ..ControllerSettings::high_gains()
    };
    let ctrl = TrackingController::new(robot.clone(), settings).unwrap();
    let reference = ReferenceSample::hold(&robot, robot.home_pose());
    let dp = OFFSETS_M.map(Vector3::from);
    let offsets = FootOffsets { offset_m: dp };
    let mut state = JointState {
        q_rad: robot.home_pose(),
        qdot_rad_s: [0.0; 12],
    };
    for _ in 0..2000 {
        let out = ctrl
            .compute(&reference, &state, Some(&offsets), phase)
            .unwrap();
        step(&mut state, &out.torque_nm);
    }
    Leg::ALL
        .into_iter()
        .map(|leg| {
            let l = leg.index();
            let p = robot.foot_position(leg, &leg.of(&state.q_rad));
            (leg, dp[l], p - reference.foot_pos_trunk_m[l])
        })
        .collect()
}

/// With the damped-inverse joint offsets (a named option) a foot settles at `p_d + dp`.
#[test]
fn contact_offsets_move_the_feet_flight_does_not() {
    for phase in [Phase::Contact, Phase::Flight] {
        for (leg, dp, moved) in settle_with_offsets(JointOffsetMap::DampedInverse, phase) {
            match phase {
                // Settles at p_d + dp, up to the first-order joint-offset residue (~1 mm at 2 cm).
                Phase::Contact => {
                    assert!((moved - dp).norm() < 2e-3, "{leg:?}: {moved:?} vs {dp:?}");
                }
                Phase::Flight => assert!(moved.norm() < 1e-6, "{leg:?}: {moved:?}"),
            }
        }
    }
}

/// With the paper's transpose joint offsets (the default) the joint PD holds the foot against
/// the Cartesian pull: a contact offset moves the foot towards `p_d + dp`, by a small fraction of
/// `dp`; in flight nothing moves.
#[test]
fn the_papers_transpose_offsets_move_contact_feet_a_fraction_of_the_offset() {
    assert_eq!(
        ControllerSettings::high_gains().joint_offset_map,
        JointOffsetMap::Transpose
    );
    for phase in [Phase::Contact, Phase::Flight] {
        for (leg, dp, moved) in settle_with_offsets(JointOffsetMap::Transpose, phase) {
            match phase {
                Phase::Contact => {
                    let along = moved.dot(&dp) / dp.norm();
                    assert!(
                        along > 0.0 && moved.norm() < 0.3 * dp.norm(),
                        "{leg:?}: {moved:?} vs {dp:?}"
                    );
                }
                Phase::Flight => assert!(moved.norm() < 1e-6, "{leg:?}: {moved:?}"),
            }
        }
    }
}
