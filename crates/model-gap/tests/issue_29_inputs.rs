//! Issue 29, points 3 and 6 in the library: a shooting window that does not fit the log is a
//! clear error (never a panic, never a meaningless verdict), gzip-compressed logs are read, a
//! recording's duration and a payload have physical ranges.
//! `cargo test -p model-gap --test issue_29_inputs`.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use std::io::Write;

use a1_model::Robot;
use model_gap::compare::{CompareSettings, Prepared};
use model_gap::log::{MeasuredLog, ReadOptions, Sample, log_to_string, read_log, write_log};
use model_gap::{
    EffectKind, Effects, Error, GapSettings, Overlay, Plant, RecordSettings, analyze, record,
    record_on,
};
use sim_mujoco::{Payload, Scene, SceneSettings};

/// `seconds` of the A1 standing still, logged at 1 kHz (no simulation needed).
fn still_log(seconds: f64) -> MeasuredLog {
    let q = Robot::a1().home_pose();
    let rows = (seconds * 1000.0).round() as usize;
    MeasuredLog {
        samples: (0..rows)
            .map(|k| Sample::at_rest(k as f64 * 0.001, [0.0, 0.0, 0.27], q))
            .collect(),
        ..MeasuredLog::default()
    }
}

fn compare_with_window(window_s: f64) -> CompareSettings {
    CompareSettings {
        window_s,
        ..CompareSettings::default()
    }
}

/// The message of a `WindowDoesNotFit` error, after checking the variant and its fields.
fn window_error(e: Error, window_s: f64) -> String {
    let text = e.to_string();
    match &e {
        Error::WindowDoesNotFit {
            setting,
            value_s,
            rows,
            rate_hz,
            ..
        } => {
            assert_eq!(*setting, "window_s", "{text}");
            assert_eq!(*value_s, window_s, "{text}");
            assert_eq!(*rows, 2000, "{text}");
            assert!((rate_hz - 1000.0).abs() < 1e-6, "{text}");
        }
        other => panic!("expected WindowDoesNotFit, got {other:?}"),
    }
    // The message names the window, the log's duration, rows and rate.
    for part in ["window_s", "1.999 s", "2000 rows", "1000.0 Hz"] {
        assert!(text.contains(part), "{part:?} missing from: {text}");
    }
    text
}

#[test]
fn a_window_longer_than_the_log_is_an_error_not_a_panic() {
    let log = still_log(2.0);
    let text = window_error(
        Prepared::new(&log, &compare_with_window(1e19)).unwrap_err(),
        1e19,
    );
    assert!(text.contains("longer than the log"), "{text}");
    // Longer than half the log: too short for two windows, said as such.
    let text = window_error(
        Prepared::new(&log, &compare_with_window(1.5)).unwrap_err(),
        1.5,
    );
    assert!(text.contains("too short for two windows"), "{text}");
    // The whole workflow returns the error too.
    let settings = GapSettings {
        compare: compare_with_window(1e19),
        ..GapSettings::default()
    };
    let text = window_error(analyze(&log, &settings).unwrap_err(), 1e19);
    assert!(text.contains("longer than the log"), "{text}");
}

#[test]
fn a_window_shorter_than_two_rows_or_the_compare_interval_is_an_error() {
    let log = still_log(2.0);
    let text = window_error(
        Prepared::new(&log, &compare_with_window(1e-9)).unwrap_err(),
        1e-9,
    );
    assert!(text.contains("at least 2 rows"), "{text}");
    // 3 rows, but a sample compared only every 5 ms: no sample inside a window.
    let text = window_error(
        Prepared::new(&log, &compare_with_window(0.003)).unwrap_err(),
        0.003,
    );
    assert!(text.contains("sample_interval_s"), "{text}");
    // Other lengths longer than the log are named too.
    let settings = CompareSettings {
        smoothing_half_width_s: 1e300,
        ..CompareSettings::default()
    };
    let text = Prepared::new(&log, &settings).unwrap_err().to_string();
    assert!(text.contains("smoothing_half_width_s"), "{text}");
    // The default window still fits.
    Prepared::new(&log, &CompareSettings::default()).unwrap();
}

#[test]
fn a_gzip_compressed_log_is_read_like_the_plain_one() {
    let dir = tempfile::tempdir().unwrap();
    let mut log = still_log(0.05);
    log.samples[3].q_rad[4] += 0.01;
    let plain = dir.path().join("run.csv");
    write_log(&log, &plain).unwrap();
    let gz = dir.path().join("run.csv.gz");
    let mut enc = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::default());
    enc.write_all(log_to_string(&log).as_bytes()).unwrap();
    std::fs::write(&gz, enc.finish().unwrap()).unwrap();
    let a = read_log(&plain, &ReadOptions::default()).unwrap();
    let b = read_log(&gz, &ReadOptions::default()).unwrap();
    assert_eq!(a, b);
    assert_eq!(b.log.samples.len(), 50);

    // A small file that decompresses beyond the limit (a gzip bomb) is refused once the limit
    // is reached, as is a plain log larger than it.
    let mut enc = flate2::write::GzEncoder::new(Vec::new(), flate2::Compression::best());
    enc.write_all(&vec![b'0'; 1 << 20]).unwrap();
    let compressed = enc.finish().unwrap();
    let bomb = dir.path().join("bomb.csv.gz");
    std::fs::write(&bomb, &compressed).unwrap();
    // a limit above the compressed file's size, far below what it expands to
    let limit = 2 * compressed.len() as u64;
    let plain_len = std::fs::metadata(&plain).unwrap().len();
    assert!(limit < plain_len && limit < 1 << 20, "{limit} {plain_len}");
    let limited = ReadOptions {
        max_bytes: limit,
        ..ReadOptions::default()
    };
    let text = read_log(&bomb, &limited).unwrap_err().to_string();
    assert!(
        text.contains("bomb.csv.gz")
            && text.contains(&format!("decompresses to more than {limit} bytes")),
        "{text}"
    );
    let text = read_log(&plain, &limited).unwrap_err().to_string();
    assert!(
        text.contains(&format!("is more than {limit} bytes")),
        "{text}"
    );

    // A truncated gzip stream names the file and the decompression.
    let bytes = std::fs::read(&gz).unwrap();
    let cut = dir.path().join("cut.csv.gz");
    std::fs::write(&cut, &bytes[..bytes.len() / 2]).unwrap();
    let text = read_log(&cut, &ReadOptions::default())
        .unwrap_err()
        .to_string();
    assert!(
        text.contains("cut.csv.gz") && text.contains("gzip"),
        "{text}"
    );
    // Other binary data: not UTF-8, with the line.
    let bin = dir.path().join("run.csv.xz");
    std::fs::write(
        &bin,
        b"# jumpctl-measured-log schema_version=1\n\xfd7zXZ\x00",
    )
    .unwrap();
    let text = read_log(&bin, &ReadOptions::default())
        .unwrap_err()
        .to_string();
    assert!(
        text.contains("line 2") && text.contains("not valid UTF-8"),
        "{text}"
    );
}

#[test]
fn a_recording_needs_a_finite_positive_bounded_duration() {
    let plant = Plant::new(&SceneSettings::default(), &Effects::nominal()).unwrap();
    for d in [f64::NAN, -5.0, 0.0, f64::INFINITY, 1e6] {
        let settings = RecordSettings {
            duration_s: d,
            ..RecordSettings::default()
        };
        for e in [
            record_on(&settings, &plant).unwrap_err(),
            record(&settings, &Effects::nominal()).unwrap_err(),
        ] {
            let text = e.to_string();
            assert!(
                matches!(
                    e,
                    Error::InvalidSetting {
                        field: "duration_s",
                        ..
                    }
                ),
                "{text}"
            );
            assert!(
                text.contains(&format!("{d} s")) && text.contains("600 s"),
                "{text}"
            );
        }
    }
}

#[test]
fn a_payload_outside_its_physical_range_is_refused() {
    // As an effect (the plant, an overlay file).
    let e = Plant::new(
        &SceneSettings::default(),
        &Effects::single(EffectKind::Payload, 1e7),
    )
    .unwrap_err();
    let text = e.to_string();
    assert!(matches!(e, Error::EffectSpec { .. }), "{text}");
    assert!(
        text.contains("payload=10000000") && text.contains("[0, 10] kg"),
        "{text}"
    );
    let dir = tempfile::tempdir().unwrap();
    let good = Overlay::new(
        "a1",
        &SceneSettings::default(),
        &Effects::single(EffectKind::Payload, 1.5),
        "test",
    );
    let toml_text = toml::to_string(&good).unwrap();
    assert!(toml_text.contains("payload = 1.5"), "{toml_text}");
    let path = dir.path().join("model-overlay.toml");
    std::fs::write(&path, toml_text.replace("payload = 1.5", "payload = 1e7")).unwrap();
    let text = Overlay::load(&path).unwrap_err().to_string();
    assert!(text.contains("[0, 10] kg"), "{text}");
    // As a scene's point mass.
    let scene = SceneSettings {
        payload: Some(Payload {
            mass_kg: 1e7,
            pos_trunk_m: [0.0; 3],
        }),
        ..SceneSettings::default()
    };
    let text = Scene::a1(&scene).unwrap_err().to_string();
    assert!(
        text.contains("payload") && text.contains("20] kg"),
        "{text}"
    );
    // In range, both load.
    Plant::new(
        &SceneSettings::default(),
        &Effects::single(EffectKind::Payload, 10.0),
    )
    .unwrap();
}
