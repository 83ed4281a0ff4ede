//! The acceptance suite of the issue, one recording per case (about 20-60 s each on 2 shared
//! cores). Ignored by default; run with
//! `cargo test --release -p model-gap --test effects_suite -- --ignored --test-threads 1 --nocapture`.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use model_gap::{EffectKind, Outcome};

const SECS: f64 = 3.0;

macro_rules! alone {
    ($name:ident, $kind:expr, $value:expr) => {
        #[test]
        #[ignore = "slow: run with --ignored (see the file's doc)"]
        fn $name() {
            common::assert_identified_alone($kind, $value, SECS);
        }
    };
}

alone!(joint_friction_alone, EffectKind::JointFriction, 1.0);
alone!(joint_damping_alone, EffectKind::JointDamping, 0.5);
alone!(armature_alone, EffectKind::Armature, 0.01);
alone!(actuation_delay_alone, EffectKind::ActuationDelay, 0.005);
alone!(motor_strength_alone, EffectKind::MotorStrength, 0.8);
// 9 V: the sweep never exceeds about 11 V of motor voltage, so the A1's 21.5 V would not bind.
alone!(voltage_limit_alone, EffectKind::VoltageLimit, 9.0);
// 300 W: the sweep peaks at about 700 W, so the A1's 1290 W would not bind.
alone!(power_limit_alone, EffectKind::PowerLimit, 300.0);
alone!(payload_alone, EffectKind::Payload, 1.5);
alone!(foot_friction_alone, EffectKind::FootFriction, 0.3);
alone!(ground_softness_alone, EffectKind::GroundSoftness, 0.06);

#[test]
#[ignore = "slow: run with --ignored (see the file's doc)"]
fn noise_only_other_seeds() {
    for seed in [21, 22] {
        let a = common::run("", SECS, seed);
        assert_eq!(a.outcome, Outcome::NoSignificantEffect, "seed {seed}");
    }
}

#[test]
#[ignore = "slow: run with --ignored (see the file's doc)"]
fn two_effects_are_both_named() {
    let a = common::run("payload=1.5,joint-damping=0.5", SECS, 5);
    assert_eq!(a.outcome, Outcome::Identified);
    let named: Vec<EffectKind> = a.identified.iter().map(|e| e.kind).collect();
    assert!(named.contains(&EffectKind::Payload), "{named:?}");
    assert!(named.contains(&EffectKind::JointDamping), "{named:?}");
    assert!(a.gap_reduction() >= 0.7, "{}", a.gap_reduction());
}

#[test]
#[ignore = "slow: run with --ignored (see the file's doc)"]
fn out_of_library_effect_is_an_unexplained_residual_on_the_right_joint() {
    let a = common::run("fr-calf-torque-offset=2.0", SECS, 9);
    assert_eq!(
        a.outcome,
        Outcome::UnexplainedResidual,
        "named {:?}",
        a.identified
    );
    // It lives on the FR leg: the worst joint is one of the FR leg's, and the FR leg holds more
    // than half of the joint residual.
    let worst = a
        .breakdown
        .dimension("joint")
        .max_by(|x, y| x.before.total_cmp(&y.before))
        .unwrap();
    assert!(worst.bin.starts_with("FR_"), "worst joint {}", worst.bin);
    let legs: Vec<_> = a.breakdown.dimension("leg").collect();
    let total: f64 = legs.iter().map(|s| s.before).sum();
    let fr = legs.iter().find(|s| s.bin == "FR").unwrap().before;
    assert!(fr > 0.5 * total, "FR share {}", fr / total);
}
