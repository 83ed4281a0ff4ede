//! The effects on **jump** recordings (`jump_x0.50_z0.00` tracked by the tracking controller,
//! then a landing hold), where the A1's real motor limits bind. Slow; run with
//! `cargo test --release -p model-gap --test jump_suite -- --ignored --test-threads 1 --nocapture`.
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::print_stdout,
    clippy::panic
)]

mod common;

use model_gap::{EffectKind, JumpRecordSettings, Protocol, RecordSettings};
use motor_limits::LimitMode;

fn settings(seed: u64, limit_mode: LimitMode) -> RecordSettings {
    let mut s = RecordSettings {
        protocol: Protocol::Jump,
        seed,
        jump: JumpRecordSettings::default(),
        ..RecordSettings::default()
    };
    s.jump.controller.limit_mode = limit_mode;
    s
}

/// The A1's real battery voltage; the controller does not limit (saturate only), so the
/// plant's back-EMF limit clips whatever the commands ask beyond 21.5 V. The trajectory was
/// planned within 21.5 V, so only the feedback's excess is clipped: a small change (measured:
/// the nominal gap is about 1.2x the noise floor). Either nothing is named or the right effect.
#[test]
#[ignore = "slow: run with --ignored (see the file's doc)"]
fn real_voltage_limit_on_a_jump() {
    let a = common::run_jump(
        "jump_x0.50_z0.00",
        "voltage-limit=21.5",
        &settings(3, LimitMode::Saturate),
    );
    common::assert_no_wrong_name(&a, EffectKind::VoltageLimit, 21.5);
}

/// The A1's real battery power, controller saturating only, on the flat jump whose planned
/// power (1353 W) exceeds 1290 W by 5 %: again a small change; nothing or the right name.
#[test]
#[ignore = "slow: run with --ignored (see the file's doc)"]
fn real_power_limit_on_a_jump() {
    let a = common::run_jump(
        "jump_x0.80_z0.00",
        "power-limit=1290",
        &settings(4, LimitMode::Saturate),
    );
    common::assert_no_wrong_name(&a, EffectKind::PowerLimit, 1290.0);
}

/// A user's 20 % error: the controller believes the A1's 21.5 V (and 1290 W) and limits its
/// commands accordingly, but the battery only gives 17.2 V.
#[test]
#[ignore = "slow: run with --ignored (see the file's doc)"]
fn voltage_20_percent_below_what_the_controller_believes() {
    let a = common::run_jump(
        "jump_x0.50_z0.00",
        "voltage-limit=17.2",
        &settings(5, LimitMode::VoltageAndPower),
    );
    // The gap is real: never "no significant effect". Measured: named (17.02 V, 99.3 %) when
    // the limit binds in two windows (sim-mujoco's ground at solref 0.02 s); "unexplained
    // residual" when it binds in one only, which the residual-stratified split puts in the fit
    // set (the pending stiffer ground, 0.003 s): the held-out windows cannot confirm it.
    assert_ne!(a.outcome, model_gap::Outcome::NoSignificantEffect);
    common::assert_nothing_or_right_name(&a, EffectKind::VoltageLimit, 17.2);
}

/// The same for the battery power: 1032 W where the controller assumes 1290 W, on one 0.8 m jump.
/// The limit binds only during the push-off. On a trajectory that planned 1353 W at its peak it was
/// named, 1020-1059 W. With the library planned within 1290 W the gap is 1.98x the noise floor, no
/// window is significant on its own, and nothing is named: the test accepts nothing or the right
/// name (never a wrong one, never "unexplained"); the must-hold for the power limit is
/// `supply_limited_to_1000_watts_on_four_jumps`.
#[test]
#[ignore = "slow: run with --ignored (see the file's doc)"]
fn power_20_percent_below_on_one_jump() {
    let a = common::run_jump(
        "jump_x0.80_z0.00",
        "power-limit=1032",
        &settings(6, LimitMode::VoltageAndPower),
    );
    assert_ne!(a.outcome, model_gap::Outcome::UnexplainedResidual);
    common::assert_nothing_or_right_name(&a, EffectKind::PowerLimit, 1032.0);
}

/// The same on two jumps, started 50 ms apart relative to the window grid. Either nothing or
/// the power limit (within 20 %) is named (measured: nothing; 1035 W without the gain bar).
#[test]
#[ignore = "slow: run with --ignored (see the file's doc)"]
fn power_20_percent_below_what_the_controller_believes() {
    let effects = model_gap::Effects::parse("power-limit=1032").unwrap();
    let reference = common::jump_reference("jump_x0.80_z0.00");
    let logs = [(6, 0.2), (7, 0.25)]
        .into_iter()
        .map(|(seed, lead)| {
            let mut s = settings(seed, LimitMode::VoltageAndPower);
            s.jump.lead_in_s = lead;
            model_gap::record_jump(&s, &reference, &effects).unwrap()
        })
        .collect();
    let log = model_gap::log::MeasuredLog::concat(logs);
    let a = common::analyze_and_print("power-limit=1032 on 2 x jump_x0.80_z0.00", &log);
    // Measured: below the global bar, no window significant on its own; the fitted power limit
    // (1023 W) gains 0.27x the floor on the held-out windows against a nuisance of 0.27x:
    // named, but marginally, so either outcome is accepted (never a wrong name).
    common::assert_nothing_or_right_name(&a, EffectKind::PowerLimit, 1032.0);
}

/// Jumps with sensor noise only (1 kHz): nothing is named. With a landing hold of PD 200 / 10
/// (which oscillated at 500 Hz) seeds 3 and 4 named foot friction (0.845, 0.781) and seeds 6, 9 and
/// 10 reported an unexplained residual. With the stable hold (100 / 4, jump-env's default) seeds
/// 3-12 of the 0.5 m jump all say nothing (best candidate's held-out gain 0-81 against a nuisance
/// of 0-1256).
#[test]
#[ignore = "slow: run with --ignored (see the file's doc)"]
fn noise_only_jumps_report_no_significant_effect() {
    for (trajectory, seed) in [
        ("jump_x0.50_z0.00", 3),
        ("jump_x0.50_z0.00", 4),
        ("jump_x0.50_z0.00", 6),
        ("jump_x0.50_z0.00", 10),
        ("jump_x0.60_z0.00", 41),
    ] {
        let a = common::run_jump(trajectory, "", &settings(seed, LimitMode::Saturate));
        assert_eq!(
            a.outcome,
            model_gap::Outcome::NoSignificantEffect,
            "{trajectory}"
        );
    }
}

/// Records `jumps` jumps of `trajectory` in one log (seeds `seed`, `seed + 1`, ...; lead-ins
/// 50 ms apart) with the hidden `spec`, and analyses it.
fn run_jumps(
    trajectory: &str,
    spec: &str,
    jumps: usize,
    seed: u64,
    limit_mode: LimitMode,
) -> model_gap::GapAnalysis {
    let mut s = settings(seed, limit_mode);
    s.jump.jumps = jumps;
    common::run_jump(trajectory, spec, &s)
}

/// A battery sagging to 17.2 V (a realistic A1 fault: 20 % under its nominal 21.5 V, which the
/// controller still believes), on a log of three 0.5 m jumps: the limit binds at each push-off,
/// so in several windows, which the split shares between fit and held-out sets. The issue's
/// criteria in full: named first, within 20 %, held-out gap above noise shrinks >= 70 %.
#[test]
#[ignore = "slow: run with --ignored (see the file's doc)"]
fn sagging_battery_voltage_on_three_jumps() {
    let a = run_jumps(
        "jump_x0.50_z0.00",
        "voltage-limit=17.2",
        3,
        5,
        LimitMode::VoltageAndPower,
    );
    common::assert_alone(&a, EffectKind::VoltageLimit, 17.2);
}

/// The same at 19 V (12 % under 21.5 V), on three 0.6 m jumps.
#[test]
#[ignore = "slow: run with --ignored (see the file's doc)"]
fn sagging_battery_19_volts_on_three_jumps() {
    let a = run_jumps(
        "jump_x0.60_z0.00",
        "voltage-limit=19",
        3,
        11,
        LimitMode::VoltageAndPower,
    );
    common::assert_alone(&a, EffectKind::VoltageLimit, 19.0);
}

/// A supply limited to 1000 W (the A1's battery gives 1290 W; the controller believes that),
/// on a log of four 0.8 m jumps (12.1 s at 1 kHz): the criteria in full.
///
/// The limit binds only in the push-off window of each jump, so a log holds as many binding
/// windows as jumps, and the stratified split shares them between the fit and held-out sets.
/// On three jumps (9 s) that left the held-out evidence on one or two windows, and the verdict
/// depended on the noise floor's realization (`jumpctl gap --seed` 0-3: nothing, named, nothing,
/// named). On four jumps (`jumpctl record --protocol jump --trajectory
/// assets/trajectories/jump_x0.80_z0.00.json --controller-limits voltage-and-power --jumps 4
/// --seed <r> --plant-effect power-limit=1000`, then `jumpctl gap --measured <log> --seed <k>`):
/// recording seed 6 with noise seeds 0-3 names it at 980.5, 1016.4, 1008.0 and 1029.8 W,
/// removing 79.2, 100, 100 and 100 % of the held-out gap above the noise floor; recording seeds
/// 7-9 (noise seed 0) at 1009.8, 1009.9 and 1007.8 W, 100, 100 and 96.6 %. Five jumps (15.5 s)
/// named it on all four noise seeds too, but removed 69.0 and 64.1 % on two of them: the
/// 70 % bar is not passed with a wide margin. Four noise-only jumps say nothing
/// ([`noise_only_four_long_jumps_report_no_significant_effect`]).
#[test]
#[ignore = "slow: run with --ignored (see the file's doc)"]
fn supply_limited_to_1000_watts_on_four_jumps() {
    let a = run_jumps(
        "jump_x0.80_z0.00",
        "power-limit=1000",
        4,
        6,
        LimitMode::VoltageAndPower,
    );
    common::assert_alone(&a, EffectKind::PowerLimit, 1000.0);
}

/// The same four 0.8 m jumps with sensor noise only: nothing is named (measured: the held-out
/// gap is 1.01x the noise floor, 0.97x with noise seed 1). The power-limit test above is only
/// meaningful if this much data does not make the noise look like an effect.
#[test]
#[ignore = "slow: run with --ignored (see the file's doc)"]
fn noise_only_four_long_jumps_report_no_significant_effect() {
    let a = run_jumps("jump_x0.80_z0.00", "", 4, 6, LimitMode::VoltageAndPower);
    assert_eq!(a.outcome, model_gap::Outcome::NoSignificantEffect);
}

/// A battery at 20 V (7 % under the 21.5 V the controller believes) on one 0.5 m jump: the
/// limit binds in a single window (measured: about 220x its own noise floor), which the split
/// puts in the fit set, so the held-out windows cannot confirm any candidate and the global
/// gap is under the bar. The in-sample rule (`GapSettings::in_sample_min_ratio`) names it: the
/// fitted voltage limit removes nearly all of that window's excess, far more than the runner-up,
/// and does not make the held-out windows worse. The report says it is in-sample evidence.
#[test]
#[ignore = "slow: run with --ignored (see the file's doc)"]
fn single_binding_window_voltage_is_named_in_sample() {
    let a = common::run_jump(
        "jump_x0.50_z0.00",
        "voltage-limit=20",
        &settings(5, LimitMode::VoltageAndPower),
    );
    assert_eq!(a.outcome, model_gap::Outcome::Identified);
    let e = &a.identified[0];
    assert_eq!(e.kind, EffectKind::VoltageLimit);
    assert!((e.value - 20.0).abs() <= 0.2 * 20.0, "{}", e.value);
    let model_gap::identify::Evidence::InSample {
        windows,
        explained,
        runner_up_explained,
    } = &a.evidence
    else {
        panic!("expected in-sample evidence, got {:?}", a.evidence);
    };
    println!(
        "   in-sample: windows {windows:?}, explained {explained:.3}, runner-up {runner_up_explained:.3}"
    );
    assert!(*explained >= 0.9, "{explained}");
    assert!(a.final_held_out_cost <= a.nominal_held_out_cost * 1.05);
}
