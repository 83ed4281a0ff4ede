//! Records a log and prints a summary (development aid).
#![allow(clippy::print_stdout, clippy::unwrap_used)]
use model_gap::{Effects, RecordSettings, record};
fn main() {
    let spec = std::env::args().nth(1).unwrap_or_default();
    let e = Effects::parse(&spec).unwrap();
    let t = std::time::Instant::now();
    let proto: model_gap::Protocol = std::env::args()
        .nth(2)
        .unwrap_or("mixed".into())
        .parse()
        .unwrap();
    let log = record(
        &RecordSettings {
            protocol: proto,
            ..RecordSettings::default()
        },
        &e,
    )
    .unwrap();
    println!(
        "{} samples in {:.2} s",
        log.len(),
        t.elapsed().as_secs_f64()
    );
    let (mut vmax, mut pmax) = (0.0_f64, 0.0_f64);
    for s in &log.samples {
        let mut p = 0.0;
        for j in 0..12 {
            let (t, w) = (s.tau_cmd_nm[j].clamp(-33.5, 33.5), s.qd_rad_s[j]);
            vmax = vmax.max((0.328 * t + 1.062 * w).abs());
            p += 0.348 * (t / 1.062).powi(2) + t * w;
        }
        pmax = pmax.max(p);
    }
    println!("peak voltage {vmax:.1} V, peak power {pmax:.0} W");
    for s in log.samples.iter().step_by(250) {
        let maxqd = s.qd_rad_s.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        let maxtau = s.tau_cmd_nm.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        let qz = s.base_quat_wxyz;
        println!(
            "t {:.2} up {:.2} z {:.3} x {:.3} contact {:?} max|qd| {:.1} max|tau| {:.1}",
            s.time_s,
            1.0 - 2.0 * (qz[1] * qz[1] + qz[2] * qz[2]),
            s.base_pos_m[2],
            s.base_pos_m[0],
            s.foot_contact.unwrap(),
            maxqd,
            maxtau
        );
    }
}
