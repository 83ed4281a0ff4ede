//! The measured-log format: the committed fixtures in `tests/fixtures/logs/` (repo root), error
//! messages that name the line and column, skip-and-count, and the atomic round trip.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::PathBuf;

use model_gap::Error;
use model_gap::log::{ReadOptions, log_to_string, parse_log, read_log, write_log};

fn fixture(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../tests/fixtures/logs")
        .join(name)
}

fn strict(name: &str) -> Result<model_gap::log::LoadedLog, Error> {
    read_log(fixture(name), &ReadOptions::default())
}

#[test]
fn good_fixture_loads_with_all_fields() {
    let l = strict("good.csv").unwrap();
    assert_eq!(l.schema_version, 1);
    assert_eq!(l.log.len(), 8);
    assert!(l.skipped.is_empty());
    assert_eq!(
        l.log.meta.get("source").map(String::as_str),
        Some("hand-made fixture")
    );
    let s = &l.log.samples[1];
    assert!((s.time_s - 0.001).abs() < 1e-12);
    assert!((s.base_pos_m[2] - 0.27).abs() < 1e-12);
    assert_eq!(s.foot_contact, Some([true; 4]));
    assert!((s.tau_cmd_nm[2] - (-2.0 + 0.2)).abs() < 1e-9);
    assert!((l.log.median_dt_s().unwrap() - 0.001).abs() < 1e-9);
}

#[test]
fn unknown_schema_version_is_named() {
    let e = strict("unknown_schema.csv").unwrap_err();
    assert!(
        matches!(e, Error::UnknownSchemaVersion { ref found, .. } if found == "7"),
        "{e}"
    );
    assert!(e.to_string().contains("line 1"), "{e}");
}

#[test]
fn missing_column_is_named() {
    let e = strict("missing_column.csv").unwrap_err();
    assert!(
        matches!(e, Error::MissingColumn { line: 3, ref column } if column == "base_z_m"),
        "{e}"
    );
}

#[test]
fn wrong_joint_count_is_reported() {
    let e = strict("wrong_joint_count.csv").unwrap_err();
    assert!(
        matches!(
            e,
            Error::JointCount {
                found: 11,
                quantity: "q",
                ..
            }
        ),
        "{e}"
    );
}

#[test]
fn wrong_unit_is_reported_with_the_expected_name() {
    let e = strict("wrong_unit.csv").unwrap_err();
    match &e {
        Error::WrongUnit {
            column, expected, ..
        } => {
            assert_eq!(column, "q_FR_thigh_deg");
            assert_eq!(expected, "q_FR_thigh_rad");
        }
        _ => panic!("{e}"),
    }
}

#[test]
fn nan_names_line_and_column() {
    let e = strict("nan.csv").unwrap_err();
    assert!(
        matches!(e, Error::NonFinite { line: 7, ref column, .. } if column == "qd_FL_calf_rad_s"),
        "{e}"
    );
    let msg = e.to_string();
    assert!(
        msg.contains("line 7") && msg.contains("qd_FL_calf_rad_s"),
        "{msg}"
    );
}

#[test]
fn non_monotonic_time_names_the_line() {
    let e = strict("non_monotonic_time.csv").unwrap_err();
    assert!(matches!(e, Error::NonMonotonicTime { line: 9, .. }), "{e}");
}

#[test]
fn corrupt_rows_fail_strictly_and_are_skipped_and_counted_on_request() {
    let e = strict("corrupt_rows.csv").unwrap_err();
    assert!(
        matches!(e, Error::Parse { line: 6, ref column, .. } if column == "tau_cmd_RR_hip_nm"),
        "{e}"
    );
    let opts = ReadOptions {
        skip_corrupt_rows: true,
        ..ReadOptions::default()
    };
    let l = read_log(fixture("corrupt_rows.csv"), &opts).unwrap();
    assert_eq!(l.log.len(), 6);
    assert_eq!(
        l.skipped.iter().map(|s| s.line).collect::<Vec<_>>(),
        vec![6, 10]
    );
    assert!(
        l.skipped[1].reason.contains("expected"),
        "{}",
        l.skipped[1].reason
    );
    let tight = ReadOptions {
        skip_corrupt_rows: true,
        max_skipped_rows: 1,
        ..ReadOptions::default()
    };
    assert!(matches!(
        read_log(fixture("corrupt_rows.csv"), &tight).unwrap_err(),
        Error::TooManyCorruptRows {
            skipped: 2,
            max: 1,
            ..
        }
    ));
}

#[test]
fn degrees_in_a_radian_column_are_implausible() {
    let text = std::fs::read_to_string(fixture("good.csv")).unwrap();
    let mut lines: Vec<String> = text.lines().map(str::to_owned).collect();
    let mut f: Vec<String> = lines[4].split(',').map(str::to_owned).collect();
    f[2] = "51.5".into(); // q_FR_thigh in degrees
    lines[4] = f.join(",");
    let e = parse_log(&lines.join("\n"), &ReadOptions::default()).unwrap_err();
    assert!(
        matches!(e, Error::Implausible { line: 5, ref column, .. } if column == "q_FR_thigh_rad"),
        "{e}"
    );
}

#[test]
fn missing_schema_line_and_unknown_column() {
    let text = std::fs::read_to_string(fixture("good.csv")).unwrap();
    let no_schema: String = text.lines().skip(1).collect::<Vec<_>>().join("\n");
    assert!(matches!(
        parse_log(&no_schema, &ReadOptions::default()).unwrap_err(),
        Error::MissingSchemaLine { .. }
    ));
    let typo = text.replacen("gyro_z_rad_s", "gyro_zz_rad_s", 1);
    let e = parse_log(&typo, &ReadOptions::default()).unwrap_err();
    assert!(
        matches!(e, Error::MissingColumn { ref column, .. } | Error::UnknownColumn { ref column, .. } if column.contains("gyro_z")),
        "{e}"
    );
    let extra = text.replacen("contact_RL", "contact_RL,x_note", 1);
    let extra: String = extra
        .lines()
        .enumerate()
        .map(|(i, l)| {
            if i >= 3 {
                format!("{l},42")
            } else {
                l.to_owned()
            }
        })
        .collect::<Vec<_>>()
        .join("\n");
    assert_eq!(
        parse_log(&extra, &ReadOptions::default())
            .unwrap()
            .log
            .len(),
        8
    );
}

#[test]
fn round_trip_is_exact_and_atomic() {
    let l = strict("good.csv").unwrap();
    let dir = tempfile::tempdir().unwrap();
    let p = dir.path().join("out.csv");
    write_log(&l.log, &p).unwrap();
    let back = read_log(&p, &ReadOptions::default()).unwrap();
    assert_eq!(back.log, l.log);
    assert_eq!(
        log_to_string(&back.log),
        std::fs::read_to_string(&p).unwrap()
    );
    // No temporary file is left behind.
    let names: Vec<_> = std::fs::read_dir(dir.path())
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(names.len(), 1);
}
