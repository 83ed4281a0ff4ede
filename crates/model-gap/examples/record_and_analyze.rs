//! Records a log with hidden effects and runs the workflow: `cargo run --release -p model-gap --example record_and_analyze -- "payload=1.5" 3` (env WIN, SG, EVERY override the window length, smoothing half-width and sampling interval, in s; TRAJ=<file.json> records a jump instead of the sweep, LIMITS=saturate|voltage-and-power sets its controller limits, NOISE scales the sensor noise, SEED the seed, RATE the log rate in Hz, NOCONTACTS=1 drops the contact columns, JUMPS=n concatenates n jumps with seeds SEED, SEED+1, ... and lead-ins 0.2, 0.25, ... s).
#![allow(clippy::print_stdout, clippy::unwrap_used)]
use model_gap::{
    Effects, GapSettings, Protocol, RecordSettings, SensorNoise, analyze, load_jump_reference,
    record, record_jump,
};
fn main() {
    let spec = std::env::args().nth(1).unwrap_or_default();
    let dur: f64 = std::env::args()
        .nth(2)
        .map(|s| s.parse().unwrap())
        .unwrap_or(3.0);
    let e = Effects::parse(&spec).unwrap();
    let mut rs = RecordSettings {
        duration_s: dur,
        ..RecordSettings::default()
    };
    if let Ok(k) = std::env::var("NOISE") {
        rs.noise = SensorNoise::scaled(k.parse().unwrap());
    }
    if let Ok(k) = std::env::var("SEED") {
        rs.seed = k.parse().unwrap();
    }
    if let Ok(r) = std::env::var("RATE") {
        rs.log_rate_hz = r.parse().unwrap();
    }
    if std::env::var("NOCONTACTS").is_ok() {
        rs.log_contacts = false;
    }
    if let Ok(l) = std::env::var("LIMITS") {
        rs.jump.controller.limit_mode = l.parse().unwrap();
    }
    let log = match std::env::var("TRAJ") {
        Ok(path) => {
            rs.protocol = Protocol::Jump;
            let reference = load_jump_reference(path).unwrap();
            let n: u64 = std::env::var("JUMPS").map_or(1, |s| s.parse().unwrap());
            let logs = (0..n)
                .map(|i| {
                    let mut r = rs.clone();
                    r.seed += i;
                    r.jump.lead_in_s += 0.05 * i as f64;
                    record_jump(&r, &reference, &e).unwrap()
                })
                .collect();
            model_gap::log::MeasuredLog::concat(logs)
        }
        Err(_) => record(&rs, &e).unwrap(),
    };
    println!("recorded {:.2} s", log.duration_s());
    let t = std::time::Instant::now();
    let mut gs = GapSettings::default();
    if let Ok(w) = std::env::var("WIN") {
        gs.compare.window_s = w.parse().unwrap();
    }
    if let Ok(w) = std::env::var("SG") {
        gs.compare.smoothing_half_width_s = w.parse().unwrap();
    }
    if let Ok(w) = std::env::var("EVERY") {
        gs.compare.sample_interval_s = w.parse().unwrap();
    }
    gs.compare.threads = 1;
    let a = analyze(&log, &gs).unwrap();
    println!(
        "hidden {spec}: outcome {:?} in {:.1} s ({} evals)",
        a.outcome,
        t.elapsed().as_secs_f64(),
        a.timings.evaluations
    );
    println!(
        "S0 {:.1} noise {:.1} final {:.1} reduction {:.3}",
        a.nominal_held_out_cost,
        a.noise_floor_cost,
        a.final_held_out_cost,
        a.gap_reduction()
    );
    for r in &a.rounds {
        for c in r.candidates.iter().take(4) {
            println!(
                "  {} = {:?} +- {:?} held {:.1} explained {:.3}",
                c.kind, c.fit.values, c.fit.std_errors, c.held_out_cost, c.explained_fraction
            );
        }
    }
    if std::env::var("WINDOWS").is_ok() {
        windows(&a);
    }
    println!(
        "detection {:?}: {} significant windows, excess {:.1} of noise total {:.1} (scale {:.2}, pooled rel var {:.3})",
        a.detection,
        a.localized.significant_windows(),
        a.localized.excess,
        a.localized.noise_total,
        a.localized.scale,
        a.localized.pooled_rel_variance
    );
    let mut ws = a.localized.windows.clone();
    ws.sort_by(|x, y| (y.ratio / y.threshold).total_cmp(&(x.ratio / x.threshold)));
    for w in ws.iter().take(5) {
        println!(
            "  window {} (held {}): cost {:.1} noise {:.1} ratio {:.2} threshold {:.2} dof {:.1}",
            w.window, w.held_out, w.cost, w.noise_mean, w.ratio, w.threshold, w.dof
        );
    }
    for i in &a.identified {
        println!("ID {} = {:.4} ci {:?}", i.kind, i.value, i.ci95);
    }
}

/// Prints the held-out windows' nominal and corrected costs (env WINDOWS=1).
#[allow(dead_code)]
fn windows(a: &model_gap::GapAnalysis) {
    for (n, c) in a.held_out_nominal.iter().zip(&a.held_out_corrected) {
        println!(
            "  window {:3}: nominal {:10.1} corrected {:10.1}",
            n.window,
            n.cost(),
            c.cost()
        );
    }
}
