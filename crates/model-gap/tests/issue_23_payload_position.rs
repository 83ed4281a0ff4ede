//! Issue 23, point 2: a payload off the trunk origin. The payload effect has a position
//! (`payload-x/y/z`, trunk frame, fitted with the mass); the plant is recorded with `record`
//! (the function behind `jumpctl record --plant-effect`).
//! `cargo test -p model-gap --test issue_23_payload_position -- --nocapture`.
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::print_stdout,
    clippy::panic
)]

mod common;

use model_gap::{EffectKind, Outcome};

/// Measured: payload 1.688 kg (-15.6 %, CI 1.658-1.719, so the interval misses 2.0), x 0.0603 m
/// (+7.8 %), y -0.0172 m (2.2 mm off), z 0.0026 m (truth 0), held-out gap removed 99.3 %,
/// nothing else named. A candidate with companions gets 2 more Levenberg-Marquardt iterations
/// per companion: with the default 4 for the four parameters the mass stops at 1.47 kg and the
/// workflow's second identification pass names a tiny, wrong `encoder-offset-fr-hip`
/// (-0.0015 rad). The mass bias is an open weakness (the second pass's refits reach 1.84 kg: the
/// fit stops on its tolerance in a valley of correlated mass and position).
#[test]
fn an_off_centre_payload_is_named_with_its_position() {
    let (mass, x, y) = (2.0, 0.056, -0.015);
    let a = common::run(
        &format!("payload={mass},payload-x={x},payload-y={y}"),
        3.0,
        43,
    );
    for e in &a.identified {
        println!(
            "identified {} = {:.5} {} (CI {:?}) windows {:?}",
            e.kind,
            e.value,
            e.kind.info().unit,
            e.ci95,
            e.windows.iter().map(|w| w.start_s).collect::<Vec<_>>()
        );
    }
    assert_eq!(a.outcome, Outcome::Identified);
    let get = |k: EffectKind| {
        a.identified
            .iter()
            .find(|e| e.kind == k)
            .unwrap_or_else(|| panic!("{k} not named: {:?}", a.identified))
            .value
    };
    assert_eq!(a.identified[0].kind, EffectKind::Payload);
    assert!((get(EffectKind::Payload) - mass).abs() / mass <= 0.2);
    assert!((get(EffectKind::PayloadX) - x).abs() / x <= 0.2);
    assert!((get(EffectKind::PayloadY) - y).abs() <= 0.005);
    assert!(
        a.gap_reduction() >= 0.7,
        "reduction {:.1} %",
        100.0 * a.gap_reduction()
    );
}
