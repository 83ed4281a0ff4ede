//! `jumpctl train --config configs/<name>.toml`: Soft Actor-Critic on the jump environment (or on
//! Pendulum, to check an installation), with a progress bar, CSV logs, periodic deterministic
//! evaluation and checkpoints in the run folder; `--resume` continues a stopped run.
//!
//! A run folder belongs to one run: starting a run where one exists needs `--overwrite`, a
//! resume keeps the run's seed and recorded config (a changed config needs
//! `--allow-config-change`), every setting is checked before anything is written, and the
//! trainer holds the folder's lock while it runs.

use std::path::{Path, PathBuf};

use anyhow::{Context, bail};
use indicatif::{ProgressBar, ProgressStyle};
use sac::{Env, Observer, Pendulum, Progress, SacSettings, TrainSettings, Trainer};
use serde::{Deserialize, Serialize};

use crate::commands::fs::{git_revision, write_atomic};

/// Which environment to train on.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub(crate) enum EnvKind {
    /// Pendulum-v1 (the sac crate's test environment).
    #[default]
    Pendulum,
    /// The jump environment (needs the simulator build and a trajectory library).
    Jump,
}

/// A training experiment: everything a run needs, written back resolved into the run folder.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub(crate) struct TrainConfig {
    /// Run seed.
    pub(crate) seed: u64,
    /// The robot folder (URDF + `robot.toml`) of a jump run; `--robot` sets it. Default: the
    /// bundled A1.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub(crate) robot: Option<PathBuf>,
    /// Environment.
    pub(crate) env: EnvKind,
    /// SAC settings (paper Table II by default).
    pub(crate) sac: SacSettings,
    /// Loop settings.
    pub(crate) train: TrainSettings,
    /// The jump environment (used when `env = "jump"`).
    pub(crate) jump: JumpConfig,
}

/// The jump environment of a training run.
#[derive(Clone, Debug, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub(crate) struct JumpConfig {
    /// Folder of trajectory files [default: the robot's `[library] trajectories`; the A1's
    /// `assets/trajectories`, which `jumpctl trajopt --all` writes].
    #[serde(skip_serializing_if = "Option::is_none")]
    pub(crate) trajectories: Option<PathBuf>,
    /// Noise preset name (jump-env's `NoisePreset`, e.g. `ideal`, `blocks-10cm`); overrides
    /// `env.noise`.
    pub(crate) noise: Option<String>,
    /// `high` or `low` joint gains; overrides `env.controller.joint`.
    pub(crate) gains: Option<String>,
    /// Track non-converged trajectories whose constraint violation (max norm) is at most this.
    pub(crate) max_violation: f64,
    /// A corrected model from `jumpctl gap` (`overlay.toml`) applied on top of `env`.
    pub(crate) model_overlay: Option<PathBuf>,
    /// With `model_overlay`: leave out effects the env cannot represent instead of stopping.
    pub(crate) partial_overlay: bool,
    /// Everything else of the environment.
    pub(crate) env: serde_json::Value,
}

impl Default for JumpConfig {
    fn default() -> Self {
        Self {
            trajectories: None,
            noise: None,
            gains: None,
            max_violation: 1e-5,
            model_overlay: None,
            partial_overlay: false,
            env: serde_json::Value::Object(Default::default()),
        }
    }
}

/// Arguments of `jumpctl train`.
#[derive(clap::Args, Debug)]
pub(crate) struct TrainArgs {
    /// Experiment config (TOML). Optional with `--resume`: the run folder's recorded
    /// `config.toml` is used.
    #[arg(long)]
    config: Option<PathBuf>,
    /// Run folder (default: `runs/<config stem>-seed<seed>`).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Override the config's seed.
    #[arg(long)]
    seed: Option<u64>,
    /// Continue the run in the run folder from its last checkpoint.
    #[arg(long, conflicts_with = "overwrite")]
    resume: bool,
    /// Start a new run in a folder that holds one (its logs, checkpoint and policy are
    /// replaced).
    #[arg(long)]
    overwrite: bool,
    /// With `--resume` and `--config`: accept a config that differs from the run's recorded one
    /// (other than `[train] total_steps`). The recorded one is kept as
    /// `config.before-<steps>.toml`.
    #[arg(long, requires = "resume")]
    allow_config_change: bool,
    /// Override the config's `[train] total_steps` (e.g. to extend a run with `--resume`).
    #[arg(long)]
    total_steps: Option<u64>,
}

/// Reports training progress: a progress bar on a terminal; otherwise (a run in the background
/// with its output sent to a log) a plain line at most every `LOG_EVERY`, and one per new
/// deterministic evaluation, so the log shows how the run goes.
struct Bar {
    bar: ProgressBar,
    plain: Option<PlainLog>,
}

struct PlainLog {
    started: std::time::Instant,
    last_line: Option<std::time::Instant>,
    last_eval_steps: Option<u64>,
}

const LOG_EVERY: std::time::Duration = std::time::Duration::from_secs(60);

impl Bar {
    fn new(bar: ProgressBar) -> Self {
        use std::io::IsTerminal;
        let plain = (!std::io::stderr().is_terminal()).then(|| PlainLog {
            started: std::time::Instant::now(),
            last_line: None,
            last_eval_steps: None,
        });
        Self { bar, plain }
    }
}

impl Observer for Bar {
    fn on_progress(&mut self, p: &Progress) {
        self.bar.set_length(p.total_steps);
        self.bar.set_position(p.env_steps);
        let ret = p.mean_return.map_or("-".to_owned(), |r| format!("{r:.1}"));
        let eval = p
            .last_eval
            .as_ref()
            .map_or("-".to_owned(), |e| format!("{:.1}", e.mean_return));
        let msg = format!(
            "episodes {} | mean return {ret} | eval {eval} | {:.0} updates/s",
            p.episodes, p.updates_per_s
        );
        if let Some(log) = &mut self.plain {
            let now = std::time::Instant::now();
            let new_eval = p.last_eval.as_ref().map(|e| e.env_steps) != log.last_eval_steps;
            if new_eval || log.last_line.is_none_or(|t| now - t >= LOG_EVERY) {
                eprintln!(
                    "[{:>6.0} s] steps {}/{} | {msg}",
                    (now - log.started).as_secs_f64(),
                    p.env_steps,
                    p.total_steps
                );
                log.last_line = Some(now);
                log.last_eval_steps = p.last_eval.as_ref().map(|e| e.env_steps);
            }
        }
        self.bar.set_message(msg);
    }
}

/// Reads an experiment config. A config may start from another one: a top-level
/// `base = "other.toml"` (a path relative to the config's own folder) is read first, and this
/// config's tables are merged over it key by key (a value here replaces the base's; a table is
/// merged recursively). Bases may chain; a cycle is an error. The merged config is what the run
/// folder records as `config.toml`, without the `base` key.
pub(crate) fn load_config(path: &Path) -> anyhow::Result<TrainConfig> {
    let merged = read_with_bases(path, &mut Vec::new())?;
    let has_env = merged.contains_key("env");
    let cfg: TrainConfig = merged
        .try_into()
        .with_context(|| format!("parsing {}", path.display()))?;
    if !has_env {
        bail!(
            "{}: no `env` key: set env = \"jump\" (the jump environment) or \
             env = \"pendulum\" (a quick check of the installation)",
            path.display()
        );
    }
    cfg.train
        .validate()
        .with_context(|| format!("{}: [train]", path.display()))?;
    cfg.sac
        .validate()
        .with_context(|| format!("{}: [sac]", path.display()))?;
    Ok(cfg)
}

/// The TOML table of `path` merged over its `base` chain; `chain` holds the files being read.
fn read_with_bases(path: &Path, chain: &mut Vec<PathBuf>) -> anyhow::Result<toml::Table> {
    let text =
        std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    let mut table: toml::Table =
        toml::from_str(&text).with_context(|| format!("parsing {}", path.display()))?;
    let here = std::fs::canonicalize(path).unwrap_or_else(|_| path.to_path_buf());
    if chain.contains(&here) {
        bail!(
            "{}: `base` configs form a cycle ({})",
            path.display(),
            chain
                .iter()
                .map(|p| p.display().to_string())
                .collect::<Vec<_>>()
                .join(" -> ")
        );
    }
    let Some(base) = table.remove("base") else {
        return Ok(table);
    };
    let toml::Value::String(base) = base else {
        bail!(
            "{}: `base` must be a string (a config path), not {}",
            path.display(),
            base.type_str()
        );
    };
    let base_path = path.parent().unwrap_or(Path::new(".")).join(&base);
    chain.push(here);
    let mut merged = read_with_bases(&base_path, chain)
        .with_context(|| format!("{}: base = {base:?}", path.display()))?;
    chain.pop();
    merge_into(&mut merged, table);
    Ok(merged)
}

/// Merges `over` into `into`: tables recursively, every other value replaced.
fn merge_into(into: &mut toml::Table, over: toml::Table) {
    for (key, value) in over {
        match (into.get_mut(&key), value) {
            (Some(toml::Value::Table(a)), toml::Value::Table(b)) => merge_into(a, b),
            (_, value) => {
                into.insert(key, value);
            }
        }
    }
}

pub(crate) fn run(args: &TrainArgs, robot: &super::Robot) -> anyhow::Result<()> {
    let (mut cfg, out, start) = plan(args)?;
    match (robot.dir(), &start) {
        (Some(d), Start::Fresh) => cfg.robot = Some(d.to_path_buf()),
        (Some(_), Start::Resume { .. }) => {
            run_robot(&cfg, robot).with_context(|| format!("resuming {}", out.display()))?;
        }
        (None, _) => {}
    }
    match cfg.env {
        EnvKind::Pendulum => {
            let envs = (0..cfg.train.num_envs).map(|_| Pendulum::new()).collect();
            train(&cfg, envs, &out, &start)
        }
        EnvKind::Jump => train_jump(&cfg, &out, &start),
    }
}

/// The robot of a run: its config's `robot` (the bundled A1 without one). With `--robot`, the
/// two must be the same robot.
///
/// # Errors
/// A robot folder that does not load; a `--robot` of another robot, naming both.
pub(crate) fn run_robot(
    cfg: &TrainConfig,
    robot: &super::Robot,
) -> anyhow::Result<a1_model::RobotFolder> {
    let theirs = super::load_robot(cfg.robot.as_deref())?;
    if let Some(d) = robot.dir() {
        let given = super::load_robot(Some(d))?;
        if given.name() != theirs.name() {
            bail!(
                "--robot {}: the run trains robot `{}`, not robot `{}`",
                d.display(),
                theirs.name(),
                given.name()
            );
        }
    }
    Ok(theirs)
}

/// The trajectory folder of a run: `[jump] trajectories`, else the robot's library.
#[cfg(feature = "mujoco")]
pub(crate) fn run_trajectories(cfg: &TrainConfig, folder: &a1_model::RobotFolder) -> PathBuf {
    cfg.jump
        .trajectories
        .clone()
        .unwrap_or_else(|| super::trajopt::library_dir(cfg.robot.as_deref(), folder))
}

/// How a run starts: fresh, or resumed (with the recorded config it replaces, if it changed).
enum Start {
    Fresh,
    Resume { replaced: Option<String> },
}

/// Files whose presence means a folder holds a run.
const RUN_FILES: [&str; 5] = [
    sac::CHECKPOINT_FILE,
    sac::POLICY_FILE,
    "config.toml",
    "episodes.csv",
    "run.json",
];

/// Reads and checks everything `train` needs before anything is written: the config (given or
/// recorded), the overrides, and the state of the run folder.
fn plan(args: &TrainArgs) -> anyhow::Result<(TrainConfig, PathBuf, Start)> {
    let given = match &args.config {
        Some(p) => Some(load_config(p)?),
        None if args.resume => None,
        None => bail!("--config is needed to start a run (only --resume can do without it)"),
    };
    let out = match (&args.out, &args.config, &given) {
        (Some(o), _, _) => o.clone(),
        (None, Some(path), Some(cfg)) => {
            let stem = path
                .file_stem()
                .map_or("run".into(), |s| s.to_string_lossy().into_owned());
            PathBuf::from(format!("runs/{stem}-seed{}", args.seed.unwrap_or(cfg.seed)))
        }
        _ => bail!("--resume without --config needs --out (the run folder)"),
    };
    if args.resume {
        plan_resume(args, given, out)
    } else {
        let Some(mut cfg) = given else {
            bail!("--config is needed to start a run");
        };
        let existing: Vec<&str> = RUN_FILES
            .into_iter()
            .filter(|f| out.join(f).exists())
            .collect();
        if !existing.is_empty() && !args.overwrite {
            bail!(
                "{} already holds a run ({}): continue it with --resume, or start over with \
                 --overwrite (which replaces its logs, checkpoint and policy)",
                out.display(),
                existing.join(", ")
            );
        }
        if let Some(s) = args.seed {
            cfg.seed = s;
        }
        apply_total_steps(&mut cfg, args.total_steps)?;
        Ok((cfg, out, Start::Fresh))
    }
}

fn apply_total_steps(cfg: &mut TrainConfig, total: Option<u64>) -> anyhow::Result<()> {
    if let Some(n) = total {
        cfg.train.total_steps = n;
        cfg.train
            .validate()
            .with_context(|| format!("--total-steps {n}"))?;
    }
    Ok(())
}

fn plan_resume(
    args: &TrainArgs,
    given: Option<TrainConfig>,
    out: PathBuf,
) -> anyhow::Result<(TrainConfig, PathBuf, Start)> {
    if !out.join(sac::CHECKPOINT_FILE).exists() {
        bail!(
            "{}: no {} to resume from (start the run without --resume)",
            out.display(),
            sac::CHECKPOINT_FILE
        );
    }
    let recorded_path = out.join("config.toml");
    let recorded = load_config(&recorded_path)
        .with_context(|| format!("the run's recorded config {}", recorded_path.display()))?;
    if let Some(s) = args.seed
        && s != recorded.seed
    {
        bail!(
            "--seed {s}: the run in {} has seed {}; a resumed run keeps its seed (start a new \
             run in another folder for another seed)",
            out.display(),
            recorded.seed
        );
    }
    let (mut cfg, replaced) = match given {
        None => (recorded, None),
        Some(mut cfg) => {
            cfg.seed = recorded.seed;
            let changed = config_changes(&recorded, &cfg)?;
            if changed.is_empty() {
                (cfg, None)
            } else if args.allow_config_change {
                let old = std::fs::read_to_string(&recorded_path)
                    .with_context(|| format!("reading {}", recorded_path.display()))?;
                (cfg, Some(old))
            } else {
                bail!(
                    "{} differs from the run's recorded config {} in {}: resume with the \
                     recorded config (leave out --config), or pass --allow-config-change",
                    args.config
                        .as_deref()
                        .map_or("--config".into(), |p| p.display().to_string()),
                    recorded_path.display(),
                    changed.join(", ")
                );
            }
        }
    };
    apply_total_steps(&mut cfg, args.total_steps)?;
    Ok((cfg, out, Start::Resume { replaced }))
}

/// The dotted keys in which two configs differ, `[train] total_steps` (which a resume may
/// extend) left out.
fn config_changes(a: &TrainConfig, b: &TrainConfig) -> anyhow::Result<Vec<String>> {
    let table = |c: &TrainConfig| -> anyhow::Result<toml::Value> {
        let mut v = toml::Value::try_from(c).context("serializing a config")?;
        if let Some(t) = v.get_mut("train").and_then(toml::Value::as_table_mut) {
            t.remove("total_steps");
        }
        Ok(v)
    };
    let mut out = Vec::new();
    diff_keys("", &table(a)?, &table(b)?, &mut out);
    Ok(out)
}

fn diff_keys(prefix: &str, a: &toml::Value, b: &toml::Value, out: &mut Vec<String>) {
    match (a, b) {
        (toml::Value::Table(ta), toml::Value::Table(tb)) => {
            let mut keys: Vec<&String> = ta.keys().chain(tb.keys()).collect();
            keys.sort();
            keys.dedup();
            for k in keys {
                let name = if prefix.is_empty() {
                    k.clone()
                } else {
                    format!("{prefix}.{k}")
                };
                match (ta.get(k), tb.get(k)) {
                    (Some(x), Some(y)) => diff_keys(&name, x, y, out),
                    _ => out.push(name),
                }
            }
        }
        _ if a != b => out.push(if prefix.is_empty() {
            "(the whole config)".into()
        } else {
            prefix.to_owned()
        }),
        _ => {}
    }
}

/// The `noise` and `gains` presets `[jump]` names, parsed.
///
/// # Errors
/// A name that is not a preset's, with the valid names.
#[cfg(feature = "mujoco")]
pub(crate) fn jump_presets(
    cfg: &TrainConfig,
) -> anyhow::Result<(
    Option<jump_env::NoisePreset>,
    Option<jump_control::GainPreset>,
)> {
    let noise = cfg.jump.noise.as_deref().map(str::parse).transpose()?;
    let gains = cfg
        .jump
        .gains
        .as_deref()
        .map(str::parse)
        .transpose()
        .context("[jump] gains")?;
    Ok((noise, gains))
}

/// The environment settings of a jump run: the robot's defaults
/// (`jump_env::EnvSettings::for_robot`: its motor constants and high gains) with `[jump.env]`
/// over them, then the `noise`, `gains` and `model_overlay` of `[jump]` applied (what `jumpctl
/// train` builds, and `jumpctl eval --run`).
#[cfg(feature = "mujoco")]
pub(crate) fn jump_env_settings(
    cfg: &TrainConfig,
    robot: &a1_model::RobotFolder,
) -> anyhow::Result<jump_env::EnvSettings> {
    let over = toml::Table::try_from(&cfg.jump.env).context("[jump.env]: not a table")?;
    let mut settings = env_settings_over_robot(robot, over).context("[jump.env]")?;
    let (noise, gains) = jump_presets(cfg)?;
    if let Some(n) = noise {
        settings.noise = n.settings();
    }
    if let Some(g) = gains {
        settings.controller.joint = g.joint_of(robot.description());
    }
    if let Some(p) = &cfg.jump.model_overlay {
        settings =
            crate::commands::overlay::apply(&settings, robot.name(), p, cfg.jump.partial_overlay)?;
    }
    Ok(settings)
}

/// The robot's default environment settings (`jump_env::EnvSettings::for_robot`) with `over`
/// merged over them, table by table (a run's `[jump.env]`, `jumpctl eval --env-settings`).
///
/// # Errors
/// `over` is not valid environment settings (an unknown key, a wrong type).
#[cfg(feature = "mujoco")]
pub(crate) fn env_settings_over_robot(
    robot: &a1_model::RobotFolder,
    over: toml::Table,
) -> anyhow::Result<jump_env::EnvSettings> {
    let mut base = toml::Table::try_from(jump_env::EnvSettings::for_robot(robot))
        .context("serializing the robot's environment settings")?;
    merge_into(&mut base, over);
    base.try_into().context("not valid environment settings")
}

#[cfg(feature = "mujoco")]
fn train_jump(cfg: &TrainConfig, out: &Path, start: &Start) -> anyhow::Result<()> {
    let folder = super::load_robot(cfg.robot.as_deref())?;
    let settings = jump_env_settings(cfg, &folder)?;
    let trajectories = run_trajectories(cfg, &folder);
    let (refs, skipped) =
        jump_env::load_library_skipping(folder.robot(), &trajectories, cfg.jump.max_violation)
            .with_context(|| {
                format!(
                    "loading {} (run `jumpctl trajopt --all`)",
                    trajectories.display()
                )
            })?;
    for s in &skipped {
        eprintln!("warning: left out: {s}");
    }
    let envs = (0..cfg.train.num_envs)
        .map(|_| jump_env::JumpEnv::with_robot(&folder, settings.clone(), refs.clone()))
        .collect::<Result<Vec<_>, _>>()?;
    train(cfg, envs, out, start)
}

#[cfg(not(feature = "mujoco"))]
fn train_jump(_cfg: &TrainConfig, _out: &Path, _start: &Start) -> anyhow::Result<()> {
    bail!("env = \"jump\" needs the simulator: build jumpctl with `--features mujoco`")
}

fn train<E: Env + Send>(
    cfg: &TrainConfig,
    envs: Vec<E>,
    out: &Path,
    start: &Start,
) -> anyhow::Result<()> {
    let resolved = toml::to_string_pretty(cfg).context("serializing the resolved config")?;
    std::fs::create_dir_all(out).with_context(|| format!("creating {}", out.display()))?;
    // The trainer takes the folder's lock before it writes; the config is recorded after that.
    let mut trainer = match start {
        Start::Resume { replaced } => {
            let t = Trainer::resume_with_envs(out, envs, Some(&cfg.train))
                .with_context(|| format!("resuming from {}", out.display()))?;
            if let Some(old) = replaced {
                let keep = out.join(format!("config.before-{}.toml", t.env_steps()));
                write_atomic(&keep, old.as_bytes())?;
                write_atomic(&out.join("config.toml"), resolved.as_bytes())?;
                eprintln!(
                    "the run continues under the new config; the recorded one is kept as {}",
                    keep.display()
                );
            }
            t
        }
        Start::Fresh => {
            let t = Trainer::with_envs(&cfg.sac, &cfg.train, envs, cfg.seed, out)
                .context("starting the run")?;
            write_atomic(&out.join("config.toml"), resolved.as_bytes())?;
            let meta = format!(
                "{{\"git_revision\": {:?}, \"seed\": {}, \"jumpctl\": {:?}}}\n",
                git_revision().unwrap_or_else(|| "unknown".into()),
                cfg.seed,
                env!("CARGO_PKG_VERSION")
            );
            write_atomic(&out.join("run.json"), meta.as_bytes())?;
            t
        }
    };
    let bar = ProgressBar::new(cfg.train.total_steps);
    bar.set_style(
        ProgressStyle::with_template("{elapsed_precise} [{bar:30}] {pos}/{len} steps | {msg}")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    let summary = trainer
        .run(&mut Bar::new(bar.clone()))
        .context("training")?;
    bar.finish();
    println!(
        "done: {} steps, {} episodes, {} updates; logs and checkpoint in {}",
        summary.env_steps,
        summary.episodes,
        summary.updates,
        out.display()
    );
    if summary.failed_episodes > 0 {
        eprintln!(
            "warning: {} of {} training episodes ended with the simulation failing (marked in \
             episodes.csv, column `failed`)",
            summary.failed_episodes, summary.episodes
        );
        if summary.failed_episodes == summary.episodes {
            bail!(
                "every training episode ended with the simulation failing: the scene or the \
                 settings are unstable, and the run in {} learned nothing",
                out.display()
            );
        }
    }
    let e = trainer
        .evaluate(cfg.train.eval_episodes.max(1))
        .context("final evaluation")?;
    println!(
        "final deterministic evaluation: mean return {:.1} over {} episodes",
        e.mean_return, e.episodes
    );
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
        let p = dir.join(name);
        std::fs::write(&p, text).unwrap();
        p
    }

    #[test]
    fn a_config_merges_over_its_base_key_by_key() {
        let dir = tempfile::tempdir().unwrap();
        write(
            dir.path(),
            "base.toml",
            "seed = 3\nenv = \"jump\"\n[jump]\nnoise = \"blocks-10cm\"\ngains = \"high\"\n\
             [jump.env]\nphysics_steps_per_action = 1000\n[train]\ntotal_steps = 9000\n",
        );
        std::fs::create_dir(dir.path().join("sub")).unwrap();
        let child = write(
            &dir.path().join("sub"),
            "child.toml",
            "base = \"../base.toml\"\n[jump]\nnoise = \"ideal\"\n[train]\ntotal_steps = 4000\n",
        );
        let cfg = load_config(&child).unwrap();
        assert_eq!(cfg.seed, 3);
        assert_eq!(cfg.env, EnvKind::Jump);
        assert_eq!(cfg.jump.noise.as_deref(), Some("ideal"));
        assert_eq!(cfg.jump.gains.as_deref(), Some("high"));
        assert_eq!(cfg.jump.env["physics_steps_per_action"], 1000);
        assert_eq!(cfg.train.total_steps, 4000);
        // the resolved config a run records has no `base` and reads back the same
        let resolved = toml::to_string_pretty(&cfg).unwrap();
        assert!(!resolved.contains("base"));
        let again: TrainConfig = toml::from_str(&resolved).unwrap();
        assert_eq!(again.jump.noise.as_deref(), Some("ideal"));
    }

    #[test]
    fn a_base_cycle_or_a_missing_base_is_a_clear_error() {
        let dir = tempfile::tempdir().unwrap();
        let a = write(dir.path(), "a.toml", "base = \"b.toml\"\nseed = 1\n");
        write(dir.path(), "b.toml", "base = \"a.toml\"\n");
        let err = format!("{:#}", load_config(&a).unwrap_err());
        assert!(err.contains("cycle"), "{err}");

        let c = write(dir.path(), "c.toml", "base = \"nowhere.toml\"\n");
        let err = format!("{:#}", load_config(&c).unwrap_err());
        assert!(err.contains("nowhere.toml"), "{err}");

        let d = write(dir.path(), "d.toml", "base = 7\n");
        let err = format!("{:#}", load_config(&d).unwrap_err());
        assert!(err.contains("`base` must be a string"), "{err}");
    }

    #[test]
    fn config_changes_name_the_differing_keys_and_ignore_the_total_steps() {
        let a = TrainConfig {
            env: EnvKind::Jump,
            ..TrainConfig::default()
        };
        let mut b = a.clone();
        b.train.total_steps += 1000;
        assert!(config_changes(&a, &b).unwrap().is_empty());
        b.sac.batch_size = 7;
        b.jump.noise = Some("blocks-10cm".into());
        b.jump.env = serde_json::json!({"physics_steps_per_action": 1000});
        assert_eq!(
            config_changes(&a, &b).unwrap(),
            [
                "jump.env.physics_steps_per_action",
                "jump.noise",
                "sac.batch_size"
            ]
        );
    }

    #[test]
    fn an_unknown_key_in_a_merged_config_is_still_refused() {
        let dir = tempfile::tempdir().unwrap();
        write(dir.path(), "base.toml", "seed = 1\n");
        let child = write(dir.path(), "child.toml", "base = \"base.toml\"\nsede = 2\n");
        let err = format!("{:#}", load_config(&child).unwrap_err());
        assert!(err.contains("sede"), "{err}");
    }

    use proptest::prelude::*;

    proptest! {
        #![proptest_config(ProptestConfig {
            cases: 256, failure_persistence: None, ..Default::default()
        })]

        /// Random values (numbers, strings, arrays, tables, huge and non-finite ones) for any key
        /// of an experiment config: the reader accepts them or names the problem, never panics,
        /// and what it accepts is within the settings' ranges.
        #[test]
        fn random_values_for_any_config_key_are_read_or_refused(
            key in proptest::sample::select(vec![
                "seed", "env", "base", "sac.threads", "sac.hidden_sizes", "sac.batch_size",
                "sac.buffer_size", "sac.learning_rate", "sac.gamma", "sac.train_freq",
                "train.total_steps", "train.eval_episodes", "train.mean_return_window",
                "train.progress_every_steps", "jump.noise", "jump.gains", "jump.max_violation",
                "jump.trajectories", "jump.env", "jump.env.physics_steps_per_action",
            ]),
            value in prop_oneof![
                any::<i64>().prop_map(|v| v.to_string()),
                any::<f64>().prop_map(|v| format!("{v:?}")),
                Just("nan".to_owned()),
                Just("-inf".to_owned()),
                Just("18446744073709551615".to_owned()),
                proptest::collection::vec(any::<i32>(), 0..10).prop_map(|v| format!("{v:?}")),
                "[a-z./\"-]{0,12}".prop_map(|s| format!("\"{s}\"")),
                Just("{ a = 1 }".to_owned()),
            ],
        ) {
            let dir = tempfile::tempdir().unwrap();
            let (table, leaf) = match key.rsplit_once('.') {
                Some((t, l)) => (Some(t), l),
                None => (None, key),
            };
            let text = match table {
                None => format!("env = \"pendulum\"\n{leaf} = {value}\n"),
                Some(t) => format!("env = \"pendulum\"\n[{t}]\n{leaf} = {value}\n"),
            };
            let path = write(dir.path(), "c.toml", &text);
            if let Ok(cfg) = load_config(&path) {
                prop_assert!(cfg.sac.validate().is_ok());
                prop_assert!(cfg.train.validate().is_ok());
                prop_assert!(cfg.sac.threads <= sac::MAX_THREADS);
                prop_assert!(cfg.train.eval_episodes <= sac::MAX_EVAL_EPISODES);
            }
        }
    }
}
