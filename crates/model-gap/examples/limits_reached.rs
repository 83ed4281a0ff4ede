//! Peak motor voltage and battery power (A1 motor constants, from the logged commanded torques
//! and measured joint speeds) of a recording: which battery limits a protocol can reveal.
//!
//! `cargo run --release -p model-gap --example limits_reached -- [protocol] [trajectory.json] [jumps] [limits]`
//! (protocol `sweep`, `mixed` or `jump`; default `sweep`; for a jump the controller's limits
//! `saturate` or `voltage-and-power`, default `voltage-and-power`). Prints the peak per-motor
//! voltage, the peak total power, and how many 0.1 s windows exceed given voltages and powers.
#![allow(clippy::print_stdout, clippy::unwrap_used, clippy::expect_used)]

use model_gap::{Effects, Protocol, RecordSettings, load_jump_reference, record, record_jump};
use motor_limits::{MotorModel, MotorParams};

fn main() {
    let mut args = std::env::args().skip(1);
    let protocol: Protocol = args
        .next()
        .unwrap_or_else(|| "sweep".into())
        .parse()
        .unwrap();
    let mut rs = RecordSettings {
        protocol,
        ..RecordSettings::default()
    };
    let log = if protocol == Protocol::Jump {
        let traj = args.next().expect("trajectory file");
        rs.jump.jumps = args.next().map_or(1, |s| s.parse().unwrap());
        let limits = args.next().unwrap_or_else(|| "voltage-and-power".into());
        rs.jump.controller.limit_mode = limits.parse().unwrap();
        record_jump(
            &rs,
            &load_jump_reference(traj).unwrap(),
            &Effects::nominal(),
        )
        .unwrap()
    } else {
        rs.duration_s = args.next().map_or(3.0, |s| s.parse().unwrap());
        record(&rs, &Effects::nominal()).unwrap()
    };
    let m = MotorModel::new(MotorParams::a1()).unwrap();
    let mut peak_v = 0.0_f64;
    let mut peak_p = 0.0_f64;
    let win = 100;
    let mut win_v = Vec::new();
    let mut win_p = Vec::new();
    for chunk in log.samples.chunks(win) {
        let (mut v, mut p) = (0.0_f64, 0.0_f64);
        for s in chunk {
            for j in 0..12 {
                v = v.max(m.voltage_v(s.tau_cmd_nm[j], s.qd_rad_s[j]).abs());
            }
            p = p.max(m.total_power_w(&s.tau_cmd_nm, &s.qd_rad_s).unwrap());
        }
        peak_v = peak_v.max(v);
        peak_p = peak_p.max(p);
        win_v.push(v);
        win_p.push(p);
    }
    println!(
        "{} samples ({:.2} s): peak motor voltage {peak_v:.1} V, peak battery power {peak_p:.0} W",
        log.len(),
        log.duration_s()
    );
    for v in [17.0, 19.0, 21.5] {
        let n = win_v.iter().filter(|&&x| x > v).count();
        println!("  0.1 s chunks above {v} V: {n} of {}", win_v.len());
    }
    for p in [900.0, 1000.0, 1100.0, 1290.0] {
        let n = win_p.iter().filter(|&&x| x > p).count();
        println!("  0.1 s chunks above {p} W: {n} of {}", win_p.len());
    }
}
