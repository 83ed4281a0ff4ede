#![allow(clippy::unwrap_used, missing_docs)]
//! Estimates and the optimizer-facing derivatives.

use approx::assert_relative_eq;
use motor_limits::{Error, MotorModel, MotorParams};

fn a1() -> MotorModel {
    MotorModel::new(MotorParams::a1()).unwrap()
}

#[test]
fn derived_constants_match_the_facts_file() {
    let m = a1();
    // alpha = R/(K_tau g_r) = 0.348/(0.118*9), beta = K_v g_r, no-load = V_bat/beta.
    assert_relative_eq!(
        m.alpha_v_per_nm(),
        0.348 / (0.118 * 9.0),
        max_relative = 1e-15
    );
    assert_relative_eq!(m.alpha_v_per_nm(), 0.328, max_relative = 2e-3);
    assert_relative_eq!(m.beta_v_s_per_rad(), 1.062, max_relative = 1e-12);
    assert_relative_eq!(m.no_load_speed_rad_s(), 20.2, max_relative = 3e-3);
    let lab = MotorModel::new(MotorParams::a1_lab_gear()).unwrap();
    assert_eq!(lab.params().gear_ratio, 8.5);
    assert_relative_eq!(lab.alpha_v_per_nm(), 0.347, max_relative = 2e-3);
    assert_relative_eq!(lab.beta_v_s_per_rad(), 1.003, max_relative = 2e-3);
    assert_relative_eq!(lab.no_load_speed_rad_s(), 21.4, max_relative = 3e-3);
}

#[test]
fn winding_loss_at_full_torque() {
    // The facts file's "about 390 W per motor at 33.5 N m" is the g_r = 8.5 figure (388 W);
    // with the paper's g_r = 9 it is 346 W.
    let m = a1();
    // Stalled joint: all power is winding loss I^2 R.
    let p = m.power_w(33.5, 0.0);
    let i = m.current_a(33.5);
    assert_relative_eq!(i, 33.5 / (0.118 * 9.0), max_relative = 1e-15);
    assert_relative_eq!(p, i * i * 0.348, max_relative = 1e-14);
    assert!((345.0..348.0).contains(&p), "{p}");
    let lab = MotorModel::new(MotorParams::a1_lab_gear()).unwrap();
    let p = lab.power_w(33.5, 0.0);
    assert!((385.0..392.0).contains(&p), "{p}");
    // Four such motors already exceed P_bat = 1290 W.
    assert!(4.0 * m.power_w(33.5, 0.0) > 1290.0);
}

#[test]
fn power_is_voltage_times_current() {
    let m = a1();
    for &(t, w) in &[
        (10.0, 5.0),
        (-20.0, 3.0),
        (33.5, -18.0),
        (0.0, 20.0),
        (-7.0, -7.0),
    ] {
        let vi = m.voltage_v(t, w) * m.current_a(t);
        assert_relative_eq!(m.power_w(t, w), vi, max_relative = 1e-13, epsilon = 1e-12);
    }
    // K_v = K_tau: the mechanical part is exactly tau * qdot.
    let mech = m.power_w(10.0, 5.0) - m.power_w(10.0, 0.0);
    assert_relative_eq!(mech, 50.0, max_relative = 1e-13);
}

#[test]
fn full_torque_only_below_about_10_rad_s() {
    let m = a1();
    // Envelope upper bound reaches 33.5 N m up to (V_bat - 33.5 alpha)/beta ~ 9.9 rad/s.
    let w_knee = (21.5 - 33.5 * m.alpha_v_per_nm()) / m.beta_v_s_per_rad();
    assert!((9.5..10.5).contains(&w_knee), "{w_knee}");
    assert_eq!(m.torque_envelope_nm(w_knee - 0.01).unwrap().1, 33.5);
    assert!(m.torque_envelope_nm(w_knee + 0.01).unwrap().1 < 33.5);
    // Full negative torque is still possible there (braking).
    assert_eq!(m.torque_envelope_nm(w_knee + 0.01).unwrap().0, -33.5);
    // Empty only well above the no-load speed.
    let w_empty = (21.5 + 33.5 * m.alpha_v_per_nm()) / m.beta_v_s_per_rad();
    assert!(m.torque_envelope_nm(w_empty * 0.999).is_some());
    assert!(m.torque_envelope_nm(w_empty * 1.001).is_none());
}

#[test]
fn voltage_bounds_are_exact_in_f64() {
    let m = a1();
    for k in -2000..=2000 {
        let w = k as f64 * 0.0101;
        let (lo, hi) = m.voltage_torque_bounds_nm(w);
        if (m.beta_v_s_per_rad() * w).abs() <= 21.5 {
            assert!(
                m.voltage_v(hi, w) <= 21.5 && m.voltage_v(lo, w) >= -21.5,
                "w={w}"
            );
            assert!(lo <= 0.0 && hi >= 0.0);
            // And tight: within a few ulps of the boundary.
            assert_relative_eq!(m.voltage_v(hi, w), 21.5, max_relative = 1e-14);
        }
    }
}

#[test]
fn power_gradient_matches_finite_differences() {
    let m = a1();
    let h = 1e-6;
    for &(t, w) in &[
        (10.0, 5.0),
        (-20.0, 3.0),
        (33.5, -18.0),
        (0.0, 20.0),
        (-1.0, 0.0),
    ] {
        let g = m.power_gradient(t, w);
        let fd_t = (m.power_w(t + h, w) - m.power_w(t - h, w)) / (2.0 * h);
        let fd_w = (m.power_w(t, w + h) - m.power_w(t, w - h)) / (2.0 * h);
        assert_relative_eq!(
            g.d_torque_w_per_nm,
            fd_t,
            max_relative = 1e-7,
            epsilon = 1e-6
        );
        assert_relative_eq!(
            g.d_speed_w_s_per_rad,
            fd_w,
            max_relative = 1e-7,
            epsilon = 1e-6
        );
    }
}

#[test]
fn total_power_gradient_matches_finite_differences() {
    let m = a1();
    let t: Vec<f64> = (0..12).map(|i| 3.0 * i as f64 - 15.0).collect();
    let w: Vec<f64> = (0..12).map(|i| 8.0 - 1.3 * i as f64).collect();
    let (mut dt, mut dw) = (vec![0.0; 12], vec![0.0; 12]);
    let p = m.total_power_gradient(&t, &w, &mut dt, &mut dw).unwrap();
    assert_eq!(p, m.total_power_w(&t, &w).unwrap());
    let h = 1e-6;
    for i in 0..12 {
        let (mut tp, mut tm) = (t.clone(), t.clone());
        tp[i] += h;
        tm[i] -= h;
        let fd =
            (m.total_power_w(&tp, &w).unwrap() - m.total_power_w(&tm, &w).unwrap()) / (2.0 * h);
        assert_relative_eq!(dt[i], fd, max_relative = 1e-6, epsilon = 1e-5);
        let (mut wp, mut wm) = (w.clone(), w.clone());
        wp[i] += h;
        wm[i] -= h;
        let fd =
            (m.total_power_w(&t, &wp).unwrap() - m.total_power_w(&t, &wm).unwrap()) / (2.0 * h);
        assert_relative_eq!(dw[i], fd, max_relative = 1e-6, epsilon = 1e-5);
    }
}

#[test]
fn voltage_constraint_gradient_matches_finite_differences() {
    let c = a1().voltage_constraint();
    let g = c.gradient();
    let (t, w, h) = (12.0, -4.0, 1e-6);
    for (k, row) in g.iter().enumerate() {
        let fd_t = (c.residuals_v(t + h, w)[k] - c.residuals_v(t - h, w)[k]) / (2.0 * h);
        let fd_w = (c.residuals_v(t, w + h)[k] - c.residuals_v(t, w - h)[k]) / (2.0 * h);
        assert_relative_eq!(row[0], fd_t, max_relative = 1e-8);
        assert_relative_eq!(row[1], fd_w, max_relative = 1e-8);
    }
    // Feasible exactly when both residuals are <= 0.
    let r = c.residuals_v(10.0, 10.0);
    assert!(r[0] < 0.0 && r[1] < 0.0);
    let r = c.residuals_v(33.5, 15.0);
    assert!(r[0] > 0.0);
}

#[test]
fn validation_names_the_bad_field() {
    let mut p = MotorParams::a1();
    p.gear_ratio = 0.0;
    assert_eq!(
        MotorModel::new(p).unwrap_err(),
        Error::InvalidParameter {
            name: "gear_ratio",
            value: 0.0
        }
    );
    let mut p = MotorParams::a1();
    p.battery_power_w = -1.0;
    assert!(matches!(
        MotorModel::new(p),
        Err(Error::InvalidParameter {
            name: "battery_power_w",
            ..
        })
    ));
    let mut p = MotorParams::a1();
    p.winding_resistance_ohm = f64::NAN;
    assert!(matches!(
        MotorModel::new(p),
        Err(Error::InvalidParameter {
            name: "winding_resistance_ohm",
            ..
        })
    ));
    let mut p = MotorParams::a1();
    p.torque_limit_nm = f64::INFINITY;
    assert!(MotorModel::new(p).is_err());
}

#[test]
fn length_mismatch_is_an_error() {
    let m = a1();
    assert_eq!(
        m.total_power_w(&[1.0; 12], &[0.0; 11]).unwrap_err(),
        Error::LengthMismatch {
            what: "speed_rad_s",
            expected: 12,
            got: 11
        }
    );
}

#[test]
fn params_parse_from_toml_with_defaults() {
    let p: MotorParams = toml::from_str("gear_ratio = 8.5").unwrap();
    assert_eq!(p, MotorParams::a1_lab_gear());
    assert!(toml::from_str::<MotorParams>("gear = 8.5").is_err());
    let mode: std::collections::BTreeMap<String, motor_limits::LimitMode> =
        toml::from_str("a = \"saturate\"\nb = \"voltage\"\nc = \"voltage-and-power\"").unwrap();
    assert_eq!(mode["a"], motor_limits::LimitMode::Saturate);
    assert_eq!(mode["b"], motor_limits::LimitMode::Voltage);
    assert_eq!(mode["c"], motor_limits::LimitMode::VoltageAndPower);
}
