//! `jumpctl eval` end to end (simulator build): a reference filter, traces that agree with the
//! episode table, a model overlay from `jumpctl gap`, and clear errors.
#![cfg(feature = "mujoco")]
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::Path;
use std::process::Command;

fn jumpctl() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_jumpctl"));
    c.current_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/../.."));
    c
}

fn eval(out: &Path, extra: &[&str]) -> std::process::Output {
    jumpctl()
        .args([
            "eval",
            "--reference",
            "jump_x0.60_z0.00",
            "--episodes",
            "2",
            "--threads",
            "1",
        ])
        .arg("--out")
        .arg(out)
        .args(extra)
        .output()
        .unwrap()
}

/// Trains the run of `config` into `run` (a tiny one: the tests' configs set a few steps).
fn train(config: &Path, run: &Path) -> std::path::PathBuf {
    let o = jumpctl()
        .args(["train", "--config"])
        .arg(config)
        .arg("--out")
        .arg(run)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    run.to_path_buf()
}

fn rewards(out: &Path) -> Vec<f64> {
    let text = std::fs::read_to_string(out.join("episodes.csv")).unwrap();
    text.lines()
        .skip(1)
        .map(|l| l.split(',').nth(2).unwrap().parse().unwrap())
        .collect()
}

#[test]
fn traces_match_the_episode_table() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("e");
    let o = eval(&out, &["--traces", "2", "--noise", "blocks-5cm"]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let r = rewards(&out);
    assert_eq!(r.len(), 2);
    for (k, reward) in r.iter().enumerate() {
        let meta: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(out.join(format!("traces/episode_{k}.json"))).unwrap(),
        )
        .unwrap();
        assert_eq!(meta["reference"], "jump_x0.60_z0.00");
        assert_eq!(meta["policy"], "feedforward");
        assert_eq!(meta["report"]["reward"].as_f64().unwrap(), *reward);
        let csv = std::fs::read_to_string(out.join(format!("traces/episode_{k}.csv"))).unwrap();
        assert!(
            csv.lines().count() > 1000,
            "a jump is more than 1 s of ticks"
        );
    }
}

#[test]
fn an_unknown_reference_names_the_known_ones() {
    let dir = tempfile::tempdir().unwrap();
    let o = jumpctl()
        .args(["eval", "--reference", "jump_x9", "--episodes", "1", "--out"])
        .arg(dir.path())
        .output()
        .unwrap();
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("jump_x9") && err.contains("jump_x0.60_z0.00"),
        "{err}"
    );
}

#[test]
fn a_model_overlay_changes_the_simulated_robot_and_unsupported_effects_are_named() {
    let dir = tempfile::tempdir().unwrap();
    let write = |name: &str, effects: &str| {
        let p = dir.path().join(name);
        std::fs::write(
            &p,
            format!("schema_version = 1\nsource = \"test\"\n[effects]\n{effects}\n[scene]\n"),
        )
        .unwrap();
        p
    };
    let nominal = dir.path().join("nominal");
    assert!(eval(&nominal, &[]).status.success());
    // Heavy joint damping (2 N m s/rad against the URDF's 0.01) slows the push-off.
    let damped = write("damped.toml", "joint-damping = 2.0");
    let out = dir.path().join("damped");
    let o = eval(&out, &["--model-overlay", damped.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(String::from_utf8_lossy(&o.stderr).contains("JointDamping"));
    assert_ne!(rewards(&out), rewards(&nominal));
    // Actuator effects act on the plant: a 20 ms delay and a weak motor change the episodes.
    let slow = write("slow.toml", "actuation-delay = 0.02\nmotor-strength = 0.7");
    let out_slow = dir.path().join("slow");
    let o = eval(&out_slow, &["--model-overlay", slow.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("ActuationDelay") && err.contains("MotorStrength"),
        "{err}"
    );
    assert_ne!(rewards(&out_slow), rewards(&nominal));
    // A plant-only test effect is not representable by the env: an error naming it, or a
    // warning with --partial-overlay.
    let delay = write(
        "offset.toml",
        "fr-calf-torque-offset = 1.0\njoint-damping = 2.0",
    );
    let o = eval(
        &dir.path().join("d1"),
        &["--model-overlay", delay.to_str().unwrap()],
    );
    assert!(!o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("FrCalfTorqueOffset") && err.contains("--partial-overlay"),
        "{err}"
    );
    let d2 = dir.path().join("d2");
    let o = eval(
        &d2,
        &[
            "--model-overlay",
            delay.to_str().unwrap(),
            "--partial-overlay",
        ],
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(rewards(&d2), rewards(&out));
}

/// Largest |foot offset| in a trace file (m).
fn largest_offset(trace_csv: &Path) -> f64 {
    let text = std::fs::read_to_string(trace_csv).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let cols: Vec<usize> = (0..header.len())
        .filter(|&i| header[i].starts_with("offset_"))
        .collect();
    assert_eq!(cols.len(), 12, "{header:?}");
    let mut m: f64 = 0.0;
    for l in lines {
        let v: Vec<&str> = l.split(',').collect();
        for &c in &cols {
            m = m.max(v[c].parse::<f64>().unwrap().abs());
        }
    }
    m
}

/// A run whose config names no `gains` but sets its own joint gains in
/// `[jump.env.controller.joint]` is evaluated with those gains (the label prints them), and
/// `--gains` still overrides them.
#[test]
fn a_run_keeps_its_own_joint_gains_unless_told_otherwise() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = dir.path().join("own-gains.toml");
    std::fs::write(
        &cfg,
        "seed = 2\nenv = \"jump\"\n[jump]\nnoise = \"ideal\"\n\
         [jump.env.controller.joint]\nkp_nm_per_rad = 200.0\nkd_nm_s_per_rad = 2.5\n\
         [sac]\nhidden_sizes = [16, 16]\n\
         [train]\ntotal_steps = 30\neval_every_steps = 0\ncheckpoint_every_steps = 1000\n",
    )
    .unwrap();
    let run = train(&cfg, &dir.path().join("run"));
    let eval_run = |name: &str, extra: &[&str]| {
        let out = dir.path().join(name);
        let o = jumpctl()
            .args(["eval", "--run"])
            .arg(&run)
            .args(["--reference", "jump_x0.60_z0.00", "--episodes", "1"])
            .args(["--threads", "1", "--out"])
            .arg(&out)
            .args(extra)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        (
            String::from_utf8_lossy(&o.stdout).into_owned(),
            rewards(&out)[0],
        )
    };
    let (own, own_reward) = eval_run("own", &[]);
    assert!(
        own.contains("kp_nm_per_rad: 200.0") && own.contains("kd_nm_s_per_rad: 2.5"),
        "{own}"
    );
    let (low, low_reward) = eval_run("low", &["--gains", "low"]);
    assert!(low.contains("gains Low"), "{low}");
    assert_ne!(own_reward, low_reward);
}

#[test]
fn a_run_is_evaluated_on_its_own_environment() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = dir.path().join("tiny.toml");
    // Two episodes, no learning: the policy is the initial one, whose offsets spread over the
    // whole (here 1 cm) bound.
    std::fs::write(
        &cfg,
        "seed = 1\nenv = \"jump\"\n[jump]\nnoise = \"blocks-5cm\"\n[jump.env]\nramp_offsets = true\n\
         [jump.env.controller]\nmax_offset_m = 0.01\nlimit_mode = \"voltage\"\n[sac]\nhidden_sizes = [16, 16]\n\
         [train]\ntotal_steps = 60\neval_every_steps = 0\ncheckpoint_every_steps = 1000\n",
    )
    .unwrap();
    let run = train(&cfg, &dir.path().join("run"));
    let out = dir.path().join("e");
    let o = jumpctl()
        .args(["eval", "--run"])
        .arg(&run)
        .args(["--reference", "jump_x0.60_z0.00", "--episodes", "1"])
        .args(["--threads", "1", "--traces", "1", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(stdout.contains("noise blocks-5cm"), "{stdout}");
    assert!(stdout.contains("limits voltage |"), "{stdout}");
    let m = largest_offset(&out.join("traces/episode_0.csv"));
    assert!(
        m > 0.0 && m <= 0.01 + 1e-12,
        "largest offset {m} m, bound 0.01 m"
    );
    // The same as the policy file with the run's environment given by hand: --env-settings now
    // keeps the file's controller fields other than the gains and limits (the offset bound
    // was lost before) ...
    let policy = run.join("policy.sacp");
    let by_hand = |env_toml: &str, name: &str| {
        let env = dir.path().join(format!("{name}.toml"));
        std::fs::write(&env, env_toml).unwrap();
        let o = dir.path().join(name);
        let st = eval(
            &o,
            &[
                "--policy",
                policy.to_str().unwrap(),
                "--env-settings",
                env.to_str().unwrap(),
                "--noise",
                "blocks-5cm",
                "--limits",
                "voltage",
            ],
        );
        assert!(
            st.status.success(),
            "{}",
            String::from_utf8_lossy(&st.stderr)
        );
        rewards(&o)[0]
    };
    let own = by_hand(
        "ramp_offsets = true\n[controller]\nmax_offset_m = 0.01\n",
        "same",
    );
    assert_eq!(own, rewards(&out)[0]);
    // ... and without the run's bound and ramp the episode is another one.
    let other = by_hand("ramp_offsets = false\n", "default");
    assert_ne!(other, own);
    // --run and --policy are exclusive.
    let o = jumpctl()
        .args(["eval", "--run"])
        .arg(&run)
        .args(["--policy", "feedforward"])
        .output()
        .unwrap();
    assert!(!o.status.success());
}
