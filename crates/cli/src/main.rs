//! `jumpctl`: the command line of the jumpctl workspace. It reads configs and wires the library
//! crates together; all physics and learning live in the libraries.
#![allow(clippy::print_stdout, clippy::print_stderr)] // a CLI prints its results

mod commands;

use clap::{Parser, Subcommand};

/// Robust quadruped jumping: trajectory optimization, tracking control with learned foot
/// offsets (SAC), motor and battery limits, on MuJoCo.
#[derive(Parser, Debug)]
#[command(name = "jumpctl", version, about, long_about = None)]
struct Cli {
    /// The robot: a folder holding its URDF and `robot.toml` (motor, gains, stand pose, jump
    /// library). Default: the bundled Unitree A1 (`assets/a1`).
    #[arg(long, global = true, value_name = "DIR")]
    robot: Option<std::path::PathBuf>,
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Print the versions of jumpctl and, when built with the simulator, of libmujoco.
    Version,
    /// Train a SAC policy from an experiment config (TOML); `--resume` continues a run.
    Train(commands::train::TrainArgs),
    /// Gather evaluation summaries and training runs into a Markdown report.
    Report(commands::report::ReportArgs),
    /// Plot training curves (reward vs steps, over seeds) and episode traces (voltage, torque,
    /// power vs time) as PNG or SVG.
    Plot(commands::plot::PlotArgs),
    /// Draw a jump (trajectory file or eval trace) as a side-view snapshot strip and a GIF.
    Render(commands::render::RenderArgs),
    /// Optimize one jump (`--x --z`) or the 13-jump library (`--all`) into trajectory files.
    Trajopt(commands::trajopt::TrajoptArgs),
    /// Write a policy (a run folder's or a `.sacp` file) as an ONNX model, its observation
    /// normalization included.
    Export(commands::export::ExportArgs),
    /// Evaluate the feed-forward baseline or a trained policy on the jump library.
    #[cfg(feature = "mujoco")]
    Eval(commands::eval::EvalArgs),
    /// Plan one jump on demand (`--x --z`), track it in MuJoCo, and write the trajectory, the
    /// report, the trace and a picture.
    #[cfg(feature = "mujoco")]
    Jump(commands::jump::JumpArgs),
    /// Hold the home pose with a joint PD in MuJoCo and print base height and foot forces.
    #[cfg(feature = "mujoco")]
    Stand(commands::stand::StandArgs),
    /// Benchmark the simulator adapter against a bare mj_step loop (1 and 2 threads).
    #[cfg(feature = "mujoco")]
    Bench(commands::bench::BenchArgs),
    /// Record a measured log (docs/measured-log-format.md) from a simulated run, optionally on a
    /// plant with hidden effects (`--plant-effect name=value,...`) and sensor noise.
    #[cfg(feature = "mujoco")]
    Record(commands::record::RecordArgs),
    /// Find where the model and measured logs disagree, name and fit the missing effect, write the
    /// corrected model (overlay) and a Markdown report with plots.
    #[cfg(feature = "mujoco")]
    Gap(commands::gap::GapArgs),
}

fn main() -> anyhow::Result<()> {
    tracing_subscriber::fmt()
        .with_env_filter(
            tracing_subscriber::EnvFilter::try_from_default_env()
                .unwrap_or_else(|_| tracing_subscriber::EnvFilter::new("warn")),
        )
        .with_writer(std::io::stderr)
        .init();
    let cli = Cli::parse();
    let robot = commands::Robot::new(cli.robot);
    match cli.command {
        Command::Version => commands::version(),
        Command::Train(args) => commands::train::run(&args, &robot),
        Command::Trajopt(args) => commands::trajopt::run(&args, &robot),
        Command::Report(args) => commands::report::run(&args),
        Command::Plot(args) => commands::plot::run(&args),
        Command::Render(args) => commands::render::run(&args, &robot),
        Command::Export(args) => commands::export::run(&args),
        #[cfg(feature = "mujoco")]
        Command::Eval(args) => commands::eval::run(&args, &robot),
        #[cfg(feature = "mujoco")]
        Command::Jump(args) => commands::jump::run(&args, &robot),
        #[cfg(feature = "mujoco")]
        Command::Stand(args) => commands::stand::run(&args, &robot),
        #[cfg(feature = "mujoco")]
        Command::Bench(args) => commands::bench::run(&args),
        #[cfg(feature = "mujoco")]
        Command::Record(args) => commands::record::run(&args, &robot),
        #[cfg(feature = "mujoco")]
        Command::Gap(args) => commands::gap::run(&args, &robot),
    }
}
