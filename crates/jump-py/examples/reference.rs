//! The Rust side of the Python tests: runs the Rust engine directly (jump-env's and
//! motor-limits' own APIs, none of the bindings' code) on inputs written by pytest, and writes
//! what it computed, so the tests can check that the Python package gives the same numbers.
//!
//! ```text
//! cargo run -p jump-py --example reference -- rollout in.json out.json
//! cargo run -p jump-py --example reference -- limits in.json out.json
//! ```
//!
//! `rollout` input: `{"seed", "noise", "limit_mode", "plant_limits" (null or a mode),
//! "hold_seconds", "actions": [[12 floats], ...]}`; output: `{"reset_obs", "steps": [{"obs",
//! "reward", "terminated", "truncated"}], "report"}` (stepping stops at the end of the episode).
//!
//! `limits` input: `{"mode", "params" ("a1" or "a1-lab-gear"), "tau": [[n floats], ...],
//! "qdot": [[n floats], ...]}`; output: `{"tau": [[n floats], ...]}`, each row limited.

use std::path::PathBuf;

use a1_model::Robot;
use anyhow::{Context, Result, bail};
use clap::{Parser, Subcommand};
use jump_env::{EnvSettings, JumpEnv, JumpReference, NoisePreset};
use motor_limits::{LimitMode, MotorModel, MotorParams};
use sac::Env;
use serde::{Deserialize, Serialize};

#[derive(Parser)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// One episode of the jump env.
    Rollout { input: PathBuf, output: PathBuf },
    /// Rows of torques through the motor limits.
    Limits { input: PathBuf, output: PathBuf },
}

#[derive(Deserialize)]
struct RolloutInput {
    seed: u64,
    /// A preset name as `NoisePreset::from_str` takes it (its serde names differ: "blocks5cm").
    noise: String,
    limit_mode: LimitMode,
    plant_limits: Option<LimitMode>,
    hold_seconds: f64,
    actions: Vec<Vec<f64>>,
}

#[derive(Serialize)]
struct StepOutput {
    obs: Vec<f64>,
    reward: f64,
    terminated: bool,
    truncated: bool,
}

#[derive(Serialize)]
struct RolloutOutput {
    reset_obs: Vec<f64>,
    steps: Vec<StepOutput>,
    report: Option<jump_env::EpisodeReport>,
}

#[derive(Deserialize)]
struct LimitsInput {
    mode: LimitMode,
    params: String,
    tau: Vec<Vec<f64>>,
    qdot: Vec<Vec<f64>>,
}

#[derive(Serialize)]
struct LimitsOutput {
    tau: Vec<Vec<f64>>,
}

fn rollout(input: RolloutInput) -> Result<RolloutOutput> {
    let mut settings = EnvSettings {
        noise: input.noise.parse::<NoisePreset>()?.settings(),
        plant_limits: input.plant_limits,
        ..EnvSettings::default()
    };
    settings.controller.limit_mode = input.limit_mode;
    let robot = Robot::a1();
    let reference = JumpReference::hold(&robot, robot.home_pose(), input.hold_seconds);
    let mut env = JumpEnv::new(settings, vec![reference])?;
    let reset_obs = env.reset(input.seed)?;
    let mut steps = Vec::new();
    for action in &input.actions {
        let s = env.step(action)?;
        let done = s.terminated || s.truncated;
        steps.push(StepOutput {
            obs: s.obs,
            reward: s.reward,
            terminated: s.terminated,
            truncated: s.truncated,
        });
        if done {
            break;
        }
    }
    Ok(RolloutOutput {
        reset_obs,
        steps,
        report: env.last_report().cloned(),
    })
}

fn limits(input: LimitsInput) -> Result<LimitsOutput> {
    let params = match input.params.as_str() {
        "a1" => MotorParams::a1(),
        "a1-lab-gear" => MotorParams::a1_lab_gear(),
        other => bail!("unknown motor parameters {other}"),
    };
    let model = MotorModel::new(params)?;
    let mut tau = input.tau;
    if tau.len() != input.qdot.len() {
        bail!(
            "{} torque rows but {} speed rows",
            tau.len(),
            input.qdot.len()
        );
    }
    for (t, w) in tau.iter_mut().zip(&input.qdot) {
        model.apply(input.mode, t, w)?;
    }
    Ok(LimitsOutput { tau })
}

fn main() -> Result<()> {
    let cli = Cli::parse();
    let (input, output, json) = match cli.command {
        Command::Rollout { input, output } => {
            let text = std::fs::read_to_string(&input)
                .with_context(|| format!("reading {}", input.display()))?;
            let out = rollout(serde_json::from_str(&text)?)?;
            (input, output, serde_json::to_string(&out)?)
        }
        Command::Limits { input, output } => {
            let text = std::fs::read_to_string(&input)
                .with_context(|| format!("reading {}", input.display()))?;
            let out = limits(serde_json::from_str(&text)?)?;
            (input, output, serde_json::to_string(&out)?)
        }
    };
    std::fs::write(&output, json)
        .with_context(|| format!("writing {} (input {})", output.display(), input.display()))?;
    Ok(())
}
