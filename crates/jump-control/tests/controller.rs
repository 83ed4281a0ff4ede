#![allow(clippy::unwrap_used, clippy::needless_range_loop, missing_docs)]
//! The tracking controller's equations, phases, offsets and settings.

use a1_model::{Leg, Robot};
use approx::assert_relative_eq;
use jump_control::{
    ControllerSettings, Error, FootOffsets, GainPreset, JointGains, JointOffsetMap, JointState,
    Phase, ReferenceSample, TrackingController,
};
use motor_limits::{LimitMode, MotorModel};
use nalgebra::Vector3;
use proptest::prelude::*;

fn a1() -> Robot {
    Robot::a1()
}

/// A reference near the home pose with motion and feed-forward torque, and a measured state
/// near it, from 36 numbers in [-1, 1].
fn scenario(robot: &Robot, u: &[f64]) -> (ReferenceSample, JointState) {
    let home = robot.home_pose();
    let q_d: [f64; 12] = std::array::from_fn(|i| home[i] + 0.2 * u[i]);
    let qdot_d: [f64; 12] = std::array::from_fn(|i| 3.0 * u[(i + 5) % 36]);
    let tau_d: [f64; 12] = std::array::from_fn(|i| 10.0 * u[(i + 11) % 36]);
    let reference = ReferenceSample::from_joints(robot, q_d, qdot_d, tau_d);
    let q: [f64; 12] = std::array::from_fn(|i| q_d[i] + 0.05 * u[12 + i]);
    let qdot: [f64; 12] = std::array::from_fn(|i| qdot_d[i] + 2.0 * u[24 + i]);
    (
        reference,
        JointState {
            q_rad: q,
            qdot_rad_s: qdot,
        },
    )
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(300))]

    /// Zero offsets in contact == no offsets == flight with any offsets, exactly (==).
    #[test]
    fn zero_offsets_reproduce_the_plain_controller(
        u in proptest::collection::vec(-1.0..1.0f64, 36),
        off in proptest::array::uniform12(-0.08..0.08f64),
        low in any::<bool>(),
    ) {
        let robot = a1();
        let settings = if low { ControllerSettings::low_gains() } else { ControllerSettings::high_gains() };
        let ctrl = TrackingController::new(robot.clone(), settings).unwrap();
        let (reference, state) = scenario(&robot, &u);
        let plain = ctrl.compute(&reference, &state, None, Phase::Contact).unwrap();
        let zero = ctrl.compute(&reference, &state, Some(&FootOffsets::zero()), Phase::Contact).unwrap();
        let flight = ctrl.compute(&reference, &state, Some(&FootOffsets::from_action(&off)), Phase::Flight).unwrap();
        prop_assert!(zero.offsets_active && !plain.offsets_active && !flight.offsets_active);
        for i in 0..12 {
            prop_assert!(zero.requested_torque_nm[i] == plain.requested_torque_nm[i]);
            prop_assert!(zero.torque_nm[i] == plain.torque_nm[i]);
            prop_assert!(flight.requested_torque_nm[i] == plain.requested_torque_nm[i]);
            prop_assert!(flight.torque_nm[i] == plain.torque_nm[i]);
            prop_assert_eq!(zero.joint_offset_rad[i], 0.0);
            prop_assert_eq!(zero.terms.rl_joint_nm[i], 0.0);
            prop_assert_eq!(zero.terms.rl_cartesian_nm[i], 0.0);
        }
        // And non-zero offsets in contact do change the torque.
        let moved = ctrl.compute(&reference, &state, Some(&FootOffsets::from_action(&off)), Phase::Contact).unwrap();
        let diff: f64 = (0..12).map(|i| (moved.requested_torque_nm[i] - plain.requested_torque_nm[i]).abs()).sum();
        prop_assert!(diff > 0.0 || off.iter().all(|&x| x == 0.0));
    }

    /// The controller against a hand-written transcription of the paper's eqs. 3-5 and 9.
    #[test]
    fn matches_a_direct_transcription_of_the_equations(
        u in proptest::collection::vec(-1.0..1.0f64, 36),
        off in proptest::array::uniform12(-0.05..0.05f64),
    ) {
        let robot = a1();
        let s = ControllerSettings::high_gains();
        let ctrl = TrackingController::new(robot.clone(), s).unwrap();
        let (reference, state) = scenario(&robot, &u);
        let out = ctrl.compute(&reference, &state, Some(&FootOffsets::from_action(&off)), Phase::Contact).unwrap();
        let (kp, kd, kpc, kdc) = (300.0, 3.0, 500.0, 10.0);
        let mut expected = [0.0; 12];
        for leg in Leg::ALL {
            let q = leg.of(&state.q_rad);
            let qd = leg.of(&state.qdot_rad_s);
            let j = robot.foot_jacobian(leg, &q);
            let p = robot.foot_position(leg, &q);
            let v = j * Vector3::from(qd);
            let l = leg.index();
            let dp = Vector3::new(off[3 * l], off[3 * l + 1], off[3 * l + 2]);
            // Offsets shift the targets: p_d + dp and q_d + dq, dq = J(q_d)^T dp (Sec. III-A).
            let jd = robot.foot_jacobian(leg, &leg.of(&reference.q_rad));
            let dq = jd.transpose() * dp;
            let f = kpc * (reference.foot_pos_trunk_m[l] + dp - p) + kdc * (reference.foot_vel_trunk_m_s[l] - v);
            let tc = j.transpose() * f;
            for k in 0..3 {
                let i = 3 * l + k;
                let tff = kp * (reference.q_rad[i] + dq[k] - state.q_rad[i])
                    + kd * (reference.qdot_rad_s[i] - state.qdot_rad_s[i]) + reference.torque_nm[i];
                expected[i] = tc[k] + tff;
            }
        }
        for i in 0..12 {
            prop_assert!((out.requested_torque_nm[i] - expected[i]).abs() <= 1e-9 * (1.0 + expected[i].abs()),
                "joint {}: {} vs {}", i, out.requested_torque_nm[i], expected[i]);
        }
        // The output is the requested torque through the motor limits with the measured speeds.
        let motors = MotorModel::new(s.motor).unwrap();
        let (limited, _) = motors.limited(LimitMode::VoltageAndPower, &out.requested_torque_nm, &state.qdot_rad_s).unwrap();
        prop_assert_eq!(limited, out.torque_nm);
        // The terms add up to the request, in the documented order.
        for i in 0..12 {
            let t = &out.terms;
            prop_assert_eq!(out.requested_torque_nm[i],
                t.cartesian_nm[i] + t.feedforward_nm[i] + t.rl_cartesian_nm[i] + t.rl_joint_nm[i]);
        }
    }
}

#[test]
fn offsets_move_the_equilibrium_to_the_shifted_foot_target() {
    let robot = a1();
    let q_d = robot.home_pose();
    let reference = ReferenceSample::hold(&robot, q_d);
    let dp = [
        Vector3::new(0.03, -0.02, 0.04),
        Vector3::new(-0.05, 0.02, -0.03),
        Vector3::new(0.0, 0.0, 0.05),
        Vector3::new(0.04, 0.04, -0.04),
    ]
    // 2 cm at most: the joint target is first-order IK, so its residue grows like |dp|^2
    // (about 14 % of the no-offset torque at the full 5 cm, 5 % at 2 cm).
    .map(|v| v * 0.4);
    // The measured pose puts every foot exactly at p_d + dp (still, no velocity).
    let mut q = [0.0; 12];
    for leg in Leg::ALL {
        let target = reference.foot_pos_trunk_m[leg.index()] + dp[leg.index()];
        let ql = robot.leg_ik(leg, &target).unwrap();
        q[3 * leg.index()..3 * leg.index() + 3].copy_from_slice(&ql);
    }
    let state = JointState {
        q_rad: q,
        qdot_rad_s: [0.0; 12],
    };
    let offsets = FootOffsets { offset_m: dp };
    let norm = |t: &[f64; 12]| t.iter().map(|x| x * x).sum::<f64>().sqrt();
    for map in [JointOffsetMap::DampedInverse, JointOffsetMap::Transpose] {
        let settings = ControllerSettings {
            joint_offset_map: map,
            ..ControllerSettings::high_gains()
        };
        let ctrl = TrackingController::new(robot.clone(), settings).unwrap();
        let with = ctrl
            .compute(&reference, &state, Some(&offsets), Phase::Contact)
            .unwrap();
        let without = ctrl
            .compute(&reference, &state, None, Phase::Contact)
            .unwrap();
        // The Cartesian part (PD plus offset term) vanishes at the shifted target.
        let cart: [f64; 12] =
            std::array::from_fn(|i| with.terms.cartesian_nm[i] + with.terms.rl_cartesian_nm[i]);
        assert!(norm(&cart) < 1e-9, "{cart:?}");
        let (r_with, r_without) = (
            norm(&with.requested_torque_nm),
            norm(&without.requested_torque_nm),
        );
        assert!(r_without > 40.0, "{r_without}");
        match map {
            // The joint PD's target moved with the foot: only second-order residue remains.
            JointOffsetMap::DampedInverse => {
                assert!(r_with < 0.1 * r_without, "{r_with} vs {r_without}")
            }
            // The literal J^T gives a joint offset ~25x too small: the joint PD still fights.
            _ => assert!(r_with > 0.8 * r_without, "{r_with} vs {r_without}"),
        }
    }
}

#[test]
fn offsets_are_clipped_to_the_bound() {
    let robot = a1();
    let ctrl = TrackingController::new(robot.clone(), ControllerSettings::high_gains()).unwrap();
    let reference = ReferenceSample::hold(&robot, robot.home_pose());
    let state = JointState {
        q_rad: robot.home_pose(),
        qdot_rad_s: [0.0; 12],
    };
    let mut big = [0.01; 12];
    big[0] = 0.2;
    big[7] = -0.3;
    let out = ctrl
        .compute(
            &reference,
            &state,
            Some(&FootOffsets::from_action(&big)),
            Phase::Contact,
        )
        .unwrap();
    assert!(out.offsets_clipped);
    let mut clipped = big;
    clipped[0] = 0.05;
    clipped[7] = -0.05;
    assert_eq!(out.offsets.to_action(), clipped);
    let ref_out = ctrl
        .compute(
            &reference,
            &state,
            Some(&FootOffsets::from_action(&clipped)),
            Phase::Contact,
        )
        .unwrap();
    assert!(!ref_out.offsets_clipped);
    assert_eq!(out.requested_torque_nm, ref_out.requested_torque_nm);
}

#[test]
fn landing_preset_is_joint_pd_only() {
    let robot = a1();
    let ctrl = TrackingController::new(robot.clone(), ControllerSettings::landing()).unwrap();
    let u: Vec<f64> = (0..36).map(|i| ((i * 7) % 13) as f64 / 6.5 - 1.0).collect();
    let (reference, state) = scenario(&robot, &u);
    let out = ctrl
        .compute(&reference, &state, None, Phase::Flight)
        .unwrap();
    for i in 0..12 {
        let expected = 5.0 * (reference.q_rad[i] - state.q_rad[i])
            + 1.0 * (reference.qdot_rad_s[i] - state.qdot_rad_s[i])
            + reference.torque_nm[i];
        assert_eq!(out.terms.cartesian_nm[i], 0.0);
        assert_relative_eq!(
            out.requested_torque_nm[i],
            expected,
            max_relative = 1e-14,
            epsilon = 1e-14
        );
    }
    assert_eq!(ControllerSettings::landing().joint, JointGains::LANDING);
}

#[test]
fn cartesian_pd_restores() {
    // Joint gains off: the Cartesian spring alone does negative work against a displacement.
    let robot = a1();
    let settings = ControllerSettings {
        joint: JointGains {
            kp_nm_per_rad: 0.0,
            kd_nm_s_per_rad: 0.0,
        },
        limit_mode: LimitMode::Saturate,
        ..ControllerSettings::high_gains()
    };
    let ctrl = TrackingController::new(robot.clone(), settings).unwrap();
    let reference = ReferenceSample::hold(&robot, robot.home_pose());
    for k in 0..12 {
        let mut q = robot.home_pose();
        let dq = if k % 2 == 0 { 0.01 } else { -0.01 };
        q[k] += dq;
        let out = ctrl
            .compute(
                &reference,
                &JointState {
                    q_rad: q,
                    qdot_rad_s: [0.0; 12],
                },
                None,
                Phase::Contact,
            )
            .unwrap();
        assert!(
            out.requested_torque_nm[k] * dq < 0.0,
            "joint {k}: {}",
            out.requested_torque_nm[k]
        );
        // Other legs are untouched.
        let leg = k / 3;
        for i in (0..12).filter(|i| i / 3 != leg) {
            assert_eq!(out.requested_torque_nm[i], 0.0);
        }
    }
}

#[test]
fn output_goes_through_the_motor_limits() {
    let robot = a1();
    let reference = ReferenceSample::hold(&robot, robot.home_pose());
    let mut q = robot.home_pose();
    for x in q.iter_mut() {
        *x -= 0.3; // large error: requested torques beyond 33.5 N m and beyond P_bat
    }
    let state = JointState {
        q_rad: q,
        qdot_rad_s: [12.0; 12],
    };
    for mode in [
        LimitMode::Saturate,
        LimitMode::Voltage,
        LimitMode::VoltageAndPower,
    ] {
        let ctrl = TrackingController::new(
            robot.clone(),
            ControllerSettings {
                limit_mode: mode,
                ..Default::default()
            },
        )
        .unwrap();
        let out = ctrl
            .compute(&reference, &state, None, Phase::Contact)
            .unwrap();
        assert!(out.requested_torque_nm.iter().any(|t| t.abs() > 33.5));
        assert!(out.torque_nm.iter().all(|t| t.abs() <= 33.5));
        assert_eq!(out.limits.mode, mode);
        let (expected, _) = ctrl
            .motors()
            .limited(mode, &out.requested_torque_nm, &state.qdot_rad_s)
            .unwrap();
        assert_eq!(out.torque_nm, expected);
        if mode == LimitMode::VoltageAndPower {
            assert!(out.limits.power_after_w <= 1290.0 * (1.0 + 1e-9));
        }
    }
}

#[test]
fn non_finite_inputs_are_errors() {
    let robot = a1();
    let ctrl = TrackingController::new(robot.clone(), ControllerSettings::default()).unwrap();
    let reference = ReferenceSample::hold(&robot, robot.home_pose());
    let mut state = JointState {
        q_rad: robot.home_pose(),
        qdot_rad_s: [0.0; 12],
    };
    state.qdot_rad_s[4] = f64::NAN;
    assert!(matches!(
        ctrl.compute(&reference, &state, None, Phase::Contact),
        Err(Error::NonFinite {
            what: "state.qdot_rad_s",
            index: 4,
            ..
        })
    ));
    state.qdot_rad_s[4] = 0.0;
    let mut off = FootOffsets::zero();
    off.offset_m[2].z = f64::INFINITY;
    assert!(matches!(
        ctrl.compute(&reference, &state, Some(&off), Phase::Flight),
        Err(Error::NonFinite {
            what: "offsets.offset_m",
            index: 8,
            ..
        })
    ));
    let mut bad = reference;
    bad.foot_pos_trunk_m[1].x = f64::NAN;
    assert!(matches!(
        ctrl.compute(&bad, &state, None, Phase::Contact),
        Err(Error::NonFinite {
            what: "reference.foot_pos_trunk_m",
            index: 3,
            ..
        })
    ));
}

#[test]
fn joint_state_from_slices() {
    let q: Vec<f64> = (0..12).map(|i| i as f64).collect();
    let s = JointState::from_slices(&q, &[0.5; 12]).unwrap();
    assert_eq!(s.q_rad[11], 11.0);
    assert_eq!(s.qdot_rad_s, [0.5; 12]);
    assert!(matches!(
        JointState::from_slices(&q[..11], &[0.0; 12]),
        Err(Error::LengthMismatch {
            what: "q_rad",
            expected: 12,
            got: 11
        })
    ));
}

#[test]
fn settings_validate_and_parse() {
    let bad = ControllerSettings {
        joint: JointGains {
            kp_nm_per_rad: -1.0,
            kd_nm_s_per_rad: 3.0,
        },
        ..Default::default()
    };
    assert!(matches!(
        TrackingController::new(a1(), bad),
        Err(Error::InvalidSetting {
            name: "joint.kp_nm_per_rad",
            ..
        })
    ));
    let bad = ControllerSettings {
        joint_offset_damping_m: 0.0,
        ..Default::default()
    };
    assert!(matches!(
        TrackingController::new(a1(), bad),
        Err(Error::InvalidSetting {
            name: "joint_offset_damping_m",
            ..
        })
    ));
    let mut bad = ControllerSettings::default();
    bad.motor.gear_ratio = -9.0;
    assert!(matches!(
        TrackingController::new(a1(), bad),
        Err(Error::MotorLimits(_))
    ));

    let s: ControllerSettings = toml::from_str(
        "limit_mode = \"voltage\"\njoint_offset_map = \"damped-inverse\"\n[joint]\nkp_nm_per_rad = 100.0\nkd_nm_s_per_rad = 2.0\n[motor]\ngear_ratio = 8.5\n",
    ).unwrap();
    assert_eq!(s.joint, JointGains::LOW);
    assert_eq!(s.limit_mode, LimitMode::Voltage);
    assert_eq!(s.joint_offset_map, JointOffsetMap::DampedInverse);
    assert_eq!(s.motor.gear_ratio, 8.5);
    assert_eq!(s.cartesian.kp_n_per_m, 500.0);
    assert_eq!(s.max_offset_m, 0.05);
    assert!(toml::from_str::<ControllerSettings>("kp = 3.0").is_err());
    assert_eq!(
        ControllerSettings::default(),
        ControllerSettings::high_gains()
    );
}

/// Every gain set's name is one string: serde name, `Display` and `FromStr`; each names the
/// gains of the constructor of that name.
#[test]
fn gain_preset_names_round_trip_through_from_str_display_and_serde() {
    #[derive(serde::Serialize, serde::Deserialize, PartialEq, Debug)]
    struct Doc {
        gains: GainPreset,
    }
    for gains in GainPreset::ALL {
        let name = gains.to_string();
        assert_eq!(name, gains.name());
        assert_eq!(name.parse::<GainPreset>().unwrap(), gains);
        let text = toml::to_string(&Doc { gains }).unwrap();
        assert_eq!(text.trim(), format!("gains = \"{name}\""));
        assert_eq!(toml::from_str::<Doc>(&text).unwrap(), Doc { gains });
    }
    assert_eq!(
        GainPreset::High.joint(),
        ControllerSettings::high_gains().joint
    );
    assert_eq!(
        GainPreset::Low.joint(),
        ControllerSettings::low_gains().joint
    );
    let err = "medium".parse::<GainPreset>().unwrap_err();
    assert_eq!(err.to_string(), "unknown gains 'medium' (known: high, low)");
}
