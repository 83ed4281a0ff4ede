//! Evaluation summaries: the record of a set of episodes round-trips through `summary.json`,
//! and a file that is not one is refused naming the file and the field.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use jump_data::{EpisodeReport, Error, EvalSummary, NoiseSample};

fn report(seed: u64, landed: bool, peak_power_w: f64) -> EpisodeReport {
    EpisodeReport {
        seed,
        reference: "jump_x0.60_z0.20".into(),
        noise: NoiseSample::NONE,
        start_redraws: 1,
        reward: if landed { 90.0 } else { 10.0 },
        end_position_error_m: Some(0.02),
        end_orientation_error_rad: Some(0.05),
        post_hold_score: 80.0,
        landing_error_m: 0.03,
        final_roll_deg: 1.0,
        final_pitch_deg: -2.0,
        landed,
        flipped: !landed,
        peak_voltage_v: 20.0,
        peak_power_w,
        unstable: false,
        policy_steps: 42,
    }
}

#[test]
fn a_summary_of_episodes_round_trips() {
    let s = EvalSummary::of(&[report(0, true, 1000.0), report(1, false, 1200.0)]);
    assert_eq!(s.episodes, 2);
    assert_eq!(s.landed_rate, 0.5);
    assert_eq!(s.flips, 1);
    assert_eq!((s.reward.mean, s.reward.std), (50.0, 40.0));
    assert_eq!(s.max_peak_power_w, 1200.0);
    assert_eq!(s.start_redraws, 2);
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("summary.json");
    std::fs::write(&path, serde_json::to_string_pretty(&s).unwrap()).unwrap();
    assert_eq!(EvalSummary::load(&path).unwrap(), s);
}

#[test]
fn a_file_that_is_no_summary_is_refused_with_the_field() {
    let s = EvalSummary::of(&[report(0, true, 1000.0)]);
    let mut v = serde_json::to_value(&s).unwrap();
    v.as_object_mut().unwrap().remove("landed_rate");
    let err = EvalSummary::from_json_str(&v.to_string(), "run/summary.json".as_ref()).unwrap_err();
    assert!(matches!(err, Error::Json { .. }), "{err}");
    let text = err.to_string();
    assert!(
        text.contains("run/summary.json") && text.contains("missing field `landed_rate`"),
        "{text}"
    );
    let mut v = serde_json::to_value(&s).unwrap();
    v["reward"]["mean"] = serde_json::Value::Null; // what serde_json writes for a NaN mean
    let text = EvalSummary::from_json_str(&v.to_string(), "run/summary.json".as_ref())
        .unwrap_err()
        .to_string();
    assert!(text.contains("run/summary.json"), "{text}");
    // the two counts the report does not show may be absent (hand-written summaries)
    let mut v = serde_json::to_value(&s).unwrap();
    let o = v.as_object_mut().unwrap();
    o.remove("end_position_error_m");
    o.remove("start_redraws");
    let short = EvalSummary::from_json_str(&v.to_string(), "run/summary.json".as_ref()).unwrap();
    assert_eq!((short.start_redraws, short.landed_rate), (0, s.landed_rate));
    let err = EvalSummary::load("no/such/summary.json".as_ref()).unwrap_err();
    assert!(matches!(err, Error::Io { .. }), "{err}");
}

/// Episodes on blocks are binned by their block step (front minus rear height); without blocks
/// there are no bins.
#[test]
fn episodes_on_blocks_are_binned_by_their_block_step() {
    assert!(
        EvalSummary::of(&[report(0, true, 1000.0)])
            .by_block_step
            .is_empty()
    );
    let on = |front: f64, rear: f64, landed: bool| {
        let mut r = report(0, landed, 1000.0);
        r.noise.block_heights_m = [front, front, rear, rear];
        r
    };
    let reports = [
        on(0.0, 0.08, false), // -8 cm
        on(0.01, 0.04, true), // -3 cm
        on(0.03, 0.03, true), // 0
        on(0.05, 0.04, true), // +1 cm
        on(0.09, 0.0, false), // +9 cm
        on(0.07, 0.0, true),  // +7 cm
    ];
    let s = EvalSummary::of(&reports);
    let bins = &s.by_block_step;
    assert_eq!(
        bins.iter().map(|b| b.episodes).collect::<Vec<_>>(),
        [1, 1, 2, 0, 2]
    );
    assert_eq!(
        bins.iter()
            .map(jump_data::BlockStepBin::label)
            .collect::<Vec<_>>(),
        [
            "< -5 cm",
            "-5 to -2 cm",
            "-2 to +2 cm",
            "+2 to +5 cm",
            ">= +5 cm"
        ]
    );
    assert_eq!((bins[0].reward.mean, bins[0].flips), (10.0, 1));
    assert_eq!((bins[4].reward.mean, bins[4].landed_rate), (50.0, 0.5));
    assert_eq!(
        (bins[3].reward, bins[3].landed_rate),
        (Default::default(), 0.0)
    );
    // a per-foot layout: the mean of the front pair minus the mean of the rear pair
    let mut r = report(0, true, 1000.0);
    r.noise.block_heights_m = [0.1, 0.0, 0.02, 0.0];
    assert!((r.noise.block_step_m() - 0.04).abs() < 1e-15);
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("summary.json");
    std::fs::write(&path, serde_json::to_string_pretty(&s).unwrap()).unwrap();
    assert_eq!(EvalSummary::load(&path).unwrap(), s);
}
