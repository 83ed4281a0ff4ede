//! `jumpctl record` and `jumpctl gap` end to end (needs libmujoco: run with
//! `cargo test -p cli --features mujoco --test gap_cli`).
#![cfg(feature = "mujoco")]
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::Path;
use std::process::{Command, Output};

fn jumpctl(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_jumpctl"))
        .args(args)
        .output()
        .unwrap()
}

fn ok(o: &Output) -> String {
    let out = String::from_utf8_lossy(&o.stdout).into_owned();
    assert!(
        o.status.success(),
        "{out}\n{}",
        String::from_utf8_lossy(&o.stderr)
    );
    out
}

fn p(path: &Path) -> &str {
    path.to_str().unwrap()
}

const JUMP_0_5: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/../../assets/trajectories/jump_x0.50_z0.00.json"
);

/// The report of `jumpctl gap` in `dir` names `effect` (outcome and table), the overlay holds
/// it, and the PNG plots exist and are PNG files.
fn assert_report_names(dir: &Path, effect: &str) {
    let report = std::fs::read_to_string(dir.join("report.md")).unwrap();
    assert!(
        report.contains(&format!("Missing effect(s) identified: **{effect}**")),
        "{report}"
    );
    let overlay = std::fs::read_to_string(dir.join("model-overlay.toml")).unwrap();
    assert!(overlay.contains(effect), "{overlay}");
    for png in ["gap_per_window.png", "gap_by_joint.png", "candidates.png"] {
        let bytes = std::fs::read(dir.join(png)).unwrap();
        assert!(bytes.starts_with(b"\x89PNG"), "{png}");
        assert!(report.contains(png), "{png} not in the report");
    }
}

/// `jumpctl eval` of one episode of the 0.5 m flat jump, optionally with a model overlay;
/// returns stdout and stderr.
fn eval(out: &Path, overlay: Option<&Path>) -> String {
    let traj_dir = Path::new(JUMP_0_5).parent().unwrap();
    let mut args = vec![
        "eval",
        "--episodes",
        "1",
        "--threads",
        "1",
        "--trajectories",
        p(traj_dir),
        "--reference",
        "jump_x0.50_z0.00",
        "--out",
        p(out),
    ];
    if let Some(o) = overlay {
        args.extend(["--model-overlay", p(o)]);
    }
    let o = jumpctl(&args);
    let text = ok(&o);
    format!("{text}\n{}", String::from_utf8_lossy(&o.stderr))
}

fn summary_max_peak_voltage(out: &Path) -> f64 {
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    s["max_peak_voltage_v"].as_f64().unwrap()
}

#[test]
fn record_then_gap_names_the_effect_and_the_overlay_closes_the_gap() {
    let dir = tempfile::tempdir().unwrap();
    let log = dir.path().join("damped.csv");
    ok(&jumpctl(&[
        "record",
        "--out",
        p(&log),
        "--duration-s",
        "2.5",
        "--seed",
        "11",
        "--plant-effect",
        "joint-damping=0.5",
    ]));
    let out1 = dir.path().join("gap1");
    let s = ok(&jumpctl(&["gap", "--measured", p(&log), "--out", p(&out1)]));
    assert!(s.contains("identified joint-damping"), "{s}");
    let overlay = out1.join("model-overlay.toml");
    assert_report_names(&out1, "joint-damping");
    // `jumpctl eval` takes the corrected model: the damping goes into the env's scene.
    let e = eval(&dir.path().join("eval"), Some(overlay.as_path()));
    assert!(e.contains("applied [JointDamping]"), "{e}");
    // Starting from the overlay, nothing is missing any more.
    let out2 = dir.path().join("gap2");
    let s = ok(&jumpctl(&[
        "gap",
        "--measured",
        p(&log),
        "--out",
        p(&out2),
        "--model-overlay",
        p(&overlay),
    ]));
    assert!(s.contains("no significant missing effect"), "{s}");
}

#[test]
fn record_jump_needs_a_trajectory_and_writes_the_chosen_rate_and_columns() {
    let dir = tempfile::tempdir().unwrap();
    let log = dir.path().join("jump.csv");
    let o = jumpctl(&["record", "--protocol", "jump", "--out", p(&log)]);
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("--trajectory"), "{err}");

    let traj = JUMP_0_5;
    ok(&jumpctl(&[
        "record",
        "--protocol",
        "jump",
        "--trajectory",
        traj,
        "--rate-hz",
        "500",
        "--no-contacts",
        "--landing-hold-s",
        "0.3",
        "--controller-limits",
        "voltage-and-power",
        "--out",
        p(&log),
    ]));
    let text = std::fs::read_to_string(&log).unwrap();
    let header = text.lines().find(|l| l.starts_with("time_s")).unwrap();
    assert!(!header.contains("contact_"), "{header}");
    assert!(text.contains("# protocol=jump"), "{}", &text[..300]);
    assert!(
        text.contains("# controller_limit_mode=voltage-and-power")
            && text.contains("# trajectory=jump_x0.50_z0.00"),
        "{}",
        &text[..600]
    );
    let rows: Vec<&str> = text
        .lines()
        .filter(|l| !l.starts_with('#'))
        .skip(1)
        .collect();
    // 0.2 s lead-in (100 rows), the 1.2 s trajectory (601 rows, both ends), 0.3 s hold
    // (150 rows) and the final state, at 500 Hz.
    assert_eq!(rows.len(), 852);
    let t1: f64 = rows[1].split(',').next().unwrap().parse().unwrap();
    assert!((t1 - 0.002).abs() < 1e-9, "{t1}");
}

/// The whole workflow on a realistic battery fault: three 0.5 m jumps recorded on a plant whose
/// battery sags to 17.2 V while the controller believes the A1's 21.5 V; `jumpctl gap` names
/// the voltage limit (report, overlay, plots); `jumpctl eval` with the overlay then keeps every
/// motor within the identified voltage, which it does not without it. Slow in debug: run with
/// `cargo test --release -p cli --features mujoco --test gap_cli -- --ignored`.
#[test]
#[ignore = "slow (about 1-2 min in release): run with --ignored"]
fn record_jumps_gap_names_the_voltage_limit_and_eval_uses_it() {
    let dir = tempfile::tempdir().unwrap();
    let log = dir.path().join("sagging.csv");
    let s = ok(&jumpctl(&[
        "record",
        "--protocol",
        "jump",
        "--trajectory",
        JUMP_0_5,
        "--jumps",
        "3",
        "--controller-limits",
        "voltage-and-power",
        "--seed",
        "5",
        "--plant-effect",
        "voltage-limit=17.2",
        "--out",
        p(&log),
    ]));
    assert!(s.contains("voltage-limit=17.2"), "{s}");
    let out = dir.path().join("gap");
    let s = ok(&jumpctl(&["gap", "--measured", p(&log), "--out", p(&out)]));
    assert!(s.contains("identified voltage-limit"), "{s}");
    assert_report_names(&out, "voltage-limit");
    let a: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("analysis.json")).unwrap()).unwrap();
    let v = a["identified"][0]["value"].as_f64().unwrap();
    assert!((v - 17.2).abs() <= 0.2 * 17.2, "{v}");

    let nominal = dir.path().join("eval-nominal");
    eval(&nominal, None);
    let corrected = dir.path().join("eval-corrected");
    let e = eval(&corrected, Some(out.join("model-overlay.toml").as_path()));
    assert!(e.contains("VoltageLimit"), "{e}");
    let (v0, v1) = (
        summary_max_peak_voltage(&nominal),
        summary_max_peak_voltage(&corrected),
    );
    assert!(v0 > v + 0.5, "nominal peak {v0} V vs identified {v} V");
    assert!(v1 <= v + 0.05, "corrected peak {v1} V vs identified {v} V");
}
