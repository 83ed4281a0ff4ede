#![allow(clippy::unwrap_used, clippy::needless_range_loop, missing_docs)]
//! Finite-difference checks of every Jacobian the controller uses.

use a1_model::{Leg, Robot};
use jump_control::{
    ControllerSettings, FootOffsets, JointGains, JointOffsetMap, JointState, Phase,
    ReferenceSample, TrackingController,
};
use motor_limits::LimitMode;
use nalgebra::Vector3;
use proptest::prelude::*;

const H: f64 = 1e-6;

fn leg_angles() -> impl Strategy<Value = [f64; 3]> {
    // Inside the A1's joint ranges, away from the calf's straight-leg singularity.
    (-0.8..0.8f64, -1.0..4.1f64, -2.69..-0.92f64).prop_map(|(a, b, c)| [a, b, c])
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]

    /// d foot_position / dq (a1-model) against central differences, every leg.
    #[test]
    fn foot_jacobian_matches_fd(q in leg_angles()) {
        let robot = Robot::a1();
        for leg in Leg::ALL {
            let j = robot.foot_jacobian(leg, &q);
            for k in 0..3 {
                let (mut qp, mut qm) = (q, q);
                qp[k] += H;
                qm[k] -= H;
                let fd = (robot.foot_position(leg, &qp) - robot.foot_position(leg, &qm)) / (2.0 * H);
                for r in 0..3 {
                    prop_assert!((j[(r, k)] - fd[r]).abs() < 1e-8, "{leg:?} d{r}/dq{k}: {} vs {}", j[(r, k)], fd[r]);
                }
            }
        }
    }

    /// The controller's foot velocity J(q) qdot is the time derivative of FK along qdot, and its
    /// Cartesian term is minus the gradient of the spring energy 0.5 Kp_c |p_d - p(q)|^2; its
    /// offset term J^T Kp_c dp is the gradient of Kp_c dp . p(q).
    #[test]
    fn controller_terms_are_gradients(
        q_leg in proptest::array::uniform4(leg_angles()),
        qdot in proptest::array::uniform12(-5.0..5.0f64),
        off in proptest::array::uniform12(-0.05..0.05f64),
    ) {
        let robot = Robot::a1();
        let settings = ControllerSettings {
            joint: JointGains { kp_nm_per_rad: 0.0, kd_nm_s_per_rad: 0.0 },
            limit_mode: LimitMode::Saturate,
            ..ControllerSettings::high_gains()
        };
        let kp_c = settings.cartesian.kp_n_per_m;
        let ctrl = TrackingController::new(robot.clone(), settings).unwrap();
        let q: [f64; 12] = std::array::from_fn(|i| q_leg[i / 3][i % 3]);
        let reference = ReferenceSample::hold(&robot, robot.home_pose());
        let offsets = FootOffsets::from_action(&off);
        // Foot velocity.
        let moving = ctrl.compute(&reference, &JointState { q_rad: q, qdot_rad_s: qdot }, None, Phase::Contact).unwrap();
        let qp: [f64; 12] = std::array::from_fn(|i| q[i] + H * qdot[i]);
        let qm: [f64; 12] = std::array::from_fn(|i| q[i] - H * qdot[i]);
        for leg in Leg::ALL {
            let l = leg.index();
            let fd = (robot.foot_position(leg, &leg.of(&qp)) - robot.foot_position(leg, &leg.of(&qm))) / (2.0 * H);
            prop_assert!((moving.foot_vel_trunk_m_s[l] - fd).norm() < 1e-7);
        }
        // Gradients, at rest (v = v_d = 0, so the Kd term is zero).
        let still = ctrl.compute(&reference, &JointState { q_rad: q, qdot_rad_s: [0.0; 12] }, Some(&offsets), Phase::Contact).unwrap();
        for leg in Leg::ALL {
            let l = leg.index();
            let energy = |ql: &[f64; 3]| 0.5 * kp_c * (reference.foot_pos_trunk_m[l] - robot.foot_position(leg, ql)).norm_squared();
            let work = |ql: &[f64; 3]| kp_c * offsets.offset_m[l].dot(&robot.foot_position(leg, ql));
            for k in 0..3 {
                let (mut a, mut b) = (leg.of(&q), leg.of(&q));
                a[k] += H;
                b[k] -= H;
                let grad_e = (energy(&a) - energy(&b)) / (2.0 * H);
                let grad_w = (work(&a) - work(&b)) / (2.0 * H);
                let i = 3 * l + k;
                prop_assert!((still.terms.cartesian_nm[i] + grad_e).abs() < 1e-5 * (1.0 + grad_e.abs()));
                prop_assert!((still.terms.rl_cartesian_nm[i] - grad_w).abs() < 1e-5 * (1.0 + grad_w.abs()));
            }
        }
    }
}

/// The damped-inverse joint offset moves the foot by dp to first order at q_d (checked by FK, not
/// by the Jacobian it was built from).
#[test]
fn joint_offset_moves_the_foot_by_the_offset() {
    let robot = Robot::a1();
    let settings = ControllerSettings {
        joint_offset_map: JointOffsetMap::DampedInverse,
        ..ControllerSettings::default()
    };
    let ctrl = TrackingController::new(robot.clone(), settings).unwrap();
    let poses = [robot.home_pose(), {
        // The DRCL jump start pose: thigh 1.2566, calf -2.355.
        let mut q = [0.0; 12];
        for l in 0..4 {
            q[3 * l + 1] = 1.2566;
            q[3 * l + 2] = -2.355;
        }
        q
    }];
    for q_d in poses {
        for leg in Leg::ALL {
            let ql = leg.of(&q_d);
            let jd = robot.foot_jacobian(leg, &ql);
            for dp in [
                Vector3::new(0.01, 0.0, 0.0),
                Vector3::new(0.0, -0.01, 0.0),
                Vector3::new(0.0, 0.0, 0.01),
                Vector3::new(0.005, 0.005, -0.005),
            ] {
                let dq = ctrl.joint_offset(&jd, &dp);
                let moved = robot
                    .foot_position(leg, &[ql[0] + dq[0], ql[1] + dq[1], ql[2] + dq[2]])
                    - robot.foot_position(leg, &ql);
                // Damping (0.02 m/rad) and second-order terms: within 5 % of |dp|.
                assert!(
                    (moved - dp).norm() < 0.05 * dp.norm(),
                    "{leg:?} {dp:?}: moved {moved:?}"
                );
                // Linearity check of the map itself: FD in dp equals the map (it is linear).
                let d2 = ctrl.joint_offset(&jd, &(dp * 2.0));
                assert!((d2 - dq * 2.0).norm() < 1e-12);
            }
        }
    }
}
