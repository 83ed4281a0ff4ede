//! Records a log with hidden effects and runs the workflow: `cargo run --release -p model-gap --example record_and_analyze -- "payload=1.5" 3` (env WIN, SG, EVERY override the window length, smoothing and sampling).
#![allow(clippy::print_stdout, clippy::unwrap_used)]
use model_gap::{Effects, GapSettings, RecordSettings, analyze, record};
fn main() {
    let spec = std::env::args().nth(1).unwrap_or_default();
    let dur: f64 = std::env::args()
        .nth(2)
        .map(|s| s.parse().unwrap())
        .unwrap_or(3.0);
    let e = Effects::parse(&spec).unwrap();
    let log = record(
        &RecordSettings {
            duration_s: dur,
            ..RecordSettings::default()
        },
        &e,
    )
    .unwrap();
    let t = std::time::Instant::now();
    let mut gs = GapSettings::default();
    if let Ok(w) = std::env::var("WIN") {
        gs.compare.window_s = w.parse().unwrap();
    }
    if let Ok(w) = std::env::var("SG") {
        gs.compare.smoothing_half_width = w.parse().unwrap();
    }
    if let Ok(w) = std::env::var("EVERY") {
        gs.compare.sample_every = w.parse().unwrap();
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
    for i in &a.identified {
        println!("ID {} = {:.4} ci {:?}", i.kind, i.value, i.ci95);
    }
}
