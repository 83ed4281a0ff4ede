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
//!
//! `policy-act` input: `{"policy": path of a .sacp file, "observations": [[obs_dim floats],
//! ...]}`; output: `{"actions": [[act_dim floats], ...]}` (`sac::Policy::act`).
//!
//! `random-policy` input: `{"path", "sizes": [obs_dim, .., 2 act_dim], "activation": "tanh" |
//! "relu", "seed", "normalizer": null | {"clip", "observations": [[obs_dim floats], ...]}}`
//! writes a policy file with random weights (`sac::Mlp::new`) and, if asked, a normalizer fed
//! those observations; output: `{}`.

use std::path::PathBuf;

use a1_model::Robot;
use anyhow::{Context, Result, bail};
use clap::{Parser, Subcommand};
use jump_env::{EnvSettings, JumpEnv, JumpReference, NoisePreset};
use motor_limits::{LimitMode, MotorModel, MotorParams};
use sac::{Activation, Env, Mlp, ObsNormalizer, Policy, Rng};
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
    /// Actions of a policy file for rows of observations.
    PolicyAct { input: PathBuf, output: PathBuf },
    /// Writes a policy file with random weights.
    RandomPolicy { input: PathBuf, output: PathBuf },
}

#[derive(Deserialize)]
struct RolloutInput {
    seed: u64,
    /// A preset name (`ideal`, `blocks-10cm`, ...).
    noise: NoisePreset,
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

#[derive(Deserialize)]
struct PolicyActInput {
    policy: PathBuf,
    observations: Vec<Vec<f64>>,
}

#[derive(Serialize)]
struct PolicyActOutput {
    actions: Vec<Vec<f64>>,
}

#[derive(Deserialize)]
struct NormalizerInput {
    clip: f64,
    observations: Vec<Vec<f64>>,
}

#[derive(Deserialize)]
struct RandomPolicyInput {
    path: PathBuf,
    sizes: Vec<usize>,
    activation: Activation,
    seed: u64,
    normalizer: Option<NormalizerInput>,
}

fn policy_act(input: PolicyActInput) -> Result<PolicyActOutput> {
    let policy = Policy::load(&input.policy)
        .with_context(|| format!("reading {}", input.policy.display()))?;
    let actions = input
        .observations
        .iter()
        .map(|o| policy.act(o))
        .collect::<sac::Result<_>>()?;
    Ok(PolicyActOutput { actions })
}

fn random_policy(input: RandomPolicyInput) -> Result<serde_json::Value> {
    let s = &input.sizes;
    if s.len() < 2 || s.contains(&0) || !s[s.len() - 1].is_multiple_of(2) {
        bail!("sizes {s:?}: want [obs_dim, .., 2 act_dim], all positive");
    }
    let actor = Mlp::<f32>::new(s, input.activation, &mut Rng::new(input.seed));
    let normalizer = input.normalizer.map(|n| {
        let mut norm = ObsNormalizer::new(s[0], n.clip);
        for o in &n.observations {
            norm.update(o);
        }
        norm
    });
    Policy::from_parts(actor, s[s.len() - 1] / 2, normalizer)?.save(&input.path)?;
    Ok(serde_json::json!({}))
}

fn rollout(input: RolloutInput) -> Result<RolloutOutput> {
    let mut settings = EnvSettings {
        noise: input.noise.settings(),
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
        Command::PolicyAct { input, output } => {
            let text = std::fs::read_to_string(&input)
                .with_context(|| format!("reading {}", input.display()))?;
            let out = policy_act(serde_json::from_str(&text)?)?;
            (input, output, serde_json::to_string(&out)?)
        }
        Command::RandomPolicy { input, output } => {
            let text = std::fs::read_to_string(&input)
                .with_context(|| format!("reading {}", input.display()))?;
            let out = random_policy(serde_json::from_str(&text)?)?;
            (input, output, serde_json::to_string(&out)?)
        }
    };
    std::fs::write(&output, json)
        .with_context(|| format!("writing {} (input {})", output.display(), input.display()))?;
    Ok(())
}
