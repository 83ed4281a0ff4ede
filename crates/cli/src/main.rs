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
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Print the versions of jumpctl and, when built with the simulator, of libmujoco.
    Version,
    /// Train a SAC policy from an experiment config (TOML); `--resume` continues a run.
    Train(commands::train::TrainArgs),
    /// Hold the home pose with a joint PD in MuJoCo and print base height and foot forces.
    #[cfg(feature = "mujoco")]
    Stand(commands::stand::StandArgs),
    /// Benchmark the simulator adapter against a bare mj_step loop (1 and 2 threads).
    #[cfg(feature = "mujoco")]
    Bench(commands::bench::BenchArgs),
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
    match cli.command {
        Command::Version => commands::version(),
        Command::Train(args) => commands::train::run(&args),
        #[cfg(feature = "mujoco")]
        Command::Stand(args) => commands::stand::run(&args),
        #[cfg(feature = "mujoco")]
        Command::Bench(args) => commands::bench::run(&args),
    }
}
