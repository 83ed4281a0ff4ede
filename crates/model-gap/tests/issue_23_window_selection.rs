//! Issue 23, point 1: the windows compared from several logs depend neither on the order of the
//! logs nor on a regular grid that can alias with a periodic motion, and the rare windows where a
//! battery-voltage limit binds (the hop's push-off) are kept under a small window budget.
//!
//! The fast test runs in CI (`cargo test -p model-gap --test issue_23_window_selection`); the
//! verdict test is slow: `cargo test --release -p model-gap --test issue_23_window_selection --
//! --ignored --nocapture`.
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::print_stdout,
    clippy::panic
)]

mod common;

use std::collections::BTreeSet;

use model_gap::compare::{CompareSettings, Prepared};
use model_gap::log::MeasuredLog;
use model_gap::selection::content_digest;
use model_gap::{
    EffectKind, Effects, GapSettings, JumpRecordSettings, Outcome, Protocol, RecordSettings,
    analyze, record, record_jump,
};
use motor_limits::{LimitMode, MotorModel, MotorParams};

/// The battery the plant has (the controller believes the A1's 21.5 V).
const VOLTS: f64 = 17.2;

fn hop_log(jumps: usize, seed: u64) -> MeasuredLog {
    let mut s = RecordSettings {
        protocol: Protocol::Jump,
        seed,
        jump: JumpRecordSettings::default(),
        ..RecordSettings::default()
    };
    s.jump.controller.limit_mode = LimitMode::VoltageAndPower;
    s.jump.jumps = jumps;
    let effects = Effects::single(EffectKind::VoltageLimit, VOLTS);
    record_jump(&s, &common::jump_reference("jump_x0.50_z0.00"), &effects).unwrap()
}

fn sweep_log(secs: f64, seed: u64) -> MeasuredLog {
    let s = RecordSettings {
        duration_s: secs,
        seed,
        ..RecordSettings::default()
    };
    record(&s, &Effects::single(EffectKind::VoltageLimit, VOLTS)).unwrap()
}

/// The selected windows, by content (so the same windows compare equal in any log order).
fn selected(log: &MeasuredLog, settings: &CompareSettings) -> (BTreeSet<u64>, Prepared) {
    let prep = Prepared::new(log, settings).unwrap();
    let set = prep
        .windows
        .iter()
        .map(|w| content_digest(&prep.log.samples, w.start, w.steps))
        .collect();
    (set, prep)
}

/// Whether the rows `start..=start + steps` ask some motor for more than the battery gives.
fn binds(log: &MeasuredLog, start: usize, steps: usize) -> bool {
    let m = MotorModel::new(MotorParams::a1()).unwrap();
    log.samples[start..=(start + steps).min(log.len() - 1)]
        .iter()
        .any(|s| {
            s.tau_cmd_nm
                .iter()
                .zip(&s.qd_rad_s)
                .any(|(t, w)| m.voltage_v(*t, *w).abs() > VOLTS)
        })
}

/// Measured: 59 windows, 2 with the limit binding (the hop's push-off); both kept among 12 in
/// all three orders, and the same 12 windows (by content) each time.
#[test]
fn push_off_windows_are_kept_and_the_choice_does_not_depend_on_the_log_order() {
    let hop = hop_log(1, 5);
    let a = sweep_log(2.0, 11);
    let b = sweep_log(2.0, 12);
    // Every window (no budget): which ones bind?
    let all = CompareSettings {
        max_windows: 10_000,
        ..CompareSettings::default()
    };
    let joined = MeasuredLog::concat(vec![hop.clone(), a.clone(), b.clone()]);
    let (_, prep_all) = selected(&joined, &all);
    let binding: BTreeSet<u64> = prep_all
        .windows
        .iter()
        .filter(|w| binds(&prep_all.log, w.start, w.steps))
        .map(|w| content_digest(&prep_all.log.samples, w.start, w.steps))
        .collect();
    let available = prep_all.windows.len();
    println!(
        "{available} windows, {} with a binding voltage limit",
        binding.len()
    );
    assert!(!binding.is_empty(), "the push-off never binds");
    // A budget of 12 (about a fifth of the windows).
    let small = CompareSettings {
        max_windows: 12,
        ..CompareSettings::default()
    };
    let mut reference: Option<BTreeSet<u64>> = None;
    for order in [
        vec![hop.clone(), a.clone(), b.clone()],
        vec![a.clone(), b.clone(), hop.clone()],
        vec![b.clone(), hop.clone(), a.clone()],
    ] {
        // Deliberately the order-preserving join: the selection itself must not care.
        let (set, prep) = selected(&MeasuredLog::concat(order), &small);
        assert_eq!(prep.windows.len(), 12);
        assert_eq!(prep.windows_available, available);
        let kept = binding.intersection(&set).count();
        println!("kept {kept} of {} binding windows", binding.len());
        assert_eq!(kept, binding.len(), "a push-off window was dropped");
        match &reference {
            None => reference = Some(set),
            Some(r) => assert_eq!(r, &set, "the selection depends on the log order"),
        }
    }
    // The canonical join is the same log whatever the order.
    assert_eq!(
        MeasuredLog::concat_canonical(vec![hop.clone(), a.clone(), b.clone()]),
        MeasuredLog::concat_canonical(vec![b, hop, a])
    );
}

/// The case: three logs, more windows than the budget, a battery sagging to 17.2 V
/// that binds only at the hop's push-offs. Both orders of the (order-preserving) join name it
/// with the same value, and the canonical join `jumpctl gap` uses is the same log in any order.
/// Measured (60 of 123 windows): 17.2010 V (CI 17.179-17.223) and 17.2077 V (17.193-17.222),
/// held-out gap removed 100 % in both orders.
#[test]
#[ignore = "slow: run with --release --ignored (see the file's doc)"]
fn the_same_logs_in_two_orders_give_the_same_verdict() {
    let hop = hop_log(3, 5);
    let a = sweep_log(3.0, 21);
    let b = sweep_log(3.0, 22);
    let mut settings = GapSettings::default();
    settings.compare.max_windows = 60;
    let mut verdicts = Vec::new();
    for order in [
        vec![hop.clone(), a.clone(), b.clone()],
        vec![b.clone(), a.clone(), hop.clone()],
    ] {
        let log = MeasuredLog::concat(order);
        let t = std::time::Instant::now();
        let r = analyze(&log, &settings).unwrap();
        println!(
            "{:?} in {:.0} s, {} of {} windows: {:?}, reduction {:.1} %",
            r.outcome,
            t.elapsed().as_secs_f64(),
            r.log_summary.fit_windows + r.log_summary.held_out_windows,
            r.log_summary.windows_available,
            r.identified
                .iter()
                .map(|e| (e.kind, e.value, e.ci95))
                .collect::<Vec<_>>(),
            100.0 * r.gap_reduction()
        );
        assert!(r.log_summary.windows_available > 60);
        common::assert_alone(&r, EffectKind::VoltageLimit, VOLTS);
        verdicts.push(r);
    }
    assert_eq!(verdicts[0].outcome, Outcome::Identified);
    assert_eq!(verdicts[0].outcome, verdicts[1].outcome);
    let (v0, v1) = (
        verdicts[0].identified[0].value,
        verdicts[1].identified[0].value,
    );
    assert!(
        (v0 - v1).abs() / VOLTS < 0.02,
        "the two orders fit {v0} and {v1}"
    );
    assert_eq!(
        MeasuredLog::concat_canonical(vec![hop.clone(), a.clone(), b.clone()]),
        MeasuredLog::concat_canonical(vec![b, a, hop])
    );
}
