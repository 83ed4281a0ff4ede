//! Logs made differently from our default recordings: another rate (500 and 250 Hz, the
//! simulator substepping with the command held), no optional columns, more noise, a jump
//! instead of the sweep, written to CSV and read back; long logs capped by `max_windows`.
//! The slow jump case is ignored; run it with
//! `cargo test --release -p model-gap --test generality -- --ignored --nocapture`.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use model_gap::compare::{CompareSettings, Prepared};
use model_gap::log::{ReadOptions, read_log, write_log};
use model_gap::{
    EffectKind, Effects, Outcome, Protocol, RecordSettings, SensorNoise, record, record_jump,
};

#[test]
fn lengths_follow_the_log_rate_and_long_logs_are_capped() {
    let log = record(
        &RecordSettings {
            duration_s: 2.0,
            log_rate_hz: 250.0,
            ..RecordSettings::default()
        },
        &Effects::nominal(),
    )
    .unwrap();
    assert_eq!(log.len(), 501);
    let prep = Prepared::new(&log, &CompareSettings::default()).unwrap();
    assert_eq!(prep.substeps, 4, "4 ms rows are simulated in 1 ms steps");
    assert!((prep.sim_timestep_s() - 0.001).abs() < 1e-12);
    assert_eq!(prep.windows[0].steps, 25, "0.1 s windows at 250 Hz");
    assert_eq!(prep.sample_every, 1);
    assert_eq!(prep.smoothing_half_width, 2);
    let capped = Prepared::new(
        &log,
        &CompareSettings {
            max_windows: 6,
            ..CompareSettings::default()
        },
    )
    .unwrap();
    assert_eq!(capped.windows.len(), 6);
    assert!(capped.windows_available > 6, "{}", capped.windows_available);
    // Chosen by content (issue 23: `model_gap::selection`), not a regular grid: the window
    // with the highest motor voltage demand is kept, and the choice is not the log's start
    // (measured: rows 52-327 of 501).
    let starts: Vec<usize> = capped.windows.iter().map(|w| w.start).collect();
    let first = capped.windows.first().unwrap();
    let last = capped.windows.last().unwrap();
    assert!(last.start - first.start > log.len() / 2, "{starts:?}");
    let all = Prepared::new(
        &log,
        &CompareSettings {
            max_windows: 1000,
            ..CompareSettings::default()
        },
    )
    .unwrap();
    let robot = a1_model::Robot::a1();
    let peak = all
        .windows
        .iter()
        .max_by(|a, b| {
            let v = |w: &model_gap::compare::Window| {
                model_gap::selection::excitation(
                    &log.samples,
                    w.start,
                    w.steps,
                    &robot,
                    &motor_limits::MotorParams::a1(),
                )
                .peak_voltage_v
            };
            v(a).total_cmp(&v(b))
        })
        .unwrap();
    assert!(
        starts.contains(&peak.start),
        "{} not in {starts:?}",
        peak.start
    );
    assert_eq!(capped.window_indices(true).len(), 3);
}

#[test]
fn noise_only_at_500_hz_without_contacts_is_not_an_effect() {
    let log = record(
        &RecordSettings {
            duration_s: 2.5,
            log_rate_hz: 500.0,
            log_contacts: false,
            noise: SensorNoise::scaled(2.0),
            seed: 31,
            ..RecordSettings::default()
        },
        &Effects::nominal(),
    )
    .unwrap();
    assert!(!log.has_contacts());
    let a = common::analyze_and_print("", &log);
    assert_eq!(a.log_summary.sim_substeps, 2);
    assert!(!a.log_summary.has_contacts);
    assert_eq!(a.outcome, Outcome::NoSignificantEffect);
}

#[test]
#[ignore = "slow: run with --ignored (see the file's doc)"]
fn jump_at_500_hz_without_contacts_with_more_noise_names_the_motor_strength() {
    let settings = RecordSettings {
        protocol: Protocol::Jump,
        log_rate_hz: 500.0,
        log_contacts: false,
        noise: SensorNoise::scaled(2.5),
        seed: 41,
        ..RecordSettings::default()
    };
    let log = record_jump(
        &settings,
        &common::jump_reference("jump_x0.60_z0.00"),
        &Effects::parse("motor-strength=0.85").unwrap(),
    )
    .unwrap();
    // Through the file format, as an independent user's log would come.
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("jump500.csv");
    write_log(&log, &path).unwrap();
    let text = std::fs::read_to_string(&path).unwrap();
    let header = text.lines().find(|l| l.starts_with("time_s")).unwrap();
    assert!(!header.contains("contact_"), "{header}");
    let back = read_log(&path, &ReadOptions::default()).unwrap().log;
    let a = common::analyze_and_print(
        "motor-strength=0.85 (jump, 500 Hz, no contacts, 2.5x noise)",
        &back,
    );
    common::assert_alone(&a, EffectKind::MotorStrength, 0.85);
}

/// A log written by a writer of its own (not `write_log`), as another program would from the
/// documented format only: the columns in another order (torques first, the base state before
/// the joints, the joints in reverse order, contacts left out), 7 significant digits in
/// exponent notation, other metadata lines, an extra `x_` column; and an effect at a magnitude no other test uses (an 8 ms actuation
/// delay). Slow; run with `--ignored` (see the file's doc).
#[test]
#[ignore = "slow: run with --ignored (see the file's doc)"]
fn a_log_from_an_independent_writer_with_another_magnitude_is_read_and_named() {
    let log = record(
        &RecordSettings {
            duration_s: 3.0,
            seed: 17,
            ..RecordSettings::default()
        },
        &Effects::parse("actuation-delay=0.008").unwrap(),
    )
    .unwrap();
    let legs = ["FR", "FL", "RR", "RL"];
    let joints: Vec<String> = legs
        .iter()
        .flat_map(|l| ["hip", "thigh", "calf"].map(|j| format!("{l}_{j}")))
        .collect();
    let mut cols: Vec<String> = vec!["x_sequence".into(), "time_s".into()];
    cols.extend(joints.iter().map(|j| format!("tau_cmd_{j}_nm")));
    cols.extend(["gyro_x_rad_s", "gyro_y_rad_s", "gyro_z_rad_s"].map(String::from));
    cols.extend(["quat_w", "quat_x", "quat_y", "quat_z"].map(String::from));
    cols.extend(["base_x_m", "base_y_m", "base_z_m"].map(String::from));
    cols.extend(["vel_x_m_s", "vel_y_m_s", "vel_z_m_s"].map(String::from));
    cols.extend(joints.iter().rev().map(|j| format!("qd_{j}_rad_s")));
    cols.extend(joints.iter().rev().map(|j| format!("q_{j}_rad")));
    let mut text = String::from(
        "# jumpctl-measured-log schema_version=1\n# source=another writer\n# robot=a1\n",
    );
    text.push_str(&cols.join(","));
    text.push('\n');
    let g = |v: f64| format!("{v:.6e}");
    for (k, s) in log.samples.iter().enumerate() {
        let mut row: Vec<String> = vec![k.to_string(), format!("{:.4}", s.time_s)];
        row.extend(s.tau_cmd_nm.iter().map(|&v| g(v)));
        row.extend(s.base_ang_vel_rad_s.iter().map(|&v| g(v)));
        row.extend(s.base_quat_wxyz.iter().map(|&v| g(v)));
        row.extend(s.base_pos_m.iter().map(|&v| g(v)));
        row.extend(s.base_lin_vel_m_s.iter().map(|&v| g(v)));
        row.extend(s.qd_rad_s.iter().rev().map(|&v| g(v)));
        row.extend(s.q_rad.iter().rev().map(|&v| g(v)));
        text.push_str(&row.join(","));
        text.push('\n');
    }
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("other.csv");
    std::fs::write(&path, text).unwrap();
    let loaded = read_log(&path, &ReadOptions::default()).unwrap();
    assert_eq!(loaded.log.len(), log.len());
    assert!(!loaded.log.has_contacts());
    let a = common::analyze_and_print("actuation-delay=0.008 (independent writer)", &loaded.log);
    common::assert_alone(&a, EffectKind::ActuationDelay, 0.008);
}
