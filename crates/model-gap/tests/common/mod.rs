//! Shared helpers of the workflow tests.
#![allow(dead_code, clippy::unwrap_used, clippy::print_stdout)]

use model_gap::{EffectKind, Effects, GapAnalysis, GapSettings, RecordSettings, analyze, record};

/// Records `secs` of the default sweep with the hidden `spec` and seed, and analyses it.
pub(crate) fn run(spec: &str, secs: f64, seed: u64) -> GapAnalysis {
    let effects = Effects::parse(spec).unwrap();
    let log = record(
        &RecordSettings {
            duration_s: secs,
            seed,
            ..RecordSettings::default()
        },
        &effects,
    )
    .unwrap();
    let t = std::time::Instant::now();
    let a = analyze(&log, &GapSettings::default()).unwrap();
    println!(
        "hidden [{spec}]: {:?} in {:.1} s; nominal {:.3e}, noise floor {:.3e}, final {:.3e}, reduction {:.1} %",
        a.outcome,
        t.elapsed().as_secs_f64(),
        a.nominal_held_out_cost,
        a.noise_floor_cost,
        a.final_held_out_cost,
        100.0 * a.gap_reduction()
    );
    for r in &a.rounds {
        for c in r.candidates.iter().take(3) {
            println!(
                "   {} -> {:?} explained {:.3}",
                c.kind, c.fit.values, c.explained_fraction
            );
        }
    }
    a
}

/// Asserts that `kind` hidden at `value` is named first, within 20 %, with >= 70 % reduction.
pub(crate) fn assert_identified_alone(kind: EffectKind, value: f64, secs: f64) {
    let a = run(&format!("{kind}={value}"), secs, 7);
    assert_eq!(a.outcome, model_gap::Outcome::Identified, "{kind}");
    let first = &a.identified[0];
    assert_eq!(first.kind, kind, "named {} instead of {kind}", first.kind);
    let rel = (first.value - value).abs() / value.abs();
    assert!(
        rel <= 0.2,
        "{kind}: fitted {} vs hidden {value} ({:.1} % off)",
        first.value,
        100.0 * rel
    );
    assert!(
        a.gap_reduction() >= 0.7,
        "{kind}: held-out gap shrank by only {:.1} %",
        100.0 * a.gap_reduction()
    );
    assert!(
        first.ci95[0] <= first.value && first.value <= first.ci95[1],
        "{kind}: CI {:?}",
        first.ci95
    );
}

/// The committed flat jump used by the jump tests (0.5 m forward).
pub(crate) fn jump_reference(name: &str) -> jump_control::JumpReference {
    let path = format!(
        "{}/../../assets/trajectories/{name}.json",
        env!("CARGO_MANIFEST_DIR")
    );
    model_gap::load_jump_reference(path).unwrap()
}

/// Records the committed jump `trajectory` with the hidden `spec` and analyses it.
pub(crate) fn run_jump(trajectory: &str, spec: &str, settings: &RecordSettings) -> GapAnalysis {
    let effects = Effects::parse(spec).unwrap();
    let log = model_gap::record_jump(settings, &jump_reference(trajectory), &effects).unwrap();
    analyze_and_print(&format!("{spec} on {trajectory}"), &log)
}

/// Analyses `log` with the default settings and prints the result.
pub(crate) fn analyze_and_print(spec: &str, log: &model_gap::log::MeasuredLog) -> GapAnalysis {
    let t = std::time::Instant::now();
    let a = analyze(log, &GapSettings::default()).unwrap();
    println!(
        "hidden [{spec}] ({:.2} s log): {:?} in {:.1} s; nominal {:.3e}, noise floor {:.3e}, final {:.3e}, reduction {:.1} %",
        log.duration_s(),
        a.outcome,
        t.elapsed().as_secs_f64(),
        a.nominal_held_out_cost,
        a.noise_floor_cost,
        a.final_held_out_cost,
        100.0 * a.gap_reduction()
    );
    for r in &a.rounds {
        for c in r.candidates.iter().take(3) {
            println!(
                "   {} -> {:?} explained {:.3}",
                c.kind, c.fit.values, c.explained_fraction
            );
        }
    }
    for e in &a.identified {
        println!("   identified {} = {:.5} CI {:?}", e.kind, e.value, e.ci95);
    }
    a
}

/// Asserts the acceptance criteria for `kind` hidden alone at `value`.
pub(crate) fn assert_alone(a: &GapAnalysis, kind: EffectKind, value: f64) {
    assert_eq!(a.outcome, model_gap::Outcome::Identified, "{kind}");
    let first = &a.identified[0];
    assert_eq!(first.kind, kind, "named {} instead of {kind}", first.kind);
    let rel = (first.value - value).abs() / value.abs();
    assert!(
        rel <= 0.2,
        "{kind}: fitted {} vs hidden {value} ({:.1} % off)",
        first.value,
        100.0 * rel
    );
    assert!(
        a.gap_reduction() >= 0.7,
        "{kind}: held-out gap shrank by only {:.1} %",
        100.0 * a.gap_reduction()
    );
}

/// For an effect that barely changes the data: either nothing is named, or it is `kind` within
/// 20 % (never another effect).
pub(crate) fn assert_no_wrong_name(a: &GapAnalysis, kind: EffectKind, value: f64) {
    println!(
        "   nominal gap {:.2}x the noise floor",
        a.nominal_held_out_cost / a.noise_floor_cost
    );
    if a.outcome == model_gap::Outcome::Identified {
        assert_alone(a, kind, value);
    }
}

/// For a weak effect (below the global bar): either nothing is named, or `kind` is, within
/// 20 %, and the held-out cost drops. The ">= 70 % of the gap above the noise floor" is
/// not asserted: on jumps a nuisance of 0.2-0.35x the floor stays whatever the effect (see the
/// README).
pub(crate) fn assert_nothing_or_right_name(a: &GapAnalysis, kind: EffectKind, value: f64) {
    println!(
        "   nominal gap {:.2}x the noise floor, nuisance {:.2}x",
        a.nominal_held_out_cost / a.noise_floor_cost,
        a.nuisance_cost / a.noise_floor_cost
    );
    if a.outcome == model_gap::Outcome::Identified {
        let first = &a.identified[0];
        assert_eq!(first.kind, kind, "named {} instead of {kind}", first.kind);
        let rel = (first.value - value).abs() / value.abs();
        assert!(
            rel <= 0.2,
            "{kind}: fitted {} vs hidden {value}",
            first.value
        );
        assert!(a.final_held_out_cost < a.nominal_held_out_cost);
    }
}
