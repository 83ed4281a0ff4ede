//! `jumpctl jump --x 0.65 --z 0.15`: one jump on demand. Plans it (the NLP interior point from
//! the cold guess, about 0.2 s; if that does not converge, again warm-started from the nearest
//! library goal's solution), tracks it once in MuJoCo with the feed-forward controller or a
//! policy, and writes the trajectory (`trajectory.json`), the episode report (`report.json`),
//! the episode trace (`trace/episode_0.csv` with its sidecar) and a snapshot strip of the
//! tracked jump (`strip.png`) into `--out`.

use std::path::PathBuf;
use std::time::Instant;

use anyhow::{Context, bail};
use jump_control::GainPreset;
use jump_env::{FeedForward, JumpEnv, NoisePreset};
use jump_trajopt::{
    JumpGoal, LibraryConfig, NlpMethod, PlanarModel, Solution, SolveStatus, TrajoptSettings,
    library_goals, solve,
};

use crate::commands::fs::write_atomic;

/// Arguments of `jumpctl jump`.
#[derive(clap::Args, Debug)]
pub(crate) struct JumpArgs {
    /// Forward distance (m), within the optimizer's goal range.
    #[arg(long)]
    x: f64,
    /// Height of the landing platform (m).
    #[arg(long, default_value_t = 0.0)]
    z: f64,
    /// Output folder (created).
    #[arg(long, default_value = "runs/jump")]
    out: PathBuf,
    /// The NLP method: `interior-point` (fast) or `sqp`.
    #[arg(
        long,
        default_value = "interior-point",
        value_name = "interior-point|sqp"
    )]
    method: NlpMethod,
    /// Noise preset of the tracked episode (e.g. ideal, blocks-10cm).
    #[arg(long, default_value = "ideal")]
    noise: NoisePreset,
    /// Joint gains: high or low.
    #[arg(long, default_value = "high")]
    gains: GainPreset,
    /// A trained policy (`.sacp`) to track with instead of the feed-forward controller; it takes
    /// the goal from its observation.
    #[arg(long)]
    policy: Option<PathBuf>,
    /// Episode seed (the noise draw).
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Write no picture (`strip.png`).
    #[arg(long)]
    no_picture: bool,
}

/// The interior point's solution for `goal`: from the cold guess, then, if that did not
/// converge, warm-started from the nearest library goal's (converged) solution.
fn plan(
    folder: &a1_model::RobotFolder,
    library: &LibraryConfig,
    settings: &TrajoptSettings,
    goal: JumpGoal,
) -> anyhow::Result<(Solution, Option<JumpGoal>)> {
    let model = &PlanarModel::from_params(&folder.robot().planar_params());
    let own = library.settings(settings, goal);
    let cold = solve(model, &own, goal, None)
        .with_context(|| format!("planning x {} m, z {} m", goal.x_m, goal.z_m))?;
    if cold.status == SolveStatus::Converged {
        return Ok((cold, None));
    }
    let distance = |g: &JumpGoal| (g.x_m - goal.x_m).hypot(g.z_m - goal.z_m);
    let Some(near) = library_goals(folder)
        .into_iter()
        .min_by(|a, b| distance(a).total_cmp(&distance(b)))
    else {
        return Ok((cold, None));
    };
    let near_settings = library.settings(settings, near);
    let start = solve(model, &near_settings, near, None)?;
    if start.status != SolveStatus::Converged
        || near_settings.phases != own.phases
        || near_settings.dt_s != own.dt_s
    {
        return Ok((cold, None));
    }
    let warm = solve(model, &own, goal, Some(&start))?;
    if warm.stats.violation_inf < cold.stats.violation_inf {
        Ok((warm, Some(near)))
    } else {
        Ok((cold, None))
    }
}

pub(crate) fn run(args: &JumpArgs, robot_arg: &super::Robot) -> anyhow::Result<()> {
    let t0 = Instant::now();
    let goal = JumpGoal {
        x_m: args.x,
        z_m: args.z,
    };
    let folder = robot_arg.load()?;
    let range = &folder.description().library;
    if !range.contains(goal.x_m, goal.z_m) {
        eprintln!(
            "note: x {} m, z {} m lies outside robot {}'s library range ({})",
            goal.x_m,
            goal.z_m,
            folder.name(),
            range.range_text()
        );
    }
    let robot = folder.robot().clone();
    let mut settings = super::trajopt::planner_settings(None, &folder)?;
    settings.sqp.method = args.method;
    let library = super::trajopt::library_config(None, robot_arg, &folder)?;
    let (solution, warm_from) = plan(&folder, &library, &settings, goal)?;
    let planned_s = t0.elapsed().as_secs_f64();
    let warm = warm_from.map_or(String::new(), |g| {
        format!(", warm-started from x {:.2} m, z {:.2} m", g.x_m, g.z_m)
    });
    println!(
        "planned x {:.3} m, z {:.3} m: {:?} after {} iterations, violation {:.1e}, peak power \
         {:.0} W{warm} ({planned_s:.2} s)",
        goal.x_m,
        goal.z_m,
        solution.status,
        solution.stats.iterations,
        solution.stats.violation_inf,
        solution.peak_power_w
    );
    if solution.status != SolveStatus::Converged {
        bail!(
            "the optimizer did not converge for x {} m, z {} m ({:?}, violation {:.1e}); nothing \
             was tracked",
            goal.x_m,
            goal.z_m,
            solution.status,
            solution.stats.violation_inf
        );
    }
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("creating {}", args.out.display()))?;
    let trajectory = solution.to_trajectory(&robot, 1e-3)?;
    let traj_path = args.out.join("trajectory.json");
    trajectory.save(&traj_path)?;
    let name = format!("jump_x{:.3}_z{:.3}", goal.x_m, goal.z_m);
    let reference =
        jump_env::from_trajectory(&robot, &name, &trajectory, jump_env::MAX_ACCEPTED_VIOLATION)?;
    let mut env_settings = jump_env::EnvSettings::for_robot(&folder);
    env_settings.noise = args.noise.settings();
    env_settings.controller.joint = args.gains.joint_of(folder.description());
    let mut env = JumpEnv::with_robot(&folder, env_settings, vec![reference])?;
    env.set_record_trace(true);
    let (report, source) = match &args.policy {
        Some(p) => {
            let policy = sac::Policy::load(p)
                .with_context(|| format!("loading the policy {}", p.display()))?;
            policy.check_env_id(&jump_env::env_id(&robot), p)?;
            (
                jump_env::run_episode(&mut env, &policy, args.seed)?,
                p.display().to_string(),
            )
        }
        None => (
            jump_env::run_episode(&mut env, &FeedForward, args.seed)?,
            "feedforward".to_string(),
        ),
    };
    let report_path = args.out.join("report.json");
    let text = serde_json::to_string_pretty(&report).context("serializing the report")?;
    write_atomic(&report_path, format!("{text}\n").as_bytes())?;
    let trace = env.last_trace().context("the episode recorded no trace")?;
    let mut trace = trace.clone();
    trace.meta.policy = source.clone();
    let trace_path = trace.write(&args.out.join("trace"), 0)?;
    let tracked_s = t0.elapsed().as_secs_f64();
    println!(
        "tracked with {source} under {}: reward {:.2}, landing error {:.3} m, roll {:.1} deg, \
         pitch {:.1} deg, landed {}, flipped {} ({tracked_s:.2} s in all)",
        args.noise,
        report.reward,
        report.landing_error_m,
        report.final_roll_deg,
        report.final_pitch_deg,
        report.landed,
        report.flipped
    );
    println!(
        "wrote {}, {}, {}",
        traj_path.display(),
        report_path.display(),
        trace_path.display()
    );
    if !args.no_picture {
        let strip = args.out.join("strip.png");
        let (w, h) = crate::commands::render::strip_of_trace(&robot, &trace_path, 6, &strip)?;
        println!("wrote {} ({w}x{h} px)", strip.display());
    }
    Ok(())
}
