//! Prints the A1 torque-speed envelope (voltage bound and torque limit) and what Algorithm 1 does
//! to 12 motors at full torque, for both gear ratios.
//! Run: `cargo run -p motor-limits --example envelope`.
#![allow(clippy::print_stdout)]

use motor_limits::{LimitMode, MotorModel, MotorParams};

fn main() -> Result<(), motor_limits::Error> {
    for (name, params) in [
        ("g_r = 9 (paper)", MotorParams::a1()),
        ("g_r = 8.5 (lab)", MotorParams::a1_lab_gear()),
    ] {
        let m = MotorModel::new(params)?;
        println!(
            "{name}: alpha {:.4} V/Nm, beta {:.4} V s/rad, no-load {:.2} rad/s",
            m.alpha_v_per_nm(),
            m.beta_v_s_per_rad(),
            m.no_load_speed_rad_s()
        );
        println!("  speed_rad_s  min_torque_nm  max_torque_nm");
        for k in 0..=12 {
            let w = 2.0 * k as f64;
            match m.torque_envelope_nm(w) {
                Some((lo, hi)) => println!("  {w:11.1}  {lo:13.2}  {hi:13.2}"),
                None => println!("  {w:11.1}  (empty: above the no-load speed)"),
            }
        }
        for mode in [
            LimitMode::Saturate,
            LimitMode::Voltage,
            LimitMode::VoltageAndPower,
        ] {
            let (tau, r) = m.limited(mode, &[33.5; 12], &[8.0; 12])?;
            println!(
                "  {mode:?}: tau {:.2} N m, eta {:.3}, power {:.0} W -> {:.0} W, max |V| {:.1} V",
                tau[0], r.eta, r.power_requested_w, r.power_after_w, r.max_voltage_after_v
            );
        }
    }
    Ok(())
}
