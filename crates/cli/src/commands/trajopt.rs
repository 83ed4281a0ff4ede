//! `jumpctl trajopt`: optimize one jump (`--x 0.6 --z 0.2`) or the whole 13-jump library
//! (`--all`) and save the trajectory files the environment reads.

use std::path::PathBuf;

use anyhow::{Context, bail};
use indicatif::{ProgressBar, ProgressStyle};
use jump_trajopt::{
    JumpGoal, LibraryProgress, NlpMethod, PlanarModel, Solution, TrajoptSettings, library_goals,
    library_settings, save_library, solve_library, solve_library_parallel,
};

/// Arguments of `jumpctl trajopt`.
#[derive(clap::Args, Debug)]
pub(crate) struct TrajoptArgs {
    /// Optimize the whole library of 13 jumps (0.5–0.8 m, 0–0.4 m).
    #[arg(long, conflicts_with_all = ["x", "z"])]
    all: bool,
    /// Forward distance of one jump (m).
    #[arg(long)]
    x: Option<f64>,
    /// Platform height of one jump (m).
    #[arg(long, default_value_t = 0.0)]
    z: f64,
    /// Folder for the trajectory files.
    #[arg(long, default_value = "assets/trajectories")]
    out: PathBuf,
    /// Optimizer settings (TOML); defaults otherwise.
    #[arg(long)]
    settings: Option<PathBuf>,
    /// Also constrain the battery power (1290 W) in the optimizer.
    #[arg(long)]
    power_limit: bool,
    /// The NLP method, over the settings file's `[sqp] method`: `sqp` (the default) or
    /// `interior-point` (several times faster; see `docs/decisions/trajopt-solver.md`).
    #[arg(long, value_parser = ["sqp", "interior-point"])]
    method: Option<String>,
    /// Start every jump from the cold guess instead of its neighbour's solution; the jumps are
    /// then solved several at once (`jump_trajopt::solve_library_parallel`, same solutions).
    #[arg(long)]
    no_warm_start: bool,
}

pub(crate) fn run(args: &TrajoptArgs) -> anyhow::Result<()> {
    let mut settings = match &args.settings {
        Some(p) => {
            let text =
                std::fs::read_to_string(p).with_context(|| format!("reading {}", p.display()))?;
            toml::from_str::<TrajoptSettings>(&text)
                .with_context(|| format!("parsing {}", p.display()))?
        }
        None => TrajoptSettings::default(),
    };
    if args.power_limit {
        settings.power_limit = true;
    }
    match args.method.as_deref() {
        Some("sqp") => settings.sqp.method = NlpMethod::Sqp,
        Some("interior-point") => settings.sqp.method = NlpMethod::InteriorPoint,
        _ => {}
    }
    let goals = match (args.all, args.x) {
        (true, _) => library_goals(),
        (false, Some(x)) => vec![JumpGoal {
            x_m: x,
            z_m: args.z,
        }],
        (false, None) => bail!("give --all or --x <m> [--z <m>]"),
    };
    let bound = |b: Option<f64>| b.map_or("off".to_string(), |v| format!("{v}"));
    for goal in &goals {
        let own = library_settings(&settings, *goal);
        if own != settings {
            eprintln!(
                "note: x {:.2} m, z {:.2} m is solved with its own library settings (method {:?}, \
                 rear-leg push {} s, planned power {} W, torque rate {} N m/s, unloading {} N/s, \
                 joint-acceleration weight {}; see jump_trajopt::library_settings)",
                goal.x_m,
                goal.z_m,
                NlpMethod::effective(own.sqp.method),
                own.phases.rear_contact_s,
                own.motor.battery_power_w,
                bound(own.torque_rate_limit_nm_per_s),
                bound(own.liftoff_unload_n_per_s),
                own.weights.joint_accel_sq
            );
        }
    }
    let robot = a1_model::Robot::a1();
    let model = PlanarModel::from_params(&robot.planar_params());
    let bar = ProgressBar::new(goals.len() as u64);
    bar.set_style(
        ProgressStyle::with_template("{elapsed_precise} [{bar:20}] {pos}/{len} jumps | {msg}")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    let wall = std::time::Instant::now();
    let solutions: Vec<Solution> = if args.no_warm_start {
        solve_library_parallel(&model, &settings, &goals, &|p| {
            if let LibraryProgress::Finished { index, .. } = p {
                let g = goals[index];
                bar.set_message(format!("x {:.2} m, z {:.2} m done", g.x_m, g.z_m));
                bar.inc(1);
            }
        })
    } else {
        solve_library(&model, &settings, &goals, true, &mut |p| match p {
            LibraryProgress::Started { goal, .. } => {
                bar.set_message(format!("x {:.2} m, z {:.2} m", goal.x_m, goal.z_m));
            }
            LibraryProgress::Iteration {
                iteration,
                violation_inf,
                ..
            } => {
                bar.set_message(format!(
                    "iteration {iteration}, violation {violation_inf:.1e}"
                ));
            }
            LibraryProgress::Finished { .. } => bar.inc(1),
        })
    }
    .context("optimizing")?;
    let wall_s = wall.elapsed().as_secs_f64();
    bar.finish_and_clear();
    let paths = save_library(&robot, &args.out, &solutions)
        .with_context(|| format!("saving into {}", args.out.display()))?;
    println!(
        "{:>6} {:>6}  {:<14} {:>5} {:>10} {:>8} {:>8} {:>8}",
        "x (m)", "z (m)", "status", "iter", "violation", "time (s)", "peak V", "peak W"
    );
    let mut total_s = 0.0;
    for s in &solutions {
        total_s += s.stats.solve_time_s;
        println!(
            "{:>6.2} {:>6.2}  {:<14} {:>5} {:>10.1e} {:>8.2} {:>8.2} {:>8.0}",
            s.goal.x_m,
            s.goal.z_m,
            format!("{:?}", s.status),
            s.stats.iterations,
            s.stats.violation_inf,
            s.stats.solve_time_s,
            s.peak_voltage_v,
            s.peak_power_w
        );
    }
    println!(
        "{} jumps: {total_s:.2} s of solve time, {wall_s:.2} s wall; files:",
        solutions.len()
    );
    for p in paths {
        println!("  {}", p.display());
    }
    Ok(())
}
