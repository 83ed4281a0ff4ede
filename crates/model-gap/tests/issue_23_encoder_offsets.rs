//! Issue 23, point 3: per-joint encoder offsets, a sensor-side effect. A plant whose encoders
//! read the true angle plus a few hundredths of a radian on two joints is recorded with
//! `record` (the function behind `jumpctl record --plant-effect`); the workflow names both
//! offsets, on the right joints, within 20 %, and the held-out gap shrinks by >= 70 %.
//! `cargo test -p model-gap --test issue_23_encoder_offsets -- --nocapture`.
#![allow(
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::print_stdout,
    clippy::panic
)]

mod common;

use model_gap::{EffectKind, Outcome};

/// Measured: FR thigh 0.03016 rad (CI 0.02989-0.03044), RL calf -0.01743 rad (CI -0.01810 to
/// -0.01675: 13 % short of -0.02, and the interval misses it), held-out gap removed 100 %.
#[test]
fn encoder_offsets_on_two_joints_are_named_on_the_right_joints() {
    let hidden = [
        (EffectKind::EncoderOffsetFrThigh, 0.03),
        (EffectKind::EncoderOffsetRlCalf, -0.02),
    ];
    let spec = hidden
        .iter()
        .map(|(k, v)| format!("{k}={v}"))
        .collect::<Vec<_>>()
        .join(",");
    let a = common::run(&spec, 3.0, 41);
    for e in &a.identified {
        println!(
            "identified {} = {:.5} rad (CI {:?}), explained {:.3}",
            e.kind, e.value, e.ci95, e.explained_fraction
        );
    }
    assert_eq!(a.outcome, Outcome::Identified);
    assert_eq!(a.identified.len(), 2, "{:?}", a.identified);
    for (kind, value) in hidden {
        let e = a
            .identified
            .iter()
            .find(|e| e.kind == kind)
            .unwrap_or_else(|| panic!("{kind} not named: {:?}", a.identified));
        assert!(kind.is_sensor_side());
        let rel = (e.value - value).abs() / value.abs();
        assert!(rel <= 0.2, "{kind}: {} vs {value}", e.value);
        println!("{kind} identified by {:?}", e.windows);
        assert!(!e.windows.is_empty(), "{kind}: no identifying window");
    }
    assert!(
        a.gap_reduction() >= 0.7,
        "reduction {:.1} %",
        100.0 * a.gap_reduction()
    );
}

/// Measured: named first, held-out gap removed 97.7 %.
#[test]
fn a_single_encoder_offset_is_named_alone() {
    common::assert_identified_alone(EffectKind::EncoderOffsetFlHip, 0.04, 3.0);
}
