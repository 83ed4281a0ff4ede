//! The workflow end to end on short simulated recordings (MuJoCo): noise only, one hidden effect,
//! the report and the overlay. The exhaustive per-effect suite is `tests/effects_suite.rs`
//! (ignored by default; see there for the command).
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::print_stdout)]

mod common;

use model_gap::{EffectKind, Effects, Outcome, Overlay};

#[test]
fn noise_only_reports_no_significant_effect() {
    let a = common::run("", 2.5, 3);
    assert_eq!(a.outcome, Outcome::NoSignificantEffect);
    assert!(a.identified.is_empty());
    assert!(a.effects.is_empty());
    let ratio = a.nominal_held_out_cost / a.noise_floor_cost;
    assert!(ratio < 3.0, "gap over noise {ratio}");
}

#[test]
fn hidden_damping_is_named_fitted_and_written_to_a_loadable_overlay_and_report() {
    let a = common::run("joint-damping=0.5", 2.5, 11);
    assert_eq!(a.outcome, Outcome::Identified);
    let e = &a.identified[0];
    assert_eq!(e.kind, EffectKind::JointDamping);
    assert!((e.value - 0.5).abs() <= 0.1, "fitted {}", e.value);
    assert!(a.gap_reduction() >= 0.7, "reduction {}", a.gap_reduction());
    // The corrected model replays the whole log better than the nominal one.
    let (n, c) = (
        a.replay_nominal.clone().unwrap(),
        a.replay_corrected.clone().unwrap(),
    );
    assert!(
        c.rms_joint_error_rad < n.rms_joint_error_rad,
        "{c:?} vs {n:?}"
    );

    let dir = tempfile::tempdir().unwrap();
    let log = model_gap::record(
        &model_gap::RecordSettings {
            duration_s: 2.5,
            seed: 11,
            ..Default::default()
        },
        &Effects::parse("joint-damping=0.5").unwrap(),
    )
    .unwrap();
    let files = model_gap::write_report(
        dir.path(),
        "damping.csv",
        &log,
        &[],
        &a,
        &sim_mujoco::SceneSettings::default(),
    )
    .unwrap();
    let md = std::fs::read_to_string(&files.report).unwrap();
    assert!(md.contains("joint-damping"), "{md}");
    assert!(md.contains("Where the gap lives"));
    for p in &files.plots {
        let bytes = std::fs::read(p).unwrap();
        assert!(
            bytes.len() > 1000 && bytes.starts_with(b"\x89PNG"),
            "{}",
            p.display()
        );
    }
    let overlay = Overlay::load(&files.overlay).unwrap();
    assert_eq!(overlay.effects().unwrap(), a.effects);
    assert_eq!(overlay.scene.joint_damping_nm_s_per_rad, Some(e.value));
    assert_eq!(overlay.robot, "a1");
    let plant = overlay.plant(&a1_model::RobotFolder::a1()).unwrap();
    assert_eq!(plant.effects(), &a.effects);
}

#[test]
fn effect_specs_parse_and_reject_bad_input() {
    let e = Effects::parse("joint-friction=1.0, payload=1.5").unwrap();
    assert_eq!(e.get(EffectKind::JointFriction), Some(1.0));
    assert_eq!(e.get(EffectKind::Payload), Some(1.5));
    assert_eq!(Effects::parse(&e.to_spec()).unwrap(), e);
    for bad in [
        "friction=1",
        "payload",
        "payload=abc",
        "payload=-1",
        "payload=1,payload=2",
    ] {
        assert!(Effects::parse(bad).is_err(), "{bad}");
    }
}

/// The performance must-hold as a test: the whole workflow (read the CSV, compare, fit
/// the full library, second round, replay, report) on 10 s of 1 kHz data finishes in under
/// 2 minutes, and names both hidden effects. Slow and timing-dependent (2 cores): run
/// with `cargo test --release -p model-gap --test workflow -- --ignored --nocapture`
/// (`examples/bench_workflow.rs` prints the stages).
#[test]
#[ignore = "benchmark: run in release with --ignored (see the doc)"]
fn ten_seconds_at_1_khz_with_the_full_library_take_under_two_minutes() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("log.csv");
    let log = model_gap::record(
        &model_gap::RecordSettings {
            duration_s: 10.0,
            ..Default::default()
        },
        &Effects::parse("joint-friction=1.0,payload=1.5").unwrap(),
    )
    .unwrap();
    model_gap::log::write_log(&log, &path).unwrap();
    let t = std::time::Instant::now();
    let loaded = model_gap::log::read_log(&path, &model_gap::log::ReadOptions::default()).unwrap();
    let settings = model_gap::GapSettings::default();
    assert_eq!(settings.library.len(), EffectKind::LIBRARY.len());
    let a = model_gap::analyze(&loaded.log, &settings).unwrap();
    model_gap::write_report(
        &dir.path().join("out"),
        "log.csv",
        &loaded.log,
        &loaded.skipped,
        &a,
        &settings.scene,
    )
    .unwrap();
    let wall = t.elapsed().as_secs_f64();
    println!(
        "10 s at 1 kHz: {wall:.1} s wall (compare {:.1}, fit {:.1}, replay {:.1}), {} evaluations, {:?}",
        a.timings.compare_s,
        a.timings.fit_s,
        a.timings.evaluate_s,
        a.timings.evaluations,
        a.identified
            .iter()
            .map(|e| format!("{}={:.4}", e.kind, e.value))
            .collect::<Vec<_>>()
    );
    assert!(wall < 120.0, "the workflow took {wall:.1} s");
    let named: Vec<EffectKind> = a.identified.iter().map(|e| e.kind).collect();
    assert!(named.contains(&EffectKind::JointFriction), "{named:?}");
    assert!(named.contains(&EffectKind::Payload), "{named:?}");
}

/// The opt-in noise floor that starts the "true" trajectory before each window and rebuilds the
/// start state with the log's own smoother (`compare.noise_floor_lead_s`): it runs, gives the
/// same floor for the same seed and another for another seed, and a negative lead is refused by
/// name. Its agreement with the default scheme is an open question (measured on
/// this sweep, unweighted: lead 2.1e5 against default 7.7e5 once the orientation noise was
/// estimated right; 0.5-2x before), so it is not asserted.
#[test]
fn the_lead_noise_floor_is_deterministic_and_validated() {
    let log = model_gap::record(
        &model_gap::RecordSettings {
            duration_s: 1.5,
            seed: 4,
            ..Default::default()
        },
        &Effects::nominal(),
    )
    .unwrap();
    let scene = sim_mujoco::SceneSettings::default();
    let settings = model_gap::compare::CompareSettings {
        noise_floor_lead_s: 0.03,
        ..Default::default()
    };
    let prep = model_gap::compare::Prepared::new(&log, &settings).unwrap();
    let plant = prep.plant(&scene, &Effects::nominal()).unwrap();
    let a = prep.noise_floor_cost(&plant, 9).unwrap();
    let b = prep.noise_floor_cost(&plant, 9).unwrap();
    let c = prep.noise_floor_cost(&plant, 10).unwrap();
    assert!(a.is_finite() && a > 0.0, "{a}");
    assert_eq!(a.to_bits(), b.to_bits());
    assert_ne!(a, c);
    let bad = model_gap::compare::CompareSettings {
        noise_floor_lead_s: -0.01,
        ..Default::default()
    };
    let err = model_gap::compare::Prepared::new(&log, &bad)
        .unwrap_err()
        .to_string();
    assert!(err.contains("noise_floor_lead_s"), "{err}");
}
