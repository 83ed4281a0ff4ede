//! `jumpctl plot`: training curves (mean and spread over seeds vs environment steps, baselines
//! dotted; the paper's Figs. 4-5) and episode traces (voltage demand, torque and power vs time
//! with the limits; Figs. 7-9), as PNG or SVG by the file extension.
//!
//! Every figure `F` is written atomically, with `F.cmd` beside it: the command line that drew
//! it (`jumpctl report --figure F` prints it next to the figure).

#[path = "../plotting/mod.rs"]
pub(crate) mod plotting;

use std::path::{Path, PathBuf};

use anyhow::{Context, bail};

use crate::commands::fs::write_atomic;
use plotting::curves::{Metric, Spread, aggregate, read_curve};
use plotting::figure::{BaselineLine, CurveGroup, Panels, TraceFigure, TrainingFigure, render};
use plotting::traces::{TorqueSignal, read_trace};

/// Arguments of `jumpctl plot`.
#[derive(clap::Args, Debug)]
pub(crate) struct PlotArgs {
    #[command(subcommand)]
    what: PlotCommand,
}

#[derive(clap::Subcommand, Debug)]
enum PlotCommand {
    /// Reward vs environment steps over seeds (Figs. 4-5): one group from `--run`, or several
    /// from `--group`, baselines (`jumpctl eval` folders) as dotted lines.
    Training(TrainingArgs),
    /// One leg's thigh and calf voltage demand and torque and the total power vs time, from
    /// `jumpctl eval --traces` files, limits dotted (Figs. 7-9); several traces overlaid.
    Trace(TraceArgs),
}

/// Arguments of `jumpctl plot training`.
#[derive(clap::Args, Debug)]
struct TrainingArgs {
    /// Run folders of `jumpctl train` (one per seed), shown as one group named `--label`.
    #[arg(long = "run", num_args = 1..)]
    runs: Vec<PathBuf>,
    /// Legend name of the `--run` group.
    #[arg(long, default_value = "learned")]
    label: String,
    /// A group `label=dir,dir,...` (repeatable), e.g. `--group "high=runs/h-seed0,runs/h-seed1"`.
    #[arg(long = "group")]
    groups: Vec<String>,
    /// A `jumpctl eval` output folder (summary.json) as `[label=]dir`, drawn as a dotted line at
    /// its mean reward (repeatable); a label equal to a group's takes that group's colour.
    #[arg(long = "baseline")]
    baselines: Vec<String>,
    /// `rolling`: rolling mean of the training episodes' returns (the paper's "episode reward
    /// mean"); `eval`: the periodic deterministic evaluations (eval.csv).
    #[arg(long, value_enum, default_value_t = Metric::Rolling)]
    metric: Metric,
    /// Episodes in the rolling mean.
    #[arg(long, default_value_t = 100)]
    window: usize,
    /// The band over seeds.
    #[arg(long, value_enum, default_value_t = Spread::MinMax)]
    spread: Spread,
    /// Most points per curve (the common step grid is thinned to this many).
    #[arg(long, default_value_t = 400)]
    max_points: usize,
    /// Title.
    #[arg(long, default_value = "Episode reward mean while training")]
    title: String,
    /// Width (pixels).
    #[arg(long, default_value_t = 900)]
    width: u32,
    /// Height (pixels).
    #[arg(long, default_value_t = 540)]
    height: u32,
    /// Output file, `.png` or `.svg`.
    #[arg(long)]
    out: PathBuf,
}

/// Arguments of `jumpctl plot trace`.
#[derive(clap::Args, Debug)]
struct TraceArgs {
    /// Trace CSV files (`<eval out>/traces/episode_<k>.csv`, each with its `.json` sidecar).
    #[arg(long = "trace", num_args = 1.., required = true)]
    traces: Vec<PathBuf>,
    /// Legend names, one per trace in order (default: limit modes and jump).
    #[arg(long = "label", num_args = 1..)]
    labels: Vec<String>,
    /// Which leg's thigh and calf: FR, FL, RR or RL.
    #[arg(long, default_value = "RR")]
    leg: String,
    /// `all`: voltage, torque and power; `motors`: Fig. 7; `power`: Figs. 8-9.
    #[arg(long, value_enum, default_value_t = Panels::All)]
    panels: Panels,
    /// The torque shown (and whose power): requested, commanded or applied.
    #[arg(long, value_enum, default_value_t = TorqueSignal::Commanded)]
    torque: TorqueSignal,
    /// Only the ticks up to this time (s).
    #[arg(long)]
    t_max_s: Option<f64>,
    /// Title (default none).
    #[arg(long, default_value = "")]
    title: String,
    /// Width (pixels; default depends on --panels).
    #[arg(long)]
    width: Option<u32>,
    /// Height (pixels; default depends on --panels).
    #[arg(long)]
    height: Option<u32>,
    /// Output file, `.png` or `.svg`.
    #[arg(long)]
    out: PathBuf,
}

pub(crate) fn run(args: &PlotArgs) -> anyhow::Result<()> {
    match &args.what {
        PlotCommand::Training(a) => training(a)?,
        PlotCommand::Trace(a) => trace(a)?,
    }
    Ok(())
}

/// `label=value` or `value` (label `None`).
fn split_label(s: &str) -> (Option<&str>, &str) {
    match s.split_once('=') {
        Some((l, v)) if !l.is_empty() => (Some(l), v),
        _ => (None, s),
    }
}

/// The mean reward of a `jumpctl eval` folder (`summary.json`, `reward.mean`).
pub(crate) fn baseline_reward(dir: &Path) -> anyhow::Result<f64> {
    let path = dir.join("summary.json");
    let text =
        std::fs::read_to_string(&path).with_context(|| format!("reading {}", path.display()))?;
    let v: serde_json::Value =
        serde_json::from_str(&text).with_context(|| format!("parsing {}", path.display()))?;
    match v["reward"]["mean"].as_f64() {
        Some(r) if r.is_finite() => Ok(r),
        _ => bail!(
            "{}: no finite `reward.mean` (got {})",
            path.display(),
            v["reward"]["mean"]
        ),
    }
}

fn training(a: &TrainingArgs) -> anyhow::Result<()> {
    let mut specs: Vec<(String, Vec<PathBuf>)> = Vec::new();
    if !a.runs.is_empty() {
        specs.push((a.label.clone(), a.runs.clone()));
    }
    for g in &a.groups {
        let (label, dirs) = split_label(g);
        let Some(label) = label else {
            bail!("--group {g:?}: write it as label=dir,dir,...");
        };
        let dirs: Vec<PathBuf> = dirs
            .split(',')
            .map(str::trim)
            .filter(|d| !d.is_empty())
            .map(PathBuf::from)
            .collect();
        if dirs.is_empty() {
            bail!("--group {g:?}: no run folders after '='");
        }
        specs.push((label.to_owned(), dirs));
    }
    if specs.is_empty() {
        bail!("nothing to plot: give --run DIR... or --group label=dir,...");
    }
    let mut groups = Vec::new();
    for (label, dirs) in specs {
        let curves = dirs
            .iter()
            .map(|d| read_curve(d, a.metric, a.window))
            .collect::<anyhow::Result<Vec<_>>>()?;
        let agg = aggregate(&curves, a.max_points).with_context(|| format!("group {label:?}"))?;
        let (lo, hi) = (
            agg.steps.first().copied().unwrap_or(0.0),
            agg.steps.last().copied().unwrap_or(0.0),
        );
        let finals = curves
            .iter()
            .map(|c| format!("{:.1}", c.values.last().copied().unwrap_or(f64::NAN)))
            .collect::<Vec<_>>()
            .join(", ");
        println!(
            "{label}: {} run(s), common range {lo:.0}..{hi:.0} steps (cut to the shortest), \
             mean at the end {:.1}; each run's last value: {finals}",
            agg.seeds,
            agg.mean.last().copied().unwrap_or(f64::NAN)
        );
        groups.push(CurveGroup {
            label,
            aggregate: agg,
        });
    }
    let mut baselines = Vec::new();
    for b in &a.baselines {
        let (label, dir) = split_label(b);
        let reward = baseline_reward(Path::new(dir))?;
        let label = label.unwrap_or("feed-forward").to_owned();
        println!("baseline {label}: mean reward {reward:.2} ({dir})");
        baselines.push(BaselineLine { label, reward });
    }
    let fig = TrainingFigure {
        title: a.title.clone(),
        y_desc: a.metric.describe(a.window),
        groups,
        baselines,
        spread: a.spread,
    };
    render(&fig, &a.out, (a.width, a.height))?;
    finish(&a.out)
}

fn trace(a: &TraceArgs) -> anyhow::Result<()> {
    let leg = a.leg.to_ascii_uppercase();
    if !["FR", "FL", "RR", "RL"].contains(&leg.as_str()) {
        bail!("--leg {}: use FR, FL, RR or RL", a.leg);
    }
    if !a.labels.is_empty() && a.labels.len() != a.traces.len() {
        bail!(
            "{} --label for {} --trace: give one per trace or none",
            a.labels.len(),
            a.traces.len()
        );
    }
    let mut traces = Vec::new();
    for (i, path) in a.traces.iter().enumerate() {
        let t = read_trace(path, &leg, a.torque)?;
        let label = a
            .labels
            .get(i)
            .cloned()
            .unwrap_or_else(|| t.default_label());
        let peak = |xs: &[f64]| xs.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
        let phases = t
            .phases
            .iter()
            .map(|p| format!("{} {:.3} s", p.name, p.t_s))
            .collect::<Vec<_>>()
            .join(", ");
        println!(
            "{label} ({}): {} ticks; peak |V| thigh {:.1} calf {:.1} (battery {:.1} V); peak |tau| \
             thigh {:.1} calf {:.1} (limit {:.1} N m); peak power {:.0} W (battery {:.0} W); {phases}",
            t.path.display(),
            t.t_s.len(),
            peak(&t.thigh_v),
            peak(&t.calf_v),
            t.meta.limits.battery_voltage_v,
            peak(&t.thigh_nm),
            peak(&t.calf_nm),
            t.meta.limits.torque_limit_nm,
            t.power_w.iter().copied().fold(f64::MIN, f64::max),
            t.meta.limits.battery_power_w,
        );
        traces.push((label, t));
    }
    let (w, h) = a.panels.default_size();
    let fig = TraceFigure {
        title: a.title.clone(),
        traces,
        leg,
        panels: a.panels,
        torque: a.torque,
        t_max_s: a.t_max_s,
    };
    render(&fig, &a.out, (a.width.unwrap_or(w), a.height.unwrap_or(h)))?;
    finish(&a.out)
}

/// Writes `<out>.cmd` (this process's command line) and reports the figure.
fn finish(out: &Path) -> anyhow::Result<()> {
    let mut cmd = out.as_os_str().to_owned();
    cmd.push(".cmd");
    write_atomic(Path::new(&cmd), format!("{}\n", command_line()).as_bytes())?;
    println!("wrote {}", out.display());
    Ok(())
}

/// This process's command line, shell-quoted, with the program written `jumpctl`.
pub(crate) fn command_line() -> String {
    std::iter::once("jumpctl".to_owned())
        .chain(std::env::args().skip(1).map(|a| shell_quote(&a)))
        .collect::<Vec<_>>()
        .join(" ")
}

/// `s` quoted for a POSIX shell when it needs it.
pub(crate) fn shell_quote(s: &str) -> String {
    let plain = !s.is_empty()
        && s.chars()
            .all(|c| c.is_ascii_alphanumeric() || "-_./=,:+@%".contains(c));
    if plain {
        s.to_owned()
    } else {
        format!("'{}'", s.replace('\'', r"'\''"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quoting() {
        assert_eq!(shell_quote("runs/a-seed0"), "runs/a-seed0");
        assert_eq!(shell_quote("high gains=x"), "'high gains=x'");
        assert_eq!(shell_quote("it's"), r"'it'\''s'");
        assert_eq!(shell_quote(""), "''");
    }

    #[test]
    fn labels_split_on_the_first_equals_sign() {
        assert_eq!(split_label("a=b=c"), (Some("a"), "b=c"));
        assert_eq!(split_label("dir"), (None, "dir"));
        assert_eq!(split_label("=dir"), (None, "=dir"));
    }
}
