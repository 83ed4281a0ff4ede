//! Issue 23 through the binary: `jumpctl gap` gives the same verdict whatever the order of
//! `--measured` (with a window budget below the logs' windows, `--max-windows`), and a log
//! recorded on a stand (`jumpctl record --fixed-base`) is compared as such.
//! `cargo test -p cli --features mujoco --test issue_23_gap_cli`.
#![cfg(feature = "mujoco")]
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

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

/// The result lines of `jumpctl gap` (everything but the timing line).
fn verdict(s: &str) -> Vec<String> {
    s.lines()
        .filter(|l| !l.starts_with("report "))
        .map(str::to_owned)
        .collect()
}

#[test]
fn the_order_of_measured_logs_does_not_change_the_verdict() {
    let dir = tempfile::tempdir().unwrap();
    let mut logs = Vec::new();
    for (seed, secs) in [("21", "2.0"), ("22", "1.5"), ("23", "1.5")] {
        let log = dir.path().join(format!("sweep{seed}.csv"));
        ok(&jumpctl(&[
            "record",
            "--out",
            p(&log),
            "--duration-s",
            secs,
            "--seed",
            seed,
            "--plant-effect",
            "joint-damping=0.5",
        ]));
        logs.push(log);
    }
    let run = |order: [usize; 3], out: &str| {
        let out = dir.path().join(out);
        let s = ok(&jumpctl(&[
            "gap",
            "--measured",
            p(&logs[order[0]]),
            p(&logs[order[1]]),
            p(&logs[order[2]]),
            "--max-windows",
            "24",
            "--out",
            p(&out),
        ]));
        let report = std::fs::read_to_string(out.join("report.md")).unwrap();
        (s, report)
    };
    let (a, report) = run([0, 1, 2], "gap_a");
    let (b, _) = run([2, 0, 1], "gap_b");
    assert!(a.contains("identified joint-damping"), "{a}");
    assert_eq!(verdict(&a), verdict(&b));
    // 24 of the logs' windows, and which of them identified the damping.
    assert!(report.contains("shooting windows"), "{report}");
    assert!(report.contains("- joint-damping: t = "), "{report}");
}

#[test]
fn a_log_recorded_on_a_stand_is_compared_with_the_base_fixed() {
    let dir = tempfile::tempdir().unwrap();
    let log = dir.path().join("stand.csv");
    ok(&jumpctl(&[
        "record",
        "--out",
        p(&log),
        "--fixed-base",
        "--duration-s",
        "2.5",
        "--seed",
        "12",
        "--plant-effect",
        "joint-friction=1.0",
    ]));
    let text = std::fs::read_to_string(&log).unwrap();
    assert!(text.lines().any(|l| l == "# base=fixed"));
    let s = ok(&jumpctl(&[
        "gap",
        "--measured",
        p(&log),
        "--out",
        p(&dir.path().join("gap")),
    ]));
    let line = s
        .lines()
        .find(|l| l.starts_with("identified joint-friction = "))
        .unwrap_or_else(|| panic!("{s}"));
    let value: f64 = line["identified joint-friction = ".len()..]
        .split_whitespace()
        .next()
        .unwrap()
        .parse()
        .unwrap();
    assert!((value - 1.0).abs() <= 0.2, "{line}");
    let o = jumpctl(&[
        "record",
        "--out",
        p(&dir.path().join("jump.csv")),
        "--fixed-base",
        "--protocol",
        "jump",
    ]);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("--fixed-base"));
}
