#![allow(clippy::unwrap_used, missing_docs)]
//! proptest properties (1)-(6) of the issue, over 12 motors with A1 constants.

use motor_limits::{LimitMode, MotorModel, MotorParams};
use proptest::prelude::*;

const P_BAT: f64 = 1290.0;
const V_BAT: f64 = 21.5;
const T_MAX: f64 = 33.5;

fn a1() -> MotorModel {
    MotorModel::new(MotorParams::a1()).unwrap()
}

/// Torques well beyond the limits, with exact zeros and exact limit values mixed in.
fn torque() -> impl Strategy<Value = f64> {
    prop_oneof![
        6 => -120.0..120.0f64,
        1 => Just(0.0),
        1 => Just(T_MAX),
        1 => Just(-T_MAX),
    ]
}

/// Speeds up to twice the no-load speed (20.2 rad/s), so over-speed motors appear too.
fn speed() -> impl Strategy<Value = f64> {
    // The no-load speed and its f64 neighbours: the edge of the proof's precondition.
    let w0 = a1().no_load_speed_rad_s();
    prop_oneof![
        6 => -40.0..40.0f64,
        1 => Just(0.0),
        1 => -20.24..20.24f64,
        1 => prop_oneof![Just(w0), Just(-w0), Just(w0.next_up()), Just(w0.next_down()),
                         Just(-w0.next_up()), Just(-w0.next_down())],
    ]
}

fn any_finite() -> impl Strategy<Value = f64> {
    use proptest::num::f64::{NEGATIVE, NORMAL, POSITIVE, SUBNORMAL, ZERO};
    (NORMAL | SUBNORMAL | ZERO | POSITIVE | NEGATIVE).prop_filter("finite", |x| x.is_finite())
}

fn inputs() -> impl Strategy<Value = ([f64; 12], [f64; 12])> {
    (
        proptest::array::uniform12(torque()),
        proptest::array::uniform12(speed()),
    )
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(4000))]

    /// (1) |V_i| <= V_bat after both stages for each motor with |beta qdot_i| <= V_bat.
    #[test]
    fn p1_voltage_bound_under_precondition((t, w) in inputs()) {
        let m = a1();
        for mode in [LimitMode::Voltage, LimitMode::VoltageAndPower] {
            let (out, r) = m.limited(mode, &t, &w).unwrap();
            for i in 0..12 {
                if (m.beta_v_s_per_rad() * w[i]).abs() <= V_BAT {
                    let v = m.voltage_v(out[i], w[i]);
                    prop_assert!(v.abs() <= V_BAT, "motor {i}: V = {v}, eta = {}", r.eta);
                    prop_assert!(!r.over_speed.contains(i));
                } else {
                    prop_assert!(r.over_speed.contains(i));
                }
            }
        }
    }

    /// (2) total power <= P_bat (1e-9 relative); equal to P_bat when the power stage acted.
    #[test]
    fn p2_power_bound((t, w) in inputs()) {
        let m = a1();
        let (out, r) = m.limited(LimitMode::VoltageAndPower, &t, &w).unwrap();
        let p = m.total_power_w(&out, &w).unwrap();
        prop_assert_eq!(p, r.power_after_w);
        prop_assert!(p <= P_BAT * (1.0 + 1e-9), "P = {}", p);
        if r.power_limited {
            prop_assert!((p - P_BAT).abs() <= 1e-9 * P_BAT, "P = {}", p);
            prop_assert!(r.power_before_scaling_w > P_BAT);
        } else {
            prop_assert!(r.power_before_scaling_w <= P_BAT);
        }
        prop_assert!(out.iter().all(|x| x.abs() <= T_MAX));
    }

    /// (3) torques within every limit come back bit for bit, in every mode.
    #[test]
    fn p3_feasible_torques_unchanged(
        u in proptest::array::uniform12(prop_oneof![3 => 0.0..=1.0f64, 1 => Just(0.0), 1 => Just(1.0)]),
        w in proptest::array::uniform12(-20.24..20.24f64),
    ) {
        let m = a1();
        // Pick each torque inside the envelope at its speed (u = 0 or 1: exactly on a bound).
        let mut t = [0.0; 12];
        for i in 0..12 {
            let (lo, hi) = m.torque_envelope_nm(w[i]).unwrap();
            t[i] = lo + u[i] * (hi - lo);
            if u[i] == 1.0 { t[i] = hi; }
        }
        // Shrink towards zero (stays inside the envelope) until the total power fits.
        while m.total_power_w(&t, &w).unwrap() > P_BAT {
            for x in &mut t { *x *= 0.75; }
        }
        for i in 0..12 {
            prop_assert!(m.voltage_v(t[i], w[i]).abs() <= V_BAT && t[i].abs() <= T_MAX);
        }
        for mode in [LimitMode::Saturate, LimitMode::Voltage, LimitMode::VoltageAndPower] {
            let (out, r) = m.limited(mode, &t, &w).unwrap();
            for i in 0..12 {
                prop_assert_eq!(out[i].to_bits(), t[i].to_bits(), "mode {:?} motor {}", mode, i);
            }
            prop_assert!(r.voltage_limited.is_empty() && r.torque_saturated.is_empty());
            prop_assert!(!r.power_limited && r.eta == 1.0);
        }
    }

    /// (4) eta in (0, 1]; exactly 1 unless the power stage acted.
    #[test]
    fn p4_eta_range((t, w) in inputs()) {
        let m = a1();
        let (_, r) = m.limited(LimitMode::VoltageAndPower, &t, &w).unwrap();
        prop_assert!(r.eta > 0.0 && r.eta <= 1.0);
        prop_assert_eq!(r.eta == 1.0, !r.power_limited || r.eta == 1.0);
        if !r.power_limited { prop_assert_eq!(r.eta, 1.0); }
    }

    /// (5) under the precondition each torque keeps its sign (or becomes 0) and never grows.
    #[test]
    fn p5_sign_and_magnitude((t, w) in inputs()) {
        let m = a1();
        for mode in [LimitMode::Saturate, LimitMode::Voltage, LimitMode::VoltageAndPower] {
            let (out, _) = m.limited(mode, &t, &w).unwrap();
            for i in 0..12 {
                if (m.beta_v_s_per_rad() * w[i]).abs() <= V_BAT {
                    prop_assert!(out[i] == 0.0 || out[i].signum() == t[i].signum(),
                        "{:?} motor {}: {} -> {}", mode, i, t[i], out[i]);
                    prop_assert!(out[i].abs() <= t[i].abs(), "{:?} motor {}: {} -> {}", mode, i, t[i], out[i]);
                }
            }
        }
    }

    /// (6) finite in, finite out (any finite f64, including subnormals, zeros and +-MAX).
    #[test]
    fn p6_finite_in_finite_out(
        t in proptest::array::uniform12(any_finite()),
        w in proptest::array::uniform12(prop_oneof![any_finite(), speed()]),
    ) {
        let m = a1();
        for mode in [LimitMode::Saturate, LimitMode::Voltage, LimitMode::VoltageAndPower] {
            let (out, r) = m.limited(mode, &t, &w).unwrap();
            prop_assert!(out.iter().all(|x| x.is_finite() && x.abs() <= T_MAX));
            prop_assert!(r.eta.is_finite() && r.eta > 0.0 && r.eta <= 1.0);
            for x in [r.power_requested_w, r.power_before_scaling_w, r.power_after_w,
                      r.max_voltage_requested_v, r.max_voltage_after_v] {
                prop_assert!(x.is_finite());
            }
        }
    }
}
