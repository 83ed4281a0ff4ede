//! Times the whole `jumpctl gap` workflow on 10 s of 1 kHz data with the full candidate library:
//! read the log, compare, fit every candidate, score, second round, replay, write the report.
//!
//! `cargo run --release -p model-gap --example bench_workflow -- [hidden effects] [seconds] [repeats]`
//! (default: `joint-friction=1.0,payload=1.5`, 10 s, 1 repeat). Prints the time of each stage
//! and the median total.
#![allow(clippy::print_stdout, clippy::unwrap_used)]

use std::time::Instant;

use model_gap::log::{ReadOptions, read_log, write_log};
use model_gap::{Effects, GapSettings, RecordSettings, analyze, record, write_report};

fn main() {
    let mut args = std::env::args().skip(1);
    let spec = args
        .next()
        .unwrap_or_else(|| "joint-friction=1.0,payload=1.5".into());
    let secs: f64 = args.next().map_or(10.0, |s| s.parse().unwrap());
    let repeats: usize = args.next().map_or(1, |s| s.parse().unwrap());
    let dir = std::env::temp_dir().join(format!("model-gap-bench-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("log.csv");
    let t = Instant::now();
    let log = record(
        &RecordSettings {
            duration_s: secs,
            ..RecordSettings::default()
        },
        &Effects::parse(&spec).unwrap(),
    )
    .unwrap();
    write_log(&log, &path).unwrap();
    println!(
        "recorded {} samples ({secs} s, hidden {spec}) in {:.2} s",
        log.len(),
        t.elapsed().as_secs_f64()
    );
    let mut totals = Vec::new();
    for r in 0..repeats {
        let t = Instant::now();
        let loaded = read_log(&path, &ReadOptions::default()).unwrap();
        let read_s = t.elapsed().as_secs_f64();
        let settings = GapSettings::default();
        let a = analyze(&loaded.log, &settings).unwrap();
        let t2 = Instant::now();
        write_report(
            &dir.join("out"),
            "bench",
            &loaded.log,
            &loaded.skipped,
            &a,
            &settings.scene,
        )
        .unwrap();
        let report_s = t2.elapsed().as_secs_f64();
        let total = t.elapsed().as_secs_f64();
        totals.push(total);
        println!(
            "run {r}: total {total:.1} s = read {read_s:.2} + compare {:.1} + fit {:.1} + replay {:.1} + report {report_s:.2} s; {} evaluations; outcome {:?}, identified {:?}",
            a.timings.compare_s,
            a.timings.fit_s,
            a.timings.evaluate_s,
            a.timings.evaluations,
            a.outcome,
            a.identified
                .iter()
                .map(|e| format!("{}={:.4}", e.kind, e.value))
                .collect::<Vec<_>>()
        );
    }
    totals.sort_by(f64::total_cmp);
    println!(
        "median total {:.1} s over {repeats} run(s)",
        totals[totals.len() / 2]
    );
    let _ = std::fs::remove_dir_all(&dir);
}
