#![allow(clippy::unwrap_used, missing_docs)]
//! Algorithm 1 on hand-worked cases and every documented edge case.

use approx::assert_relative_eq;
use motor_limits::{Error, LimitMode, MAX_MOTORS, MotorModel, MotorParams};

const P_BAT: f64 = 1290.0;
const V_BAT: f64 = 21.5;

fn a1() -> MotorModel {
    MotorModel::new(MotorParams::a1()).unwrap()
}

#[test]
fn saturate_only_clips() {
    let m = a1();
    let (out, r) = m
        .limited(
            LimitMode::Saturate,
            &[50.0, -40.0, 10.0, 33.5],
            &[15.0, 0.0, 0.0, 30.0],
        )
        .unwrap();
    assert_eq!(out, [33.5, -33.5, 10.0, 33.5]);
    assert_eq!(r.torque_saturated.iter().collect::<Vec<_>>(), vec![0, 1]);
    assert!(r.voltage_limited.is_empty());
    assert_eq!(r.over_speed.iter().collect::<Vec<_>>(), vec![3]);
    assert!(!r.power_limited);
    assert_eq!(r.eta, 1.0);
    // Requested power uses the raw torques.
    assert_eq!(
        r.power_requested_w,
        m.total_power_w(&[50.0, -40.0, 10.0, 33.5], &[15.0, 0.0, 0.0, 30.0])
            .unwrap()
    );
}

#[test]
fn voltage_stage_puts_the_torque_on_the_bound() {
    let m = a1();
    let (a, b) = (0.348 / (0.118 * 9.0), 0.118 * 9.0);
    // V = a 33.5 + b 15 = 26.9 V > 21.5 V -> tau = (21.5 - 15 b) / a = 17.0 N m.
    let (out, r) = m
        .limited(LimitMode::Voltage, &[33.5, -20.0], &[15.0, -15.0])
        .unwrap();
    assert_relative_eq!(out[0], (V_BAT - b * 15.0) / a, max_relative = 1e-12);
    assert!((16.9..17.1).contains(&out[0]));
    assert_relative_eq!(out[1], (-V_BAT + b * 15.0) / a, max_relative = 1e-12);
    assert_eq!(r.voltage_limited.count(), 2);
    assert!(r.torque_saturated.is_empty());
    assert_relative_eq!(r.max_voltage_after_v, V_BAT, max_relative = 1e-14);
    assert!(r.max_voltage_requested_v > 26.8);
    // The voltage mode never scales for power.
    let (out, r) = m
        .limited(LimitMode::Voltage, &[30.0; 12], &[0.0; 12])
        .unwrap();
    assert_eq!(out, [30.0; 12]);
    assert!(!r.power_limited && r.power_after_w > 3000.0);
}

#[test]
fn voltage_then_torque_clip_at_high_torque_and_low_speed() {
    let m = a1();
    // At 2 rad/s, the voltage bound is (21.5 - 2.124)/0.328 = 59 N m: the torque limit acts.
    let (out, r) = m.limited(LimitMode::Voltage, &[80.0], &[2.0]).unwrap();
    assert_eq!(out, [33.5]);
    assert!(r.voltage_limited.contains(0) && r.torque_saturated.contains(0));
}

#[test]
fn power_stage_stalled_motors_scale_by_sqrt() {
    let m = a1();
    // Stalled: B = 0, so eta = sqrt(P_bat / A) with A = 12 * R tau^2 / (K_tau g_r)^2.
    let (out, r) = m
        .limited(LimitMode::VoltageAndPower, &[30.0; 12], &[0.0; 12])
        .unwrap();
    let a = 12.0 * 0.348 * 900.0 / (0.118f64 * 9.0).powi(2);
    assert!(a > 3000.0);
    assert!(r.power_limited);
    assert_relative_eq!(r.eta, (P_BAT / a).sqrt(), max_relative = 1e-12);
    assert_relative_eq!(out[0], 30.0 * (P_BAT / a).sqrt(), max_relative = 1e-12);
    assert_relative_eq!(r.power_before_scaling_w, a, max_relative = 1e-12);
    assert_relative_eq!(r.power_after_w, P_BAT, max_relative = 1e-13);
}

#[test]
fn power_after_scaling_equals_p_bat_and_the_misprint_would_not() {
    let m = a1();
    let t = [
        25.0, -20.0, 30.0, 25.0, -20.0, 30.0, 25.0, -20.0, 30.0, 25.0, -20.0, 30.0,
    ];
    let w = [
        8.0, -6.0, 5.0, 8.0, -6.0, 5.0, 8.0, -6.0, 5.0, 8.0, -6.0, 5.0,
    ];
    let (out, r) = m.limited(LimitMode::VoltageAndPower, &t, &w).unwrap();
    assert!(r.power_limited && r.eta < 1.0);
    // Total power, recomputed as sum V_i I_i from the output torques.
    let p: f64 = out
        .iter()
        .zip(&w)
        .map(|(&t, &w)| m.voltage_v(t, w) * m.current_a(t))
        .sum();
    assert_relative_eq!(p, P_BAT, max_relative = 1e-13);
    // The paper's printed B = sum tau qdot / (K_tau K_v) gives another eta and misses P_bat.
    let a: f64 = t
        .iter()
        .map(|&t| 0.348 * t * t / (0.118f64 * 9.0).powi(2))
        .sum();
    let b_misprint: f64 = t
        .iter()
        .zip(&w)
        .map(|(&t, &w)| t * w / (0.118 * 0.118))
        .sum();
    let eta_misprint = ((b_misprint.powi(2) + 4.0 * a * P_BAT).sqrt() - b_misprint) / (2.0 * a);
    let scaled: Vec<f64> = t.iter().map(|t| t * eta_misprint).collect();
    let p_misprint = m.total_power_w(&scaled, &w).unwrap();
    assert!((p_misprint - P_BAT).abs() > 100.0, "{p_misprint}");
}

#[test]
fn all_zero_torques_a_is_zero() {
    let m = a1();
    for mode in [
        LimitMode::Saturate,
        LimitMode::Voltage,
        LimitMode::VoltageAndPower,
    ] {
        let (out, r) = m.limited(mode, &[0.0; 12], &[5.0; 12]).unwrap();
        assert_eq!(out, [0.0; 12]);
        assert_eq!(r.eta, 1.0);
        assert!(!r.power_limited && r.voltage_limited.is_empty());
        assert_eq!(r.power_after_w, 0.0);
        assert_relative_eq!(r.max_voltage_after_v, 5.0 * 1.062, max_relative = 1e-12);
    }
}

#[test]
fn regenerating_motors_negative_b() {
    let m = a1();
    // Motors 0..4 brake (tau qdot < 0), motors 4..12 stall at high torque.
    let mut t = [33.0; 12];
    let mut w = [0.0; 12];
    for i in 0..4 {
        t[i] = -15.0;
        w[i] = 15.0;
    }
    let b: f64 = t.iter().zip(&w).map(|(t, w)| t * w).sum();
    assert!(b < 0.0);
    let (out, r) = m.limited(LimitMode::VoltageAndPower, &t, &w).unwrap();
    assert!(r.power_limited);
    assert!(r.eta > 0.0 && r.eta < 1.0);
    assert_relative_eq!(r.power_after_w, P_BAT, max_relative = 1e-12);
    // The regenerating motors are scaled too (same eta), and keep their sign.
    assert_relative_eq!(out[0], -15.0 * r.eta, max_relative = 1e-12);
    // A regenerating total below P_bat is left alone.
    let (out, r) = m
        .limited(LimitMode::VoltageAndPower, &[-15.0; 12], &[15.0; 12])
        .unwrap();
    assert!(r.power_after_w < 0.0 && !r.power_limited);
    assert_eq!(out, [-15.0; 12]);
}

#[test]
fn above_no_load_speed_documented_behaviour() {
    let m = a1();
    let (a, b) = (m.alpha_v_per_nm(), m.beta_v_s_per_rad());
    // 30 rad/s > 20.2 rad/s: even zero torque needs 31.9 V. The voltage stage brakes:
    // tau = (21.5 - 30 b)/a = -31.6 N m, within the torque limit, sign flipped.
    let (out, r) = m
        .limited(LimitMode::Voltage, &[10.0, 0.0], &[30.0, 30.0])
        .unwrap();
    let brake = (V_BAT - 30.0 * b) / a;
    assert!((-32.0..-31.0).contains(&brake));
    assert_relative_eq!(out[0], brake, max_relative = 1e-12);
    assert_relative_eq!(out[1], brake, max_relative = 1e-12);
    assert_eq!(r.over_speed.count(), 2);
    assert!(m.voltage_v(out[0], 30.0) <= V_BAT);
    // 60 rad/s: the voltage bound (-129 N m) lies beyond the torque limit: the limit wins and the
    // voltage stays above V_bat (reported as over_speed).
    let (out, r) = m
        .limited(LimitMode::VoltageAndPower, &[0.0], &[60.0])
        .unwrap();
    assert_eq!(out, [-33.5]);
    assert!(
        r.over_speed.contains(0) && r.torque_saturated.contains(0) && r.voltage_limited.contains(0)
    );
    assert!(r.max_voltage_after_v > V_BAT);
    assert!(r.power_after_w < 0.0); // braking regenerates
    // Power stage with an over-speed motor still meets P_bat.
    let mut t = [33.5; 12];
    t[0] = 0.0;
    let mut w = [0.0; 12];
    w[0] = 25.0;
    let (_, r) = m.limited(LimitMode::VoltageAndPower, &t, &w).unwrap();
    assert!(r.power_limited && r.over_speed.contains(0));
    assert_relative_eq!(r.power_after_w, P_BAT, max_relative = 1e-12);
}

#[test]
fn non_finite_input_is_an_error_and_leaves_torques_alone() {
    let m = a1();
    let mut t = [1.0, 2.0, 3.0];
    let e = m
        .apply(LimitMode::VoltageAndPower, &mut t, &[0.0, f64::NAN, 0.0])
        .unwrap_err();
    assert!(matches!(
        e,
        Error::NonFinite {
            what: "speed_rad_s",
            index: 1,
            ..
        }
    ));
    let mut t = [100.0, f64::INFINITY, 3.0];
    let e = m.apply(LimitMode::Saturate, &mut t, &[0.0; 3]).unwrap_err();
    assert!(matches!(
        e,
        Error::NonFinite {
            what: "torque_nm",
            index: 1,
            ..
        }
    ));
    assert_eq!(t[0], 100.0);
}

#[test]
fn sizes() {
    let m = a1();
    let mut t = [0.0; 3];
    assert!(matches!(
        m.apply(LimitMode::Voltage, &mut t, &[0.0; 2]),
        Err(Error::LengthMismatch {
            expected: 3,
            got: 2,
            ..
        })
    ));
    let mut big = vec![1.0; MAX_MOTORS + 1];
    let w = vec![0.0; MAX_MOTORS + 1];
    assert!(matches!(
        m.apply(LimitMode::Voltage, &mut big, &w),
        Err(Error::TooManyMotors { .. })
    ));
    let mut none: [f64; 0] = [];
    let r = m.apply(LimitMode::VoltageAndPower, &mut none, &[]).unwrap();
    assert_eq!((r.motors, r.eta, r.power_after_w), (0, 1.0, 0.0));
    // 64 stalled motors at 20 N m: the power stage handles any n.
    let mut t = vec![20.0; MAX_MOTORS];
    let w = vec![0.0; MAX_MOTORS];
    let r = m.apply(LimitMode::VoltageAndPower, &mut t, &w).unwrap();
    assert!(r.power_limited && r.voltage_limited.is_empty());
    assert_relative_eq!(
        m.total_power_w(&t, &w).unwrap(),
        P_BAT,
        max_relative = 1e-12
    );
}

#[test]
fn huge_finite_inputs_stay_finite() {
    let m = a1();
    let cases: [([f64; 4], [f64; 4]); 4] = [
        (
            [f64::MAX, -f64::MAX, 1e300, 0.0],
            [f64::MAX, f64::MAX, -f64::MAX, 1e300],
        ),
        ([1.0; 4], [1e200; 4]),
        ([-1e-300, 1e-300, 5e-324, 0.0], [f64::MAX; 4]),
        ([f64::MAX; 4], [0.0; 4]),
    ];
    for (t, w) in cases {
        for mode in [
            LimitMode::Saturate,
            LimitMode::Voltage,
            LimitMode::VoltageAndPower,
        ] {
            let (out, r) = m.limited(mode, &t, &w).unwrap();
            assert!(
                out.iter().all(|x| x.is_finite() && x.abs() <= 33.5),
                "{out:?}"
            );
            assert!(r.eta > 0.0 && r.eta <= 1.0 && r.eta.is_finite());
            for x in [
                r.power_requested_w,
                r.power_before_scaling_w,
                r.power_after_w,
            ] {
                assert!(x.is_finite());
            }
            assert!(r.max_voltage_requested_v.is_finite() && r.max_voltage_after_v.is_finite());
        }
    }
    // Same-sign huge speeds: the power bound still holds after the scaled solve.
    let (out, r) = m
        .limited(LimitMode::VoltageAndPower, &[1.0; 4], &[1e200; 4])
        .unwrap();
    // Voltage stage turned them into full braking torque, which regenerates: nothing to scale.
    assert_eq!(out, [-33.5; 4]);
    assert!(!r.power_limited);
    let (out, r) = m
        .limited(LimitMode::Saturate, &[1.0; 4], &[1e200; 4])
        .unwrap();
    assert_eq!(out, [1.0; 4]);
    assert!(r.power_after_w > 1e199);
    let mut t = [1.0; 4];
    let r = m.apply(
        LimitMode::VoltageAndPower,
        &mut t,
        &[-1e200, 1e200, 0.0, 0.0],
    );
    assert!(r.is_ok());
}

#[test]
fn limit_mode_names_are_the_config_spelling() {
    for mode in [
        LimitMode::Saturate,
        LimitMode::Voltage,
        LimitMode::VoltageAndPower,
    ] {
        let parsed: LimitMode = toml::Value::String(mode.name().into()).try_into().unwrap();
        assert_eq!(parsed, mode);
    }
}

/// Every mode's name is one string: its serde name, its `Display` and what `FromStr` takes.
#[test]
fn limit_mode_names_round_trip_through_from_str_display_and_serde() {
    #[derive(serde::Serialize, serde::Deserialize, PartialEq, Debug)]
    struct Doc {
        mode: LimitMode,
    }
    for mode in LimitMode::ALL {
        let name = mode.to_string();
        assert_eq!(name, mode.name());
        assert_eq!(name.parse::<LimitMode>().unwrap(), mode);
        let text = toml::to_string(&Doc { mode }).unwrap();
        assert_eq!(text.trim(), format!("mode = \"{name}\""));
        assert_eq!(toml::from_str::<Doc>(&text).unwrap(), Doc { mode });
    }
    let err = "volt".parse::<LimitMode>().unwrap_err();
    assert_eq!(
        err,
        Error::UnknownLimitMode {
            name: "volt".into(),
            known: "saturate, voltage, voltage-and-power".into()
        }
    );
    assert_eq!(
        err.to_string(),
        "unknown limit mode 'volt' (known: saturate, voltage, voltage-and-power)"
    );
}
