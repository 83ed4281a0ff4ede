//! `jumpctl record`: simulate a run on a plant with hidden effects and write a measured log.

use std::path::PathBuf;

use anyhow::Context;
use model_gap::log::write_log;
use model_gap::{
    Effects, Overlay, Plant, Protocol, RecordSettings, SensorNoise, load_jump_reference_for,
    record_jump_on, record_on,
};
use motor_limits::LimitMode;

/// Arguments of `jumpctl record`.
#[derive(clap::Args, Debug)]
pub(crate) struct RecordArgs {
    /// Output log (measured-log format, docs/measured-log-format.md).
    #[arg(long)]
    out: PathBuf,
    /// Motion: `sweep` (chirp of every joint kind, feet on the ground), `stand`, `mixed` (sweep
    /// then a faster sweep; experimental), or `jump` (a jump-trajopt trajectory, --trajectory,
    /// tracked by the paper's tracking controller, then a landing hold).
    #[arg(long, default_value = "sweep")]
    protocol: Protocol,
    /// Trajectory file for `--protocol jump` (e.g. assets/trajectories/jump_x0.50_z0.00.json;
    /// flat-ground jumps only).
    #[arg(long)]
    trajectory: Option<PathBuf>,
    /// Limits the jump's tracking controller applies to its own commands: `saturate` (torque
    /// clip only, default: a hidden voltage or power limit then binds in the plant), `voltage`
    /// or `voltage-and-power` (the controller believes the A1's 21.5 V / 1290 W).
    #[arg(long, default_value = "saturate")]
    controller_limits: LimitMode,
    /// Duration (s) of stand/sweep/mixed (a jump lasts as long as its trajectory plus 0.2 s
    /// lead-in and the landing hold).
    #[arg(long, default_value_t = 4.0)]
    duration_s: f64,
    /// Landing hold after a jump (s).
    #[arg(long, default_value_t = 0.8)]
    landing_hold_s: f64,
    /// Jumps per log for `--protocol jump`: jump i uses seed + i and a lead-in 50 ms longer
    /// per jump (the parts are 1 s apart in time; windows never cross between them). A limit
    /// that binds briefly in each jump then binds in several comparison windows.
    #[arg(long, default_value_t = 1)]
    jumps: usize,
    /// Hidden effects of the simulated plant, `name=value,...`, e.g.
    /// `joint-friction=1.0,payload=1.5`. Names: joint-friction (N m), joint-damping (N m s/rad),
    /// armature (kg m^2), actuation-delay (s), motor-strength (1), voltage-limit (V),
    /// power-limit (W), payload (kg) with its position payload-x/-y/-z (m, trunk frame),
    /// foot-friction (1), ground-softness (s), `encoder-offset-<leg>-<joint>` (rad, sensor side,
    /// e.g. encoder-offset-fr-thigh=0.03), fr-calf-torque-offset (N m, outside the gap library).
    #[arg(long, default_value = "")]
    plant_effect: String,
    /// Start from a model overlay written by `jumpctl gap` (model-overlay.toml): its effects
    /// are the plant's, --plant-effect adds to or overrides them.
    #[arg(long)]
    model_overlay: Option<PathBuf>,
    /// Sensor noise as a multiple of the default levels (0 = noise-free).
    #[arg(long, default_value_t = 1.0)]
    noise_scale: f64,
    /// Seed of the sensor noise.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Control and log rate (Hz); must divide the 1 kHz simulator rate (1000, 500, 250, ...).
    #[arg(long, default_value_t = 1000.0)]
    rate_hz: f64,
    /// Leave out the optional foot-contact columns.
    #[arg(long)]
    no_contacts: bool,
    /// Hang the robot on a stand (stand, sweep, mixed): the trunk is held fixed in the air and
    /// the log says `# base=fixed` (docs/measured-log-format.md), which `jumpctl gap` honours.
    #[arg(long)]
    fixed_base: bool,
    /// Joint PD stiffness (N m/rad) of stand/sweep/mixed.
    #[arg(long, default_value_t = 100.0)]
    kp: f64,
    /// Joint PD damping (N m s/rad) of stand/sweep/mixed.
    #[arg(long, default_value_t = 2.0)]
    kd: f64,
}

pub(crate) fn run(args: &RecordArgs, robot: &super::Robot) -> anyhow::Result<()> {
    let folder = robot.load()?;
    let protocol = args.protocol;
    anyhow::ensure!(
        args.noise_scale.is_finite() && args.noise_scale >= 0.0,
        "--noise-scale must be >= 0, got {}",
        args.noise_scale
    );
    let mut effects = Effects::parse(&args.plant_effect).context("parsing --plant-effect")?;
    let mut settings = RecordSettings {
        protocol,
        duration_s: args.duration_s,
        kp_nm_per_rad: args.kp,
        kd_nm_s_per_rad: args.kd,
        log_rate_hz: args.rate_hz,
        log_contacts: !args.no_contacts,
        noise: SensorNoise::scaled(args.noise_scale),
        seed: args.seed,
        fixed_base: args.fixed_base,
        jump: model_gap::JumpRecordSettings::for_robot(&folder),
        ..RecordSettings::default()
    };
    settings.jump.controller.limit_mode = args.controller_limits;
    settings.jump.landing_hold_s = args.landing_hold_s;
    settings.jump.jumps = args.jumps;
    anyhow::ensure!(
        args.jumps == 1 || protocol == Protocol::Jump,
        "--jumps is only used with --protocol jump"
    );
    if let Some(p) = &args.model_overlay {
        let o = Overlay::load(p).with_context(|| format!("loading {}", p.display()))?;
        o.check_robot(folder.name())
            .with_context(|| format!("--model-overlay {}", p.display()))?;
        let mut all = o.effects()?;
        for (k, v) in &effects.0 {
            all.set(*k, *v);
        }
        effects = all;
        // The overlay's scene already holds its scene-level effects (applying them again is
        // idempotent); keep the recorder's own time step.
        let dt = settings.scene.timestep_s;
        settings.scene = o.scene.clone();
        settings.scene.timestep_s = dt;
    }
    anyhow::ensure!(
        !(args.fixed_base && protocol == Protocol::Jump),
        "--fixed-base is for stand, sweep and mixed: a jump needs a floating base"
    );
    settings.scene.fixed_base = args.fixed_base;
    let plant =
        Plant::for_robot(&folder, &settings.scene, &effects).context("building the plant")?;
    let log = if protocol == Protocol::Jump {
        let path = args
            .trajectory
            .as_ref()
            .context("--protocol jump needs --trajectory <file.json> (see assets/trajectories/)")?;
        let reference = load_jump_reference_for(folder.robot(), path)?;
        record_jump_on(&settings, &reference, &plant).context("simulating the jump")?
    } else {
        anyhow::ensure!(
            args.trajectory.is_none(),
            "--trajectory is only used with --protocol jump"
        );
        record_on(&settings, &plant).context("simulating the recording")?
    };
    write_log(&log, &args.out).with_context(|| format!("writing {}", args.out.display()))?;
    println!(
        "wrote {} ({} samples, {:.3} s at {} Hz, protocol {}, hidden effects: {})",
        args.out.display(),
        log.len(),
        log.duration_s(),
        args.rate_hz,
        args.protocol,
        if effects.is_empty() {
            "none".to_owned()
        } else {
            effects.to_spec()
        }
    );
    Ok(())
}
