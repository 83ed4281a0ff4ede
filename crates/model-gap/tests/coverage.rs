//! Do the 95 % confidence intervals cover the hidden value at about the stated rate? Several
//! seeds of the same hidden effect, each recorded and analysed; the count of intervals that
//! contain the truth must be at least what a 95 % interval gives with high probability (a
//! binomial bound), and the intervals must stay informative (not wide to pass). Slow; run with
//! `cargo test --release -p model-gap --test coverage -- --ignored --test-threads 1 --nocapture`.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::print_stdout)]

mod common;

use model_gap::{
    EffectKind, Effects, GapAnalysis, GapSettings, JumpRecordSettings, Outcome, Protocol,
    RecordSettings, analyze,
};
use motor_limits::LimitMode;

/// Counts the intervals of `kind` that cover `truth`, asserting each run names it first, and
/// returns (covered, runs, mean half-width relative to the truth).
fn tally(runs: &[GapAnalysis], kind: EffectKind, truth: f64) -> (usize, usize, f64) {
    let mut covered = 0;
    let mut width = 0.0;
    for a in runs {
        assert_eq!(a.outcome, Outcome::Identified);
        let e = &a.identified[0];
        assert_eq!(e.kind, kind);
        let ok = e.ci95[0] <= truth && truth <= e.ci95[1];
        println!(
            "   {kind}: {:.5} CI [{:.5}, {:.5}] {}",
            e.value,
            e.ci95[0],
            e.ci95[1],
            if ok { "covers" } else { "MISSES" }
        );
        covered += usize::from(ok);
        width += 0.5 * (e.ci95[1] - e.ci95[0]) / truth;
    }
    (covered, runs.len(), width / runs.len() as f64)
}

/// With 95 % intervals, 6 runs cover the truth at least 5 times with probability 0.97 (and at
/// least 4 times with 0.998). The old cluster-only interval on a jump excluded the truth
/// (17.2508-17.2517 V around 17.2 V, seed 5), as intervals a hundred times too narrow would.
fn assert_coverage(covered: usize, n: usize, rel_half_width: f64, max_rel_half_width: f64) {
    println!(
        "   coverage {covered}/{n}, mean half-width {:.2} %",
        100.0 * rel_half_width
    );
    assert!(
        covered + 1 >= n,
        "only {covered} of {n} intervals cover the truth"
    );
    assert!(
        rel_half_width <= max_rel_half_width,
        "intervals too wide to be useful: {:.2} % of the value",
        100.0 * rel_half_width
    );
}

/// The jump case where the evidence sits in a few windows (the battery voltage 20 % below
/// what the controller believes): the case whose cluster-robust intervals were far too
/// narrow (17.2508-17.2517 V around 17.2 V).
#[test]
#[ignore = "slow: run with --ignored (see the file's doc)"]
fn voltage_limit_intervals_cover_the_truth_on_jumps() {
    let reference = common::jump_reference("jump_x0.50_z0.00");
    let effects = Effects::parse("voltage-limit=17.2").unwrap();
    // Two jumps per log (started 50 ms apart relative to the window grid), as a user would
    // record: the limit then binds in windows of both the fit and the held-out sets, whatever
    // the ground stiffness (with one jump it may bind in a single window).
    let runs: Vec<GapAnalysis> = (20..26)
        .map(|seed| {
            let logs = [0.2, 0.25]
                .into_iter()
                .enumerate()
                .map(|(i, lead)| {
                    let mut s = RecordSettings {
                        protocol: Protocol::Jump,
                        seed: seed * 2 + i as u64,
                        jump: JumpRecordSettings::default(),
                        ..RecordSettings::default()
                    };
                    s.jump.lead_in_s = lead;
                    s.jump.controller.limit_mode = LimitMode::VoltageAndPower;
                    model_gap::record_jump(&s, &reference, &effects).unwrap()
                })
                .collect();
            let log = model_gap::log::MeasuredLog::concat(logs);
            analyze(&log, &GapSettings::default()).unwrap()
        })
        .collect();
    let (c, n, w) = tally(&runs, EffectKind::VoltageLimit, 17.2);
    assert_coverage(c, n, w, 0.05);
}

/// A sweep with a smooth, everywhere-present effect (many informative windows).
#[test]
#[ignore = "slow: run with --ignored (see the file's doc)"]
fn damping_intervals_cover_the_truth_on_sweeps() {
    let effects = Effects::parse("joint-damping=0.5").unwrap();
    let runs: Vec<GapAnalysis> = (30..36)
        .map(|seed| {
            let log = model_gap::record(
                &RecordSettings {
                    duration_s: 2.5,
                    seed,
                    ..RecordSettings::default()
                },
                &effects,
            )
            .unwrap();
            analyze(&log, &GapSettings::default()).unwrap()
        })
        .collect();
    let (c, n, w) = tally(&runs, EffectKind::JointDamping, 0.5);
    assert_coverage(c, n, w, 0.05);
}
