//! Two robots through the same commands (simulator build): the A1 and the Go1 folders each
//! stand, plan a jump, track it and take a short training run with `--robot DIR` and nothing
//! else robot-specific; a trajectory or a policy of one robot is refused for the other, with
//! a message naming both.
#![cfg(feature = "mujoco")]
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::Path;
use std::process::{Command, Output};

fn jumpctl() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_jumpctl"));
    c.current_dir(concat!(env!("CARGO_MANIFEST_DIR"), "/../.."));
    c
}

fn ok(o: &Output) -> String {
    let stdout = String::from_utf8_lossy(&o.stdout).into_owned();
    assert!(
        o.status.success(),
        "{stdout}{}",
        String::from_utf8_lossy(&o.stderr)
    );
    stdout
}

fn refused(o: &Output) -> String {
    assert!(
        !o.status.success(),
        "{}",
        String::from_utf8_lossy(&o.stdout)
    );
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// `(robot folder, name, a library goal x in m, nominal standing height in m)`.
const ROBOTS: [(&str, &str, f64, f64); 2] = [
    ("assets/a1", "a1", 0.6, 0.4 * 0.621_609_968_270_664_4 + 0.02),
    (
        "assets/go1",
        "go1",
        0.5,
        0.426 * 0.621_609_968_270_664_4 + 0.02,
    ),
];

/// Stand, plan, track, train: the same code path for each robot.
fn stand_plan_track_train(dir: &str, name: &str, x_m: f64, height_m: f64, tmp: &Path) {
    // stand: the robot's own stand pose and nominal height (cos 0.9 = 0.6216...)
    let out = ok(&jumpctl()
        .args(["stand", "--robot", dir, "--seconds", "0.5"])
        .output()
        .unwrap());
    assert!(out.starts_with(&format!("{name} standing")), "{out}");
    let last = out.lines().last().unwrap();
    let final_m: f64 = last.split_whitespace().nth(3).unwrap().parse().unwrap();
    assert!(
        (final_m - height_m).abs() < 0.006,
        "{name}: {last} vs {height_m}"
    );

    // plan one library jump with the interior point; the file records the robot
    let lib = tmp.join(format!("{name}-lib"));
    let out = ok(&jumpctl()
        .args(["trajopt", "--robot", dir, "--method", "interior-point"])
        .args(["--x", &x_m.to_string(), "--out"])
        .arg(&lib)
        .output()
        .unwrap());
    assert!(out.contains("Converged"), "{out}");
    let file = lib.join(format!("jump_x{x_m:.2}_z0.00.json"));
    let traj = jump_trajopt::JumpTrajectory::load(&file).unwrap();
    assert_eq!(traj.robot.as_deref(), Some(name));

    // track it once under ideal conditions with the feed-forward controller
    let eval = tmp.join(format!("{name}-eval"));
    ok(&jumpctl()
        .args(["eval", "--robot", dir, "--episodes", "1", "--threads", "1"])
        .arg("--trajectories")
        .arg(&lib)
        .arg("--out")
        .arg(&eval)
        .output()
        .unwrap());
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(eval.join("summary.json")).unwrap()).unwrap();
    let reward = summary["reward"]["mean"].as_f64().unwrap();
    assert!(reward > 90.0, "{name}: feed-forward reward {reward}");
    // and it comes to rest within 5 cm and 10 degrees of the goal (the robot's landing gains)
    let landed = summary["landed_rate"].as_f64().unwrap();
    assert_eq!(landed, 1.0, "{name}: landed {landed}");

    // a short training run; its policy records the robot
    let cfg = tmp.join(format!("{name}-train.toml"));
    std::fs::write(
        &cfg,
        format!(
            "seed = 1\nenv = \"jump\"\n[jump]\nnoise = \"ideal\"\ntrajectories = {:?}\n\
             [sac]\nhidden_sizes = [16, 16]\nlearning_starts = 40\nbatch_size = 16\n\
             [train]\ntotal_steps = 60\neval_every_steps = 0\ncheckpoint_every_steps = 1000\n",
            lib.display().to_string()
        ),
    )
    .unwrap();
    let run = tmp.join(format!("{name}-run"));
    ok(&jumpctl()
        .args(["train", "--robot", dir, "--config"])
        .arg(&cfg)
        .arg("--out")
        .arg(&run)
        .output()
        .unwrap());
    let policy = sac::Policy::load(&run.join(sac::POLICY_FILE)).unwrap();
    assert_eq!(policy.env_id(), format!("jump/{name}"));
    let recorded = std::fs::read_to_string(run.join("config.toml")).unwrap();
    assert!(
        recorded.contains(&format!("robot = \"{dir}\"")),
        "{recorded}"
    );
}

#[test]
fn the_a1_and_the_go1_stand_plan_track_and_train_through_the_same_commands() {
    let tmp = tempfile::tempdir().unwrap();
    for (dir, name, x, h) in ROBOTS {
        stand_plan_track_train(dir, name, x, h, tmp.path());
    }
    // each robot's files are refused for the other, naming both robots
    for ((dir, name, ..), (_, other, x, _)) in [(ROBOTS[0], ROBOTS[1]), (ROBOTS[1], ROBOTS[0])] {
        let err = refused(
            &jumpctl()
                .args(["eval", "--robot", dir, "--episodes", "1", "--trajectories"])
                .arg(tmp.path().join(format!("{other}-lib")))
                .output()
                .unwrap(),
        );
        assert!(
            err.contains(&format!(
                "jump_x{x:.2}_z0.00.json is for robot `{other}`, not for robot `{name}`"
            )),
            "{err}"
        );
        let err = refused(
            &jumpctl()
                .args(["eval", "--robot", dir, "--episodes", "1", "--policy"])
                .arg(
                    tmp.path()
                        .join(format!("{other}-run"))
                        .join(sac::POLICY_FILE),
                )
                .output()
                .unwrap(),
        );
        assert!(
            err.contains(&format!(
                "made for environment `jump/{other}`, not for `jump/{name}`"
            )),
            "{err}"
        );
    }
    // a run of one robot does not resume on the other
    let err = refused(
        &jumpctl()
            .args(["train", "--robot", "assets/go1", "--resume", "--out"])
            .arg(tmp.path().join("a1-run"))
            .output()
            .unwrap(),
    );
    assert!(err.contains("trains robot `a1`, not robot `go1`"), "{err}");
}

/// The committed A1 policies record their robot, so the Go1 refuses them.
#[test]
fn a_committed_a1_policy_is_refused_for_the_go1() {
    let err = refused(
        &jumpctl()
            .args(["eval", "--robot", "assets/go1", "--episodes", "1"])
            .args(["--policy", "assets/policies/blocks-10cm-low.sacp"])
            .output()
            .unwrap(),
    );
    assert!(
        err.contains("blocks-10cm-low.sacp: made for environment `jump/a1`, not for `jump/go1`"),
        "{err}"
    );
}

/// `jumpctl eval --robot assets/go1 --episodes 1 --threads 1 <extra> --out <out>`.
fn eval_go1_once(extra: &[&std::ffi::OsStr], out: &Path) -> String {
    ok(&jumpctl()
        .args(["eval", "--robot", "assets/go1", "--episodes", "1"])
        .args(["--threads", "1"])
        .args(extra)
        .arg("--out")
        .arg(out)
        .output()
        .unwrap())
}

/// `--env-settings` is merged over the robot's defaults: a file naming only the landing hold's
/// length (its default) leaves the Go1's episode unchanged, motor and landing gains included.
#[test]
fn env_settings_keep_the_robots_own_defaults() {
    let tmp = tempfile::tempdir().unwrap();
    let file = tmp.path().join("env.toml");
    std::fs::write(&file, "[landing]\nsettle_s = 0.5\n").unwrap();
    let summary = |extra: &[&std::ffi::OsStr], out: &str| -> serde_json::Value {
        let out = tmp.path().join(out);
        eval_go1_once(extra, &out);
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap()
    };
    let plain = summary(&[], "plain");
    let with = summary(&["--env-settings".as_ref(), file.as_os_str()], "with");
    for key in [
        "reward",
        "post_hold_score",
        "landing_error_m",
        "peak_power_w",
    ] {
        assert_eq!(plain[key], with[key], "{key}");
    }
    assert_eq!(with["landed_rate"].as_f64(), Some(1.0));
}

/// `jumpctl render` draws a Go1 trace and trajectory with `--robot assets/go1` and refuses them
/// for the A1, naming both robots.
#[test]
fn render_draws_the_robot_of_the_trace_and_refuses_another() {
    let tmp = tempfile::tempdir().unwrap();
    let eval = tmp.path().join("eval");
    eval_go1_once(&["--traces".as_ref(), "1".as_ref()], &eval);
    let trace = eval.join("traces").join("episode_0.csv");
    let small = [
        "--frames", "3", "--width", "96", "--height", "64", "--fps", "10",
    ];
    let out = ok(&jumpctl()
        .args(["render", "--robot", "assets/go1", "--trace"])
        .arg(&trace)
        .args(small)
        .arg("--out")
        .arg(tmp.path().join("go1-pics"))
        .output()
        .unwrap());
    assert!(out.contains("strip.png"), "{out}");
    let err = refused(
        &jumpctl()
            .args(["render", "--trace"])
            .arg(&trace)
            .args(small)
            .arg("--out")
            .arg(tmp.path().join("a1-pics"))
            .output()
            .unwrap(),
    );
    assert!(
        err.contains("recorded on robot `go1`, not on robot `a1`"),
        "{err}"
    );
    let err = refused(
        &jumpctl()
            .args([
                "render",
                "--trajectory",
                "assets/go1/trajectories/jump_x0.50_z0.00.json",
            ])
            .args(small)
            .arg("--out")
            .arg(tmp.path().join("a1-traj"))
            .output()
            .unwrap(),
    );
    assert!(
        err.contains("is for robot `go1`, not for robot `a1`"),
        "{err}"
    );
}

/// A broken robot folder is an error naming the file and the field, not a crash.
#[test]
fn a_broken_robot_folder_is_refused_by_field() {
    let tmp = tempfile::tempdir().unwrap();
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/go1");
    for f in ["go1.urdf", "robot.toml"] {
        std::fs::copy(root.join(f), tmp.path().join(f)).unwrap();
    }
    let toml = std::fs::read_to_string(tmp.path().join("robot.toml")).unwrap();
    std::fs::write(
        tmp.path().join("robot.toml"),
        toml.replace("torque_limit_nm = 23.7", "torque_limit_nm = 33.5"),
    )
    .unwrap();
    let err = refused(
        &jumpctl()
            .args(["stand", "--seconds", "0.1", "--robot"])
            .arg(tmp.path())
            .output()
            .unwrap(),
    );
    assert!(
        err.contains("`motor.torque_limit_nm` is 33.5 N m, above the URDF's effort limit 23.7 N m"),
        "{err}"
    );
}

/// The gap workflow on the Go1: a recorded jump log records its robot, `jumpctl gap` on the Go1
/// names and fits the hidden motor weakness, and the A1 refuses the log.
#[test]
fn the_gap_workflow_runs_on_the_go1_and_refuses_its_log_for_the_a1() {
    let tmp = tempfile::tempdir().unwrap();
    let log = tmp.path().join("go1.csv");
    ok(&jumpctl()
        .args(["record", "--robot", "assets/go1", "--protocol", "jump"])
        .args([
            "--trajectory",
            "assets/go1/trajectories/jump_x0.50_z0.00.json",
        ])
        .args([
            "--jumps",
            "2",
            "--plant-effect",
            "motor-strength=0.85",
            "--out",
        ])
        .arg(&log)
        .output()
        .unwrap());
    let text = std::fs::read_to_string(&log).unwrap();
    assert!(
        text.lines().any(|l| l == "# robot=go1"),
        "the log names its robot"
    );
    let err = refused(
        &jumpctl()
            .args(["gap", "--measured"])
            .arg(&log)
            .arg("--out")
            .arg(tmp.path().join("a1-gap"))
            .output()
            .unwrap(),
    );
    assert!(
        err.contains("recorded on robot `go1`, not on robot `a1`"),
        "{err}"
    );
    let out = ok(&jumpctl()
        .args([
            "gap",
            "--robot",
            "assets/go1",
            "--max-windows",
            "40",
            "--measured",
        ])
        .arg(&log)
        .arg("--out")
        .arg(tmp.path().join("go1-gap"))
        .output()
        .unwrap());
    let line = out
        .lines()
        .find(|l| l.starts_with("identified motor-strength"))
        .unwrap_or_else(|| panic!("{out}"));
    let value: f64 = line.split_whitespace().nth(3).unwrap().parse().unwrap();
    assert!((value - 0.85).abs() < 0.01, "{line}");

    // the corrected model records its robot: the Go1 takes it, the A1 refuses it
    let overlay = tmp.path().join("go1-gap").join("model-overlay.toml");
    let o = model_gap::Overlay::load(&overlay).unwrap();
    assert_eq!(o.robot, "go1");
    ok(&jumpctl()
        .args([
            "eval",
            "--robot",
            "assets/go1",
            "--episodes",
            "1",
            "--threads",
            "1",
        ])
        .arg("--model-overlay")
        .arg(&overlay)
        .arg("--out")
        .arg(tmp.path().join("go1-corrected"))
        .output()
        .unwrap());
    let err = refused(
        &jumpctl()
            .args(["eval", "--episodes", "1", "--model-overlay"])
            .arg(&overlay)
            .output()
            .unwrap(),
    );
    assert!(
        err.contains("corrects robot `go1`, not robot `a1`"),
        "{err}"
    );
}
