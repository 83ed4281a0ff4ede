//! `jumpctl trajopt`: optimize one jump (`--x 0.6 --z 0.2`) or the robot's whole library
//! (`--all`; the A1's 13 jumps) and save the trajectory files the environment reads. The robot
//! (`--robot`) gives the planar model, the motor constants (unless `--settings` has its own
//! `[motor]`), the library's goals, its per-goal settings and its folder.

use std::path::PathBuf;

use anyhow::{Context, bail};
use indicatif::{ProgressBar, ProgressStyle};
use jump_trajopt::{
    JumpGoal, LibraryConfig, LibraryProgress, NlpMethod, PlanarModel, Solution, TrajoptSettings,
    library_goals, save_library, solve_library, solve_library_parallel,
};

/// Arguments of `jumpctl trajopt`.
#[derive(clap::Args, Debug)]
pub(crate) struct TrajoptArgs {
    /// Optimize the robot's whole library (`robot.toml`'s `[library] goals_m`; the A1: 13 jumps,
    /// 0.5–0.8 m, 0–0.4 m).
    #[arg(long, conflicts_with_all = ["x", "z"])]
    all: bool,
    /// Forward distance of one jump (m).
    #[arg(long)]
    x: Option<f64>,
    /// Platform height of one jump (m).
    #[arg(long, default_value_t = 0.0)]
    z: f64,
    /// Folder for the trajectory files [default: the robot's `[library] trajectories`; the
    /// A1's `assets/trajectories`].
    #[arg(long)]
    out: Option<PathBuf>,
    /// Optimizer settings (TOML); defaults otherwise.
    #[arg(long)]
    settings: Option<PathBuf>,
    /// The library's per-goal settings (TOML, the format of `assets/trajectories/library.toml`)
    /// [default: the robot's `[library] config`; the A1's that committed file, compiled in].
    #[arg(long)]
    library_config: Option<PathBuf>,
    /// Constrain the battery power (1290 W) in the optimizer: `yes` or `no` (also `true`,
    /// `false`; a bare `--power-limit` means yes) [default: the settings file's
    /// `power_limit`, which is on by default].
    #[arg(
        long,
        value_name = "yes|no",
        num_args = 0..=1,
        default_missing_value = "yes",
        value_parser = clap::builder::BoolishValueParser::new()
    )]
    power_limit: Option<bool>,
    /// The NLP method, over the settings file's `[sqp] method`: `sqp` (the default) or
    /// `interior-point` (several times faster; see `docs/decisions/trajopt-solver.md`).
    #[arg(long, value_name = "sqp|interior-point")]
    method: Option<NlpMethod>,
    /// Start every jump from the cold guess instead of its neighbour's solution; the jumps are
    /// then solved several at once (`jump_trajopt::solve_library_parallel`, same solutions).
    #[arg(long)]
    no_warm_start: bool,
}

pub(crate) fn run(args: &TrajoptArgs, robot: &super::Robot) -> anyhow::Result<()> {
    let folder = robot.load()?;
    let mut settings = planner_settings(args.settings.as_deref(), &folder)?;
    if let Some(on) = args.power_limit {
        settings.power_limit = on;
    }
    if let Some(method) = args.method {
        settings.sqp.method = method;
    }
    let library = library_config(args.library_config.as_deref(), robot, &folder)?;
    let out = args
        .out
        .clone()
        .unwrap_or_else(|| library_dir(robot.dir(), &folder));
    let goals = match (args.all, args.x) {
        (true, _) => library_goals(&folder),
        (false, Some(x)) => vec![JumpGoal {
            x_m: x,
            z_m: args.z,
        }],
        (false, None) => bail!("give --all or --x <m> [--z <m>]"),
    };
    let bound = |b: Option<f64>| b.map_or("off".to_string(), |v| format!("{v}"));
    for goal in &goals {
        let own = library.settings(&settings, *goal);
        if own != settings {
            eprintln!(
                "note: x {:.2} m, z {:.2} m is solved with its own library settings (method {:?}, \
                 rear-leg push {} s, planned power {} W, torque rate {} N m/s, unloading {} N/s, \
                 joint-acceleration weight {}; from the library config, by default \
                 assets/trajectories/library.toml)",
                goal.x_m,
                goal.z_m,
                own.sqp.method,
                own.phases.rear_contact_s,
                own.motor.battery_power_w,
                bound(own.torque_rate_limit_nm_per_s),
                bound(own.liftoff_unload_n_per_s),
                own.weights.joint_accel_sq
            );
        }
    }
    let model = PlanarModel::from_params(&folder.robot().planar_params());
    let bar = ProgressBar::new(goals.len() as u64);
    bar.set_style(
        ProgressStyle::with_template("{elapsed_precise} [{bar:20}] {pos}/{len} jumps | {msg}")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    let wall = std::time::Instant::now();
    let solutions: Vec<Solution> = if args.no_warm_start {
        solve_library_parallel(&model, &library, &settings, &goals, &|p| {
            if let LibraryProgress::Finished { index, .. } = p {
                let g = goals[index];
                bar.set_message(format!("x {:.2} m, z {:.2} m done", g.x_m, g.z_m));
                bar.inc(1);
            }
        })
    } else {
        solve_library(
            &model,
            &library,
            &settings,
            &goals,
            true,
            &mut |p| match p {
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
            },
        )
    }
    .context("optimizing")?;
    let wall_s = wall.elapsed().as_secs_f64();
    bar.finish_and_clear();
    let paths = save_library(folder.robot(), &out, &solutions)
        .with_context(|| format!("saving into {}", out.display()))?;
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

/// The optimizer's settings: the `--settings` file (or the defaults) with the robot's motor
/// constants, unless the file has its own `[motor]`.
///
/// # Errors
/// A file that cannot be read or parsed.
pub(crate) fn planner_settings(
    file: Option<&std::path::Path>,
    folder: &a1_model::RobotFolder,
) -> anyhow::Result<TrajoptSettings> {
    let Some(p) = file else {
        return Ok(TrajoptSettings::for_robot(folder));
    };
    let text = std::fs::read_to_string(p).with_context(|| format!("reading {}", p.display()))?;
    let table: toml::Table =
        toml::from_str(&text).with_context(|| format!("parsing {}", p.display()))?;
    let mut settings = toml::from_str::<TrajoptSettings>(&text)
        .with_context(|| format!("parsing {}", p.display()))?;
    if !table.contains_key("motor") {
        settings.motor = folder.description().motor;
    }
    Ok(settings)
}

/// The per-goal settings of the library: the `explicit` file, else the robot's `[library]
/// config` (none: no exceptions), or the committed A1 file compiled in for the bundled A1.
///
/// # Errors
/// A file that cannot be read or parsed.
pub(crate) fn library_config(
    explicit: Option<&std::path::Path>,
    robot: &super::Robot,
    folder: &a1_model::RobotFolder,
) -> anyhow::Result<LibraryConfig> {
    Ok(
        match (explicit, robot.dir(), &folder.description().library.config) {
            (Some(p), _, _) => LibraryConfig::load(p)?,
            (None, None, _) => LibraryConfig::builtin().clone(),
            (None, Some(_), Some(c)) => LibraryConfig::load(&folder.resolve(c))?,
            (None, Some(_), None) => LibraryConfig::default(),
        },
    )
}

/// The robot's library folder: `[library] trajectories` of `--robot`, or `assets/trajectories`
/// (relative to the working directory) for the bundled A1.
pub(crate) fn library_dir(
    dir: Option<&std::path::Path>,
    folder: &a1_model::RobotFolder,
) -> PathBuf {
    match dir {
        None => PathBuf::from("assets/trajectories"),
        Some(_) => folder.trajectories_dir(),
    }
}

#[cfg(test)]
mod tests {
    use clap::Parser;

    use super::*;

    #[derive(clap::Parser)]
    struct Cmd {
        #[command(flatten)]
        args: TrajoptArgs,
    }

    fn parse(flags: &[&str]) -> Result<TrajoptArgs, clap::Error> {
        Cmd::try_parse_from(std::iter::once("trajopt").chain(flags.iter().copied())).map(|c| c.args)
    }

    /// `--power-limit` says yes or no; a bare flag is yes; absent keeps the settings' value.
    #[test]
    fn power_limit_takes_yes_and_no() {
        for (flags, want) in [
            (&["--all"][..], None),
            (&["--all", "--power-limit"][..], Some(true)),
            (&["--power-limit", "--all"][..], Some(true)),
            (&["--all", "--power-limit", "yes"][..], Some(true)),
            (&["--all", "--power-limit", "true"][..], Some(true)),
            (&["--all", "--power-limit", "no"][..], Some(false)),
            (&["--all", "--power-limit=false"][..], Some(false)),
        ] {
            assert_eq!(parse(flags).unwrap().power_limit, want, "{flags:?}");
        }
        assert!(parse(&["--all", "--power-limit", "maybe"]).is_err());
    }

    /// `--method` parses through `NlpMethod`'s `FromStr`; a wrong name lists the valid ones.
    #[test]
    fn method_parses_through_the_one_from_str() {
        for m in NlpMethod::ALL {
            assert_eq!(
                parse(&["--all", "--method", m.name()]).unwrap().method,
                Some(m)
            );
        }
        let err = parse(&["--all", "--method", "newton"])
            .err()
            .unwrap()
            .to_string();
        assert!(err.contains("sqp, interior-point"), "{err}");
    }
}
