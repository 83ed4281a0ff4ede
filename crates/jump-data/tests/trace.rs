//! Trace files: what [`EpisodeTrace::write`] produces reads back, sidecars of both schema
//! versions load, others and malformed ones are refused with the file and the field named.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::Path;

use a1_model::PlanarPose;
use jump_data::{
    Block, EpisodeTrace, Error, NoiseSample, Platform, TRACE_SCHEMA_VERSION,
    TRACE_SCHEMA_VERSIONS_READ, TraceLimits, TraceMeta, TracePhase, TraceRow, trace_csv_header,
};
use motor_limits::LimitMode;

fn meta() -> TraceMeta {
    TraceMeta {
        schema_version: TRACE_SCHEMA_VERSION,
        robot: "a1".into(),
        reference: "jump_x0.60_z0.20".into(),
        seed: 3,
        policy: "feedforward".into(),
        noise: NoiseSample::NONE,
        blocks: vec![Block::new([0.2, -0.13], 0.06)],
        platform: Some(Platform::new(0.5, 0.2)),
        goal: PlanarPose {
            x_m: 0.6,
            z_m: 0.2,
            pitch_rad: 0.0,
        },
        flight_start_s: 0.84,
        landing_start_s: 1.2,
        limits: TraceLimits {
            mode: LimitMode::VoltageAndPower,
            plant_mode: None,
            torque_limit_nm: 33.5,
            battery_voltage_v: 21.5,
            battery_power_w: 1290.0,
        },
        report: None,
    }
}

fn row(t_s: f64) -> TraceRow {
    TraceRow {
        t_s,
        phase: TracePhase::Contact,
        base_pos_m: [0.0, 0.0, 0.27],
        base_quat_wxyz: [1.0, 0.0, 0.0, 0.0],
        base_rpy_rad: [0.0; 3],
        q_rad: [0.1; 12],
        qdot_rad_s: [0.0; 12],
        tau_requested_nm: [1.0; 12],
        tau_commanded_nm: [1.0; 12],
        tau_applied_nm: [1.0; 12],
        voltage_v: [2.0; 12],
        power_commanded_w: 10.0,
        power_applied_w: 10.0,
        contact: [true; 4],
        offsets_m: [0.0; 12],
        foot_pos_m: [[0.0; 3]; 4],
        foot_force_n: [[0.0, 0.0, 30.0]; 4],
    }
}

#[test]
fn a_written_trace_reads_back() {
    let dir = tempfile::tempdir().unwrap();
    let trace = EpisodeTrace {
        meta: meta(),
        rows: vec![row(0.001), row(0.002)],
    };
    let csv = trace.write(dir.path(), 4).unwrap();
    assert_eq!(csv, dir.path().join("episode_4.csv"));
    let back = TraceMeta::load(&TraceMeta::path_of(&csv)).unwrap();
    assert_eq!(back, trace.meta);
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next().unwrap(), trace_csv_header().join(","));
    assert!(
        lines
            .next()
            .unwrap()
            .starts_with("0.001,contact,0,0,0.27,1,")
    );
    assert_eq!(lines.count(), 1);
}

#[test]
fn sidecars_of_both_versions_load_and_others_are_refused() {
    let path = Path::new("episode_0.json");
    assert_eq!(TRACE_SCHEMA_VERSIONS_READ, [1, 2]);
    let mut v = serde_json::to_value(meta()).unwrap();
    for version in TRACE_SCHEMA_VERSIONS_READ {
        v["schema_version"] = version.into();
        let m = TraceMeta::from_json_str(&v.to_string(), path).unwrap();
        assert_eq!(m.schema_version, version);
    }
    // a sidecar without the policy (empty) and with keys this build does not know
    let mut old = v.clone();
    old.as_object_mut().unwrap().remove("policy");
    old["written_by"] = "a later build".into();
    assert_eq!(
        TraceMeta::from_json_str(&old.to_string(), path)
            .unwrap()
            .policy,
        ""
    );
    v["schema_version"] = 3.into();
    let err = TraceMeta::from_json_str(&v.to_string(), path).unwrap_err();
    assert!(
        matches!(err, Error::UnknownTraceVersion { found: 3, .. }),
        "{err}"
    );
    assert!(err.to_string().contains("episode_0.json"), "{err}");

    let mut v = serde_json::to_value(meta()).unwrap();
    v["limits"]
        .as_object_mut()
        .unwrap()
        .remove("battery_power_w");
    let err = TraceMeta::from_json_str(&v.to_string(), path)
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("episode_0.json") && err.contains("missing field `battery_power_w`"),
        "{err}"
    );
    let err = TraceMeta::load(Path::new("no/such/episode_0.json")).unwrap_err();
    assert!(matches!(err, Error::Io { .. }), "{err}");
}
