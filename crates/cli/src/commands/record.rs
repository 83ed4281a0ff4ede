//! `jumpctl record`: simulate a run on a plant with hidden effects and write a measured log.

use std::path::PathBuf;

use anyhow::Context;
use model_gap::log::write_log;
use model_gap::{Effects, Protocol, RecordSettings, SensorNoise, record};

/// Arguments of `jumpctl record`.
#[derive(clap::Args, Debug)]
pub(crate) struct RecordArgs {
    /// Output log (measured-log format, docs/measured-log-format.md).
    #[arg(long)]
    out: PathBuf,
    /// Motion: `sweep` (chirp of every joint kind, feet on the ground), `stand`, `mixed` (sweep
    /// then a faster sweep; experimental), or `jump` (needs a jump-trajopt trajectory; not
    /// available yet).
    #[arg(long, default_value = "sweep")]
    protocol: String,
    /// Duration (s).
    #[arg(long, default_value_t = 4.0)]
    duration_s: f64,
    /// Hidden effects of the simulated plant, `name=value,...`, e.g.
    /// `joint-friction=1.0,payload=1.5`. Names: joint-friction (N m), joint-damping (N m s/rad),
    /// armature (kg m^2), actuation-delay (s), motor-strength (1), voltage-limit (V),
    /// power-limit (W), payload (kg), foot-friction (1), ground-softness (s),
    /// fr-calf-torque-offset (N m, outside the gap library).
    #[arg(long, default_value = "")]
    plant_effect: String,
    /// Sensor noise as a multiple of the default levels (0 = noise-free).
    #[arg(long, default_value_t = 1.0)]
    noise_scale: f64,
    /// Seed of the sensor noise.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Joint PD stiffness (N m/rad).
    #[arg(long, default_value_t = 100.0)]
    kp: f64,
    /// Joint PD damping (N m s/rad).
    #[arg(long, default_value_t = 2.0)]
    kd: f64,
}

pub(crate) fn run(args: &RecordArgs) -> anyhow::Result<()> {
    if args.protocol == "jump" {
        anyhow::bail!(
            "--protocol jump needs a jump trajectory from jump-trajopt, which cannot be loaded yet; \
             use --protocol sweep (default), stand or mixed"
        );
    }
    let protocol: Protocol = args.protocol.parse().context("parsing --protocol")?;
    anyhow::ensure!(
        args.noise_scale.is_finite() && args.noise_scale >= 0.0,
        "--noise-scale must be >= 0, got {}",
        args.noise_scale
    );
    let effects = Effects::parse(&args.plant_effect).context("parsing --plant-effect")?;
    let settings = RecordSettings {
        protocol,
        duration_s: args.duration_s,
        kp_nm_per_rad: args.kp,
        kd_nm_s_per_rad: args.kd,
        noise: SensorNoise::scaled(args.noise_scale),
        seed: args.seed,
        ..RecordSettings::default()
    };
    let log = record(&settings, &effects).context("simulating the recording")?;
    write_log(&log, &args.out).with_context(|| format!("writing {}", args.out.display()))?;
    println!(
        "wrote {} ({} samples, {:.3} s, protocol {}, hidden effects: {})",
        args.out.display(),
        log.len(),
        log.duration_s(),
        args.protocol,
        if effects.is_empty() {
            "none".to_owned()
        } else {
            effects.to_spec()
        }
    );
    Ok(())
}
