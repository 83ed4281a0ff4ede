//! `jumpctl eval`: the feed-forward baseline (or a trained policy) over seeded episodes of the
//! jump library, with a summary table, a CSV of every episode and a JSON summary.

use std::fmt::Write as _;
use std::path::PathBuf;

use anyhow::Context;
use indicatif::{ProgressBar, ProgressStyle};
use jump_control::GainPreset;
use jump_env::{
    ActionSource, EnvSettings, EvalSummary, FeedForward, JumpEnv, NoisePreset, evaluate,
    load_library_skipping, run_episode,
};
use motor_limits::LimitMode;

use crate::commands::fs::write_atomic;

/// Arguments of `jumpctl eval`.
#[derive(clap::Args, Debug)]
pub(crate) struct EvalArgs {
    /// `feedforward` for the baseline, or the path of an exported policy (`policy.sacp`).
    #[arg(long, default_value = "feedforward", conflicts_with = "run")]
    policy: String,
    /// A training run folder (`jumpctl train --out`): its `policy.sacp` on the environment of
    /// its resolved `config.toml` (offset bound, ramping, scene, ...), and, unless given here,
    /// its noise, gains, controller limit mode and trajectory folder. The plant limits still
    /// come from `--plant-limits`.
    #[arg(long, conflicts_with = "env_settings")]
    run: Option<PathBuf>,
    /// Noise preset: ideal, blocks-5cm, blocks-10cm, blocks-5cm-per-foot, blocks-10cm-per-foot,
    /// front-block-6cm [default: ideal, or the run's].
    #[arg(long)]
    noise: Option<NoisePreset>,
    /// Joint gains: high (Kp 300, Kd 3) or low (Kp 100, Kd 2) [default: high, or the run's].
    #[arg(long)]
    gains: Option<GainPreset>,
    /// Motor limits of the controller: saturate, voltage, voltage-and-power [default:
    /// voltage-and-power, or the run's].
    #[arg(long)]
    limits: Option<LimitMode>,
    /// Make the simulated motors obey these limits as physics (saturate, voltage,
    /// voltage-and-power).
    #[arg(long)]
    plant_limits: Option<LimitMode>,
    /// Episodes (at least 1).
    #[arg(long, default_value_t = 100)]
    episodes: usize,
    /// First episode seed (episode i uses seed + i).
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Worker threads.
    #[arg(long, default_value_t = 2)]
    threads: usize,
    /// Folder of trajectory files [default: the run's, or the robot's library; the A1's
    /// assets/trajectories].
    #[arg(long)]
    trajectories: Option<PathBuf>,
    /// Track non-converged trajectories whose constraint violation (max norm) is at most this
    /// (a number >= 0).
    #[arg(long, default_value_t = jump_env::MAX_ACCEPTED_VIOLATION)]
    max_violation: f64,
    /// Environment settings (TOML, fields of `jump_env::EnvSettings`, e.g.
    /// `[scene]\nground_solref = [0.005, 1.0]`) merged over the robot's defaults (its motor,
    /// gains and landing gains); the controller gains and limit mode, the noise and the plant
    /// limits always come from the flags above.
    #[arg(long)]
    env_settings: Option<PathBuf>,
    /// A corrected model from `jumpctl gap` (`overlay.toml`): its effects are applied to the
    /// simulated robot (and identified battery limits to the controller and the plant).
    #[arg(long)]
    model_overlay: Option<PathBuf>,
    /// With `--model-overlay`: leave out effects the env cannot represent (with a warning)
    /// instead of stopping.
    #[arg(long)]
    partial_overlay: bool,
    /// Only these references (names as in the files, e.g. `jump_x0.60_z0.20`; repeatable).
    #[arg(long = "reference")]
    references: Vec<String>,
    /// Also write per-tick traces of the first N episodes into `<out>/traces/`
    /// (format: docs/trace-format.md).
    #[arg(long, default_value_t = 0)]
    traces: usize,
    /// Output folder for episodes.csv and summary.json.
    #[arg(long)]
    out: Option<PathBuf>,
}

/// What `--run` brings: the run's robot, environment, noise preset, gains and trajectory folder.
struct RunDefaults {
    robot: a1_model::RobotFolder,
    env: EnvSettings,
    noise: Option<NoisePreset>,
    gains: Option<GainPreset>,
    trajectories: PathBuf,
}

fn run_defaults(dir: &std::path::Path, robot_arg: &super::Robot) -> anyhow::Result<RunDefaults> {
    let path = dir.join("config.toml");
    let cfg = crate::commands::train::load_config(&path)
        .with_context(|| format!("--run {}: reading the run's config", dir.display()))?;
    let robot = crate::commands::train::run_robot(&cfg, robot_arg)
        .with_context(|| format!("--run {}: the run's robot", dir.display()))?;
    let env = crate::commands::train::jump_env_settings(&cfg, &robot)
        .with_context(|| format!("--run {}: the run's environment", path.display()))?;
    let (noise, gains) = crate::commands::train::jump_presets(&cfg)
        .with_context(|| format!("--run {}: the run's [jump] presets", path.display()))?;
    let trajectories = crate::commands::train::run_trajectories(&cfg, &robot);
    Ok(RunDefaults {
        robot,
        env,
        noise,
        gains,
        trajectories,
    })
}

pub(crate) fn run(args: &EvalArgs, robot_arg: &super::Robot) -> anyhow::Result<()> {
    // Refused before anything is read or written: an evaluation of no episode would write an
    // empty summary.
    anyhow::ensure!(
        args.episodes >= 1,
        "--episodes {}: evaluate at least one episode",
        args.episodes
    );
    anyhow::ensure!(
        args.episodes <= sac::MAX_EVAL_EPISODES,
        "--episodes {}: at most {} episodes per evaluation",
        args.episodes,
        sac::MAX_EVAL_EPISODES
    );
    anyhow::ensure!(
        args.max_violation >= 0.0,
        "--max-violation {}: must be a number >= 0 (a constraint violation, max norm)",
        args.max_violation
    );
    let from_run = args
        .run
        .as_deref()
        .map(|d| run_defaults(d, robot_arg))
        .transpose()?;
    let folder = match &from_run {
        Some(r) => r.robot.clone(),
        None => robot_arg.load()?,
    };
    let noise = args
        .noise
        .or_else(|| from_run.as_ref().and_then(|r| r.noise))
        .unwrap_or(NoisePreset::Ideal);
    // A run without `gains` in [jump] keeps the joint gains of its own [jump.env.controller].
    let run_keeps_its_gains = from_run.as_ref().is_some_and(|r| r.gains.is_none());
    let gains = args
        .gains
        .or_else(|| from_run.as_ref().and_then(|r| r.gains))
        .unwrap_or(GainPreset::High);
    let trajectories = args
        .trajectories
        .clone()
        .or_else(|| from_run.as_ref().map(|r| r.trajectories.clone()))
        .unwrap_or_else(|| super::trajopt::library_dir(robot_arg.dir(), &folder));
    let policy_path = match &args.run {
        Some(dir) => dir.join(sac::POLICY_FILE).to_string_lossy().into_owned(),
        None => args.policy.clone(),
    };
    let plant_limits = args.plant_limits;
    let base = match (&args.env_settings, from_run) {
        (_, Some(r)) => r.env,
        (None, None) => EnvSettings::for_robot(&folder),
        (Some(p), None) => {
            let text = std::fs::read_to_string(p)
                .with_context(|| format!("reading --env-settings {}", p.display()))?;
            let over: toml::Table = toml::from_str(&text)
                .with_context(|| format!("--env-settings {}: not TOML", p.display()))?;
            crate::commands::train::env_settings_over_robot(&folder, over)
                .with_context(|| format!("--env-settings {}", p.display()))?
        }
    };
    // The gains and the limit mode come from the flags; everything else of the controller
    // (offset bound, Cartesian gains, motor constants) from the base settings.
    let mut controller = base.controller;
    if args.gains.is_some() || !run_keeps_its_gains {
        controller.joint = gains.joint_of(folder.description());
    }
    if let Some(l) = args.limits {
        controller.limit_mode = l;
    } else if args.run.is_none() {
        controller.limit_mode = LimitMode::VoltageAndPower;
    }
    let gains_label = if controller.joint == GainPreset::High.joint_of(folder.description()) {
        "High".to_owned()
    } else if controller.joint == GainPreset::Low.joint_of(folder.description()) {
        "Low".to_owned()
    } else {
        format!("{:?}", controller.joint)
    };
    let settings = EnvSettings {
        controller,
        noise: noise.settings(),
        plant_limits,
        ..base
    };
    let settings = match &args.model_overlay {
        Some(p) => {
            crate::commands::overlay::apply(&settings, folder.name(), p, args.partial_overlay)?
        }
        None => settings,
    };
    settings.validate()?;
    let (refs, skipped) = load_library_skipping(folder.robot(), &trajectories, args.max_violation)
        .with_context(|| {
            format!(
                "loading the jump library from {} (run `jumpctl trajopt --all`)",
                trajectories.display()
            )
        })?;
    for s in &skipped {
        eprintln!("warning: left out: {s}");
    }
    let refs = if args.references.is_empty() {
        refs
    } else {
        let known: Vec<String> = refs.iter().map(|r| r.name.clone()).collect();
        for want in &args.references {
            if !known.contains(want) {
                anyhow::bail!(
                    "--reference {want}: not in {} (known: {})",
                    trajectories.display(),
                    known.join(", ")
                );
            }
        }
        refs.into_iter()
            .filter(|r| args.references.contains(&r.name))
            .collect()
    };
    let policy;
    let source: &dyn ActionSource = if policy_path == "feedforward" {
        &FeedForward
    } else {
        let path = std::path::Path::new(&policy_path);
        policy =
            sac::Policy::load(path).with_context(|| format!("loading the policy {policy_path}"))?;
        policy.check_env_id(&jump_env::env_id(folder.robot()), path)?;
        &policy
    };
    let bar = ProgressBar::new(args.episodes as u64);
    bar.set_style(
        ProgressStyle::with_template("{elapsed_precise} [{bar:30}] {pos}/{len} episodes")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    let reports = evaluate(
        &folder,
        &settings,
        &refs,
        source,
        args.episodes,
        args.seed,
        args.threads,
        &|n| bar.set_position(n as u64),
    )?;
    bar.finish_and_clear();
    let s = EvalSummary::of(&reports);
    println!(
        "policy {} | noise {} | gains {} | limits {} | plant {} | {} episodes over {} jumps, seeds {}..{}",
        policy_path,
        noise.name(),
        gains_label,
        controller.limit_mode.name(),
        args.plant_limits.map_or("ideal motors", LimitMode::name),
        s.episodes,
        refs.len(),
        args.seed,
        args.seed + args.episodes as u64
    );
    println!(
        "reward          {:>8.2} ± {:.2}",
        s.reward.mean, s.reward.std
    );
    println!(
        "end-of-jump err {:>8.3} ± {:.3} m (position, where the reward is taken)",
        s.end_position_error_m.mean, s.end_position_error_m.std
    );
    println!(
        "after the hold  {:>8.2} ± {:.2} (the reward's formula after the 0.5 s landing hold)",
        s.post_hold_score.mean, s.post_hold_score.std
    );
    println!(
        "landed          {:>8.1} % (within 5 cm and 10 degrees after the hold)",
        100.0 * s.landed_rate
    );
    println!("flips           {:>8}", s.flips);
    println!(
        "landing error   {:>8.3} ± {:.3} m",
        s.landing_error_m.mean, s.landing_error_m.std
    );
    println!(
        "peak voltage    {:>8.2} V (max {:.2})",
        s.peak_voltage_v.mean, s.max_peak_voltage_v
    );
    println!(
        "peak power      {:>8.0} W (max {:.0})",
        s.peak_power_w.mean, s.max_peak_power_w
    );
    println!("unstable        {:>8}", s.unstable);
    if !s.by_block_step.is_empty() {
        println!("by block step (front minus rear block height):");
        for b in &s.by_block_step {
            println!(
                "  {:<13} {:>4} episodes  reward {:>7.2} ± {:<6.2} landed {:>5.1} %  flips {}",
                b.label(),
                b.episodes,
                b.reward.mean,
                b.reward.std,
                100.0 * b.landed_rate,
                b.flips
            );
        }
    }
    let out = args.out.clone().unwrap_or_else(|| {
        PathBuf::from(
            format!(
                "runs/eval-{}-{}-{:?}-seed{}",
                policy_path.replace('/', "_"),
                noise.name(),
                gains,
                args.seed
            )
            .to_lowercase(),
        )
    });
    let mut csv = String::from(
        "seed,reference,reward,end_position_error_m,end_orientation_error_rad,post_hold_score,landing_error_m,final_roll_deg,final_pitch_deg,landed,flipped,start_redraws,peak_voltage_v,peak_power_w,unstable,block_fr_m,block_fl_m,block_rr_m,block_rl_m,mass_scale,inertia_scale\n",
    );
    let opt = |x: Option<f64>| x.map_or_else(String::new, |v| v.to_string());
    for r in &reports {
        let b = r.noise.block_heights_m;
        let _ = writeln!(
            csv,
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
            r.seed,
            r.reference,
            r.reward,
            opt(r.end_position_error_m),
            opt(r.end_orientation_error_rad),
            r.post_hold_score,
            r.landing_error_m,
            r.final_roll_deg,
            r.final_pitch_deg,
            r.landed,
            r.flipped,
            r.start_redraws,
            r.peak_voltage_v,
            r.peak_power_w,
            r.unstable,
            b[0],
            b[1],
            b[2],
            b[3],
            r.noise.mass_scale,
            r.noise.inertia_scale
        );
    }
    write_atomic(&out.join("episodes.csv"), csv.as_bytes())?;
    write_atomic(
        &out.join("summary.json"),
        serde_json::to_string_pretty(&s)?.as_bytes(),
    )?;
    println!("wrote {}/episodes.csv and summary.json", out.display());
    if args.traces > 0 {
        // Same seeds, same episodes: re-run the first ones with the trace on.
        let mut env = JumpEnv::with_robot(&folder, settings, refs)?;
        env.set_record_trace(true);
        let dir = out.join("traces");
        for (k, expected) in reports.iter().enumerate().take(args.traces) {
            let report = run_episode(&mut env, source, args.seed + k as u64)?;
            let Some(trace) = env.last_trace() else {
                anyhow::bail!("episode {k}: no trace was recorded");
            };
            if report != *expected {
                anyhow::bail!("episode {k}: the traced re-run differs from the evaluation");
            }
            let mut trace = trace.clone();
            trace.meta.policy = policy_path.clone();
            trace.write(&dir, k)?;
        }
        println!(
            "wrote {} traces into {}",
            args.traces.min(args.episodes),
            dir.display()
        );
    }
    Ok(())
}
