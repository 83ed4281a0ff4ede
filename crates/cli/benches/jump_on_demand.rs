//! `jumpctl jump` from command to report: the wall time of the whole process (start, planning
//! with the interior point, MuJoCo set-up, the tracked episode, the files and the picture) for
//! a flat 0.6 m jump and for a goal between the library's (0.65 m onto 0.15 m), `--repeats`
//! times each, alternated; prints each one's median and the planning time the command reports.
//!
//! `cargo bench -p cli --features mujoco --bench jump_on_demand [-- --repeats 5]` (needs
//! libmujoco on LD_LIBRARY_PATH). Target: under 2 s for the flat 0.6 m jump.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::print_stdout)]

use std::process::Command;
use std::time::Instant;

fn repeats() -> usize {
    let args: Vec<String> = std::env::args().collect();
    args.iter()
        .position(|a| a == "--repeats")
        .and_then(|i| args.get(i + 1))
        .map_or(5, |v| v.parse().expect("a whole number"))
        .max(1)
}

/// Seconds of one `jumpctl jump` and the planning seconds it printed.
fn once(x: &str, z: &str, out: &std::path::Path) -> (f64, f64) {
    let t0 = Instant::now();
    let o = Command::new(env!("CARGO_BIN_EXE_jumpctl"))
        .current_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/../.."))
        .args(["jump", "--x", x, "--z", z, "--out"])
        .arg(out)
        .output()
        .unwrap();
    let wall = t0.elapsed().as_secs_f64();
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        o.status.success(),
        "{stdout}{}",
        String::from_utf8_lossy(&o.stderr)
    );
    // "planned ... (0.21 s)" is the first line
    let planned = stdout
        .lines()
        .next()
        .and_then(|l| l.rsplit('(').next())
        .and_then(|s| s.trim_end_matches(" s)").parse().ok())
        .unwrap_or(f64::NAN);
    (wall, planned)
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let n = repeats();
    let tmp = tempfile::tempdir().unwrap();
    let goals = [("0.6", "0.0"), ("0.65", "0.15")];
    let mut wall = vec![Vec::new(); goals.len()];
    let mut plan = vec![Vec::new(); goals.len()];
    for _ in 0..n {
        for (k, (x, z)) in goals.iter().enumerate() {
            let (w, p) = once(x, z, &tmp.path().join(k.to_string()));
            wall[k].push(w);
            plan[k].push(p);
        }
    }
    for (k, (x, z)) in goals.iter().enumerate() {
        println!(
            "x {x} m, z {z} m: median {:.2} s from command to report (planning {:.2} s), {n} runs",
            median(wall[k].clone()),
            median(plan[k].clone())
        );
    }
}
