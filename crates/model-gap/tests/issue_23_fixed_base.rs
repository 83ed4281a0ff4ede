//! Issue 23, point 4: a robot hung on a stand. `record` with `fixed_base` writes `# base=fixed`;
//! the reader keeps it, and `analyze` compares and replays such a log with the trunk held
//! fixed. Read as a free-floating robot, the same log shows a large false gap.
//! `cargo test -p model-gap --test issue_23_fixed_base`.
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::print_stdout,
    clippy::panic
)]

use model_gap::log::{BaseMount, MeasuredLog, ReadOptions, parse_log, read_log, write_log};
use model_gap::{
    EffectKind, Effects, Error, GapAnalysis, GapSettings, Outcome, RecordSettings, analyze, record,
};

fn stand_sweep(spec: &str, seed: u64) -> MeasuredLog {
    let s = RecordSettings {
        duration_s: 2.5,
        seed,
        fixed_base: true,
        ..RecordSettings::default()
    };
    record(&s, &Effects::parse(spec).unwrap()).unwrap()
}

fn ratio(a: &GapAnalysis) -> f64 {
    a.nominal_held_out_cost / a.noise_floor_cost
}

/// Measured: base z 0.60003 m over the first 0.1 s and 0.60006 m over the last; fixed: no
/// significant effect, 0.54x the noise floor; read as floating: unexplained residual,
/// 10005x the floor.
#[test]
fn a_fixed_base_log_round_trips_and_a_null_log_names_nothing() {
    let log = stand_sweep("", 31);
    // Through the file: the metadata line is written and read back.
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("stand.csv");
    write_log(&log, &path).unwrap();
    let text = std::fs::read_to_string(&path).unwrap();
    assert!(text.lines().any(|l| l == "# base=fixed"), "no base line");
    let read = read_log(&path, &ReadOptions::default()).unwrap().log;
    assert_eq!(read.base_mount().unwrap(), BaseMount::Fixed);
    // The trunk stayed where it was hung (0.6 m), feet in the air.
    let z: Vec<f64> = read.samples.iter().map(|s| s.base_pos_m[2]).collect();
    let mean = |v: &[f64]| v.iter().sum::<f64>() / v.len() as f64;
    println!(
        "base z: first 0.1 s {:.5} m, last 0.1 s {:.5} m",
        mean(&z[..100]),
        mean(&z[z.len() - 100..])
    );
    assert!((mean(&z) - 0.6).abs() < 5e-4, "{}", mean(&z));
    assert!((mean(&z[..100]) - mean(&z[z.len() - 100..])).abs() < 5e-4);
    assert!(
        read.samples
            .iter()
            .all(|s| s.foot_contact == Some([false; 4]))
    );

    let a = analyze(&read, &GapSettings::default()).unwrap();
    println!(
        "fixed: {:?}, gap {:.2}x the noise floor",
        a.outcome,
        ratio(&a)
    );
    assert_eq!(a.log_summary.base, BaseMount::Fixed);
    assert_eq!(a.outcome, Outcome::NoSignificantEffect);
    assert!(ratio(&a) < 3.0, "{}", ratio(&a));

    // The same log without the line is a free-floating robot: it falls, a false "real gap".
    let mut floating = read.clone();
    floating.meta.remove("base");
    let f = analyze(&floating, &GapSettings::default()).unwrap();
    println!(
        "read as floating: {:?}, gap {:.1}x the noise floor",
        f.outcome,
        ratio(&f)
    );
    assert_eq!(f.log_summary.base, BaseMount::Floating);
    assert_ne!(f.outcome, Outcome::NoSignificantEffect);
    assert!(ratio(&f) > 10.0, "{}", ratio(&f));
}

/// Measured: joint damping 0.5011 (CI 0.5003-0.5019), held-out gap removed 100 %.
#[test]
fn joint_damping_on_a_stand_is_named_and_fitted() {
    let log = stand_sweep("joint-damping=0.5", 32);
    let a = analyze(&log, &GapSettings::default()).unwrap();
    println!(
        "{:?}: {:?}, gap {:.1}x the noise floor, reduction {:.1} %",
        a.outcome,
        a.identified
            .iter()
            .map(|e| (e.kind, e.value, e.ci95))
            .collect::<Vec<_>>(),
        ratio(&a),
        100.0 * a.gap_reduction()
    );
    assert_eq!(a.outcome, Outcome::Identified);
    let e = &a.identified[0];
    assert_eq!(e.kind, EffectKind::JointDamping);
    assert!((e.value - 0.5).abs() / 0.5 < 0.2, "{}", e.value);
    assert!(a.gap_reduction() >= 0.7, "{}", a.gap_reduction());
    // The report says which windows identified it.
    println!("identifying windows: {:?}", e.windows);
    assert!(!e.windows.is_empty());
    assert!(e.windows.iter().all(|w| w.gain_over_floor > 0.0));
    let dir = tempfile::tempdir().unwrap();
    let files = model_gap::write_report(
        dir.path(),
        "stand.csv",
        &log,
        &[],
        &a,
        &GapSettings::default().scene,
    )
    .unwrap();
    let report = std::fs::read_to_string(files.report).unwrap();
    assert!(report.contains("Which windows identified each effect"));
    assert!(report.contains("- joint-damping: t = "), "{report}");
}

#[test]
fn an_unknown_base_value_and_mixed_joins_are_errors() {
    let good = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../tests/fixtures/logs/good.csv"
    ))
    .unwrap();
    let mut lines: Vec<&str> = good.lines().collect();
    lines.insert(1, "# base=hanging");
    let err = parse_log(&lines.join("\n"), &ReadOptions::default()).unwrap_err();
    match err {
        Error::BadMetadata {
            line, key, value, ..
        } => {
            assert_eq!((line, key.as_str(), value.as_str()), (2, "base", "hanging"));
        }
        other => panic!("expected BadMetadata, got {other}"),
    }
    lines[1] = "# base=fixed";
    let fixed = parse_log(&lines.join("\n"), &ReadOptions::default())
        .unwrap()
        .log;
    assert_eq!(fixed.base_mount().unwrap(), BaseMount::Fixed);
    let floating = parse_log(&good, &ReadOptions::default()).unwrap().log;
    assert_eq!(floating.base_mount().unwrap(), BaseMount::Floating);
    let both = MeasuredLog::concat(vec![fixed.clone(), fixed.clone()]);
    assert_eq!(both.base_mount().unwrap(), BaseMount::Fixed);
    let mixed = MeasuredLog::concat(vec![fixed, floating]);
    assert!(matches!(mixed.base_mount(), Err(Error::BadMetadata { .. })));
}
