//! The `jumpctl` binary end to end (no simulator needed).
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::process::Command;

fn jumpctl() -> Command {
    Command::new(env!("CARGO_BIN_EXE_jumpctl"))
}

#[test]
fn train_writes_a_run_folder_and_resume_continues_it() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = dir.path().join("p.toml");
    let write_cfg = |steps: u64| {
        std::fs::write(
            &cfg,
            format!(
                "seed = 3\nenv = \"pendulum\"\n[sac]\nhidden_sizes = [32, 32]\nlearning_starts = 200\n\
                 [train]\ntotal_steps = {steps}\neval_every_steps = 0\ncheckpoint_every_steps = 200\n"
            ),
        )
        .unwrap();
    };
    write_cfg(400);
    let out = dir.path().join("run");
    let st = jumpctl()
        .args(["train", "--config"])
        .arg(&cfg)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert!(
        st.status.success(),
        "{}",
        String::from_utf8_lossy(&st.stderr)
    );
    for f in [
        "config.toml",
        "run.json",
        "episodes.csv",
        "checkpoint.sac",
        "policy.sacp",
    ] {
        assert!(out.join(f).exists(), "{f} missing");
    }
    let episodes = |p: &std::path::Path| {
        std::fs::read_to_string(p.join("episodes.csv"))
            .unwrap()
            .lines()
            .count()
    };
    let before = episodes(&out);
    write_cfg(800);
    let st = jumpctl()
        .args(["train", "--resume", "--config"])
        .arg(&cfg)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert!(
        st.status.success(),
        "{}",
        String::from_utf8_lossy(&st.stderr)
    );
    let stdout = String::from_utf8_lossy(&st.stdout);
    assert!(stdout.contains("done: 800 steps"), "{stdout}");
    assert!(episodes(&out) > before, "resume appended no episodes");
}

#[test]
fn a_bad_config_is_a_clear_error() {
    let dir = tempfile::tempdir().unwrap();
    let cfg = dir.path().join("bad.toml");
    std::fs::write(&cfg, "seed = 1\n[sac]\nlearning_rat = 0.1\n").unwrap();
    let st = jumpctl()
        .args(["train", "--config"])
        .arg(&cfg)
        .output()
        .unwrap();
    assert!(!st.status.success());
    let err = String::from_utf8_lossy(&st.stderr);
    assert!(
        err.contains("bad.toml") && err.contains("learning_rat"),
        "{err}"
    );
    let st = jumpctl()
        .args(["train", "--config", "/nonexistent/x.toml"])
        .output()
        .unwrap();
    assert!(!st.status.success());
    assert!(String::from_utf8_lossy(&st.stderr).contains("/nonexistent/x.toml"));
}

#[test]
fn trajopt_with_the_interior_point_writes_a_converged_jump_file() {
    let dir = tempfile::tempdir().unwrap();
    let out = jumpctl()
        .args([
            "trajopt",
            "--x",
            "0.6",
            "--z",
            "0.0",
            "--method",
            "interior-point",
            "--out",
        ])
        .arg(dir.path())
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{stdout}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(stdout.contains("Converged"), "{stdout}");
    // the flag reached the solver's settings: the note names the method and the interior
    // point's own acceleration weight (jump_trajopt::library_settings)
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("method InteriorPoint"), "{stderr}");
    assert!(
        stderr.contains("joint-acceleration weight 0.0000001"),
        "{stderr}"
    );
    let text = std::fs::read_to_string(dir.path().join("jump_x0.60_z0.00.json")).unwrap();
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    assert!(v["schema_version"].as_u64().is_some(), "no schema_version");
    // an unknown method is refused before any work, naming the allowed values
    let out = jumpctl()
        .args(["trajopt", "--x", "0.6", "--method", "newton", "--out"])
        .arg(dir.path())
        .output()
        .unwrap();
    assert!(!out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("interior-point"), "{err}");
}
