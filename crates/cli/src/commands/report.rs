//! `jumpctl report`: gathers evaluation summaries (the evaluation table), training runs and the
//! figures of `jumpctl plot` into one Markdown page (e.g. `docs/results/README.md`), each table
//! and figure with the command that regenerates it written next to it.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use anyhow::Context;
use jump_data::EvalSummary;

use crate::commands::fs::write_atomic;
use crate::commands::plot::command_line;
use crate::commands::plot::plotting::curves::rolling_mean;
use crate::commands::plot::plotting::table::Table;

/// Arguments of `jumpctl report`.
#[derive(clap::Args, Debug)]
pub(crate) struct ReportArgs {
    /// Output folders of `jumpctl eval` (each with summary.json), as `dir`, `label=dir` or
    /// `policy@setting=dir` (the table then has policy and setting columns).
    #[arg(long = "eval", num_args = 1..)]
    evals: Vec<String>,
    /// Run folders of `jumpctl train` (each with episodes.csv and eval.csv).
    #[arg(long = "train", num_args = 1..)]
    trains: Vec<PathBuf>,
    /// Figures drawn by `jumpctl plot` (each with its `.cmd` file), as `path` or
    /// `path=caption`; copied next to the page when they are elsewhere.
    #[arg(long = "figure", num_args = 1..)]
    figures: Vec<String>,
    /// The Markdown file to write.
    #[arg(long)]
    out: PathBuf,
    /// Title of the page.
    #[arg(long, default_value = "jumpctl report")]
    title: String,
    /// A Markdown file (hand-written findings) included after the title.
    #[arg(long)]
    notes: Option<PathBuf>,
    /// The commands that regenerate the inputs (e.g. the `jumpctl eval` runs), written into the
    /// page above the tables.
    #[arg(long)]
    command: Option<String>,
}

fn read(path: &Path) -> anyhow::Result<String> {
    std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))
}

/// One evaluation: its labels and the summary.json `jumpctl eval` wrote.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct EvalRow {
    /// Policy column.
    pub(crate) policy: String,
    /// Setting column.
    pub(crate) setting: String,
    /// The evaluation.
    pub(crate) summary: EvalSummary,
}

/// Reads `spec` (`dir`, `label=dir` or `policy@setting=dir`).
pub(crate) fn read_eval(spec: &str) -> anyhow::Result<EvalRow> {
    let (label, dir) = match spec.split_once('=') {
        Some((l, d)) if !l.is_empty() => (l, d),
        _ => (spec, spec),
    };
    let (policy, setting) = label.split_once('@').unwrap_or((label, "-"));
    let summary = EvalSummary::load(&Path::new(dir).join("summary.json"))?;
    Ok(EvalRow {
        policy: policy.to_owned(),
        setting: setting.to_owned(),
        summary,
    })
}

/// The reward by block step of the rows on blocks (Markdown; empty when none is), one column
/// per bin: mean reward and the bin's episodes.
pub(crate) fn block_step_table(rows: &[EvalRow]) -> String {
    let Some(first) = rows.iter().find(|r| !r.summary.by_block_step.is_empty()) else {
        return String::new();
    };
    let mut md = String::from("| policy | setting |");
    for b in &first.summary.by_block_step {
        let _ = write!(md, " {} |", b.label());
    }
    md.push_str("\n|---|---|");
    md.push_str(&"---|".repeat(first.summary.by_block_step.len()));
    md.push('\n');
    for r in rows.iter().filter(|r| !r.summary.by_block_step.is_empty()) {
        let _ = write!(md, "| {} | {} |", r.policy, r.setting);
        for b in &r.summary.by_block_step {
            if b.episodes == 0 {
                md.push_str(" - |");
            } else {
                let _ = write!(md, " {:.1} ({}) |", b.reward.mean, b.episodes);
            }
        }
        md.push('\n');
    }
    md
}

/// The evaluation table (Markdown).
pub(crate) fn eval_table(rows: &[EvalRow]) -> String {
    let mut md = String::from(
        "| policy | setting | episodes | reward (mean ± std) | after the hold | landed | flips | landing error (m) | peak voltage (V): mean, max | peak power (W): mean, max | unstable |\n\
         |---|---|---|---|---|---|---|---|---|---|---|\n",
    );
    for r in rows {
        let s = &r.summary;
        let _ = writeln!(
            md,
            "| {} | {} | {} | {:.1} ± {:.1} | {:.1} ± {:.1} | {:.0} % | {} | {:.3} ± {:.3} | {:.1}, {:.1} | {:.0}, {:.0} | {} |",
            r.policy,
            r.setting,
            s.episodes,
            s.reward.mean,
            s.reward.std,
            s.post_hold_score.mean,
            s.post_hold_score.std,
            100.0 * s.landed_rate,
            s.flips,
            s.landing_error_m.mean,
            s.landing_error_m.std,
            s.peak_voltage_v.mean,
            s.max_peak_voltage_v,
            s.peak_power_w.mean,
            s.max_peak_power_w,
            s.unstable
        );
    }
    md
}

fn train_row(dir: &Path) -> anyhow::Result<String> {
    let episodes = Table::read(&dir.join("episodes.csv"))?;
    let (steps, count, tail) = if episodes.is_empty() {
        (0.0, 0, f64::NAN)
    } else {
        let steps = episodes.numbers("env_steps")?;
        let returns = episodes.numbers("return")?;
        let tail = rolling_mean(&returns, 20)
            .last()
            .copied()
            .unwrap_or(f64::NAN);
        (steps.last().copied().unwrap_or(0.0), returns.len(), tail)
    };
    let eval_path = dir.join("eval.csv");
    let last_eval = if eval_path.exists() {
        let eval = Table::read(&eval_path)?;
        if eval.is_empty() {
            "-".to_owned()
        } else {
            let s = eval.numbers("env_steps")?;
            let m = eval.numbers("mean_return")?;
            let sd = eval.numbers("std_return")?;
            let k = s.len() - 1;
            format!("{:.1} ± {:.1} at {:.0} steps", m[k], sd[k], s[k])
        }
    } else {
        "-".to_owned()
    };
    let tail = if tail.is_nan() {
        "-".to_owned()
    } else {
        format!("{tail:.1}")
    };
    Ok(format!(
        "| {} | {steps:.0} | {count} | {tail} | {last_eval} |",
        dir.display()
    ))
}

/// The `.cmd` file of a figure.
fn cmd_path(figure: &Path) -> PathBuf {
    let mut s = figure.as_os_str().to_owned();
    s.push(".cmd");
    PathBuf::from(s)
}

/// Puts `figure` (and its `.cmd`) beside the page; returns (file name, command).
fn place_figure(figure: &Path, page_dir: &Path) -> anyhow::Result<(String, String)> {
    let cmd = cmd_path(figure);
    let command = read(&cmd)
        .with_context(|| {
            format!(
                "{} has no {} (draw it with `jumpctl plot`, which writes the command beside it)",
                figure.display(),
                cmd.display()
            )
        })?
        .trim()
        .to_owned();
    let name = figure
        .file_name()
        .with_context(|| format!("{}: not a file name", figure.display()))?
        .to_string_lossy()
        .into_owned();
    let target = page_dir.join(&name);
    let same = match (figure.canonicalize(), target.canonicalize()) {
        (Ok(a), Ok(b)) => a == b,
        _ => false,
    };
    if !same {
        let bytes =
            std::fs::read(figure).with_context(|| format!("reading {}", figure.display()))?;
        write_atomic(&target, &bytes)?;
        write_atomic(&cmd_path(&target), format!("{command}\n").as_bytes())?;
    }
    Ok((name, command))
}

pub(crate) fn run(args: &ReportArgs) -> anyhow::Result<()> {
    let page_dir = args
        .out
        .parent()
        .filter(|p| !p.as_os_str().is_empty())
        .unwrap_or(Path::new("."))
        .to_path_buf();
    let mut md = format!("# {}\n\n", args.title);
    let _ = writeln!(
        md,
        "This page was written by:\n\n```sh\n{}\n```\n",
        command_line()
    );
    if let Some(n) = &args.notes {
        md.push_str(read(n)?.trim_end());
        md.push_str("\n\n");
    }
    if let Some(c) = &args.command {
        let _ = writeln!(md, "Its inputs were made with:\n\n```sh\n{c}\n```\n");
    }
    if !args.evals.is_empty() {
        let rows = args
            .evals
            .iter()
            .map(|e| read_eval(e))
            .collect::<anyhow::Result<Vec<_>>>()?;
        md.push_str("## Evaluation\n\n");
        md.push_str(&eval_table(&rows));
        md.push_str(
            "\nReward: the paper's terminal reward per episode (w = 100 at the goal), taken at the \
             end of the jump trajectory. After the hold: the same formula after the 0.5 s landing \
             hold. Landed: within jump-env's landing criteria after the hold; flips: the trunk's \
             up axis below the horizon after the hold. Peak voltage and power: per episode, of \
             the commanded torques; mean over episodes and the largest.\n\n",
        );
        let steps = block_step_table(&rows);
        if !steps.is_empty() {
            md.push_str("### Reward by block step\n\n");
            md.push_str(&steps);
            md.push_str(
                "\nThe episodes on blocks by their block step: the front feet's block height minus \
                 the rear feet's (a positive step starts the trunk pitched nose-up). Mean reward \
                 (episodes in the bin); rows of the same robot, noise and episode seeds hold \
                 the same starts.\n\n",
            );
        }
    }
    if !args.trains.is_empty() {
        md.push_str("## Training runs\n\n| run | env steps | episodes | mean return, last 20 episodes | last deterministic eval |\n|---|---|---|---|---|\n");
        for dir in &args.trains {
            md.push_str(&train_row(dir)?);
            md.push('\n');
        }
        md.push('\n');
    }
    if !args.figures.is_empty() {
        md.push_str("## Figures\n\n");
        for f in &args.figures {
            let (path, caption) = match f.split_once('=') {
                Some((p, c)) => (Path::new(p), c.to_owned()),
                None => (Path::new(f.as_str()), String::new()),
            };
            let (name, command) = place_figure(path, &page_dir)?;
            let caption = if caption.is_empty() {
                name.clone()
            } else {
                caption
            };
            let _ = writeln!(
                md,
                "### {caption}\n\n![{caption}]({name})\n\nRegenerate with:\n\n```sh\n{command}\n```\n"
            );
        }
    }
    write_atomic(&args.out, md.as_bytes())?;
    println!("wrote {}", args.out.display());
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Rows on blocks get one column per block-step bin (mean reward and episodes); rows
    /// without blocks are left out, and without any the table is empty.
    #[test]
    fn the_block_step_table_shows_each_bin_of_the_rows_on_blocks() {
        let bin = |lower_m, upper_m, episodes, mean| jump_data::BlockStepBin {
            lower_m,
            upper_m,
            episodes,
            reward: jump_data::MeanStd { mean, std: 1.0 },
            landed_rate: 0.5,
            flips: 0,
        };
        let dir = tempfile::tempdir().unwrap();
        let write = |name: &str, bins: Vec<jump_data::BlockStepBin>| {
            let mut s = jump_data::EvalSummary::of(&[]);
            s.by_block_step = bins;
            let d = dir.path().join(name);
            std::fs::create_dir_all(&d).unwrap();
            std::fs::write(d.join("summary.json"), serde_json::to_string(&s).unwrap()).unwrap();
            format!("{name}@setting={}", d.display())
        };
        let ideal = read_eval(&write("ideal", vec![])).unwrap();
        assert_eq!(block_step_table(std::slice::from_ref(&ideal)), "");
        let blocks = read_eval(&write(
            "blocks",
            vec![
                bin(None, Some(-0.05), 12, 44.81),
                bin(Some(-0.05), None, 0, 0.0),
            ],
        ))
        .unwrap();
        let t = block_step_table(&[ideal, blocks]);
        assert_eq!(
            t,
            "| policy | setting | < -5 cm | >= -5 cm |\n|---|---|---|---|\n\
             | blocks | setting | 44.8 (12) | - |\n"
        );
    }

    #[test]
    fn eval_rows_read_every_number_and_name_missing_keys() {
        let dir = tempfile::tempdir().unwrap();
        let s = r#"{"episodes": 100, "reward": {"mean": 42.5, "std": 3.25},
            "post_hold_score": {"mean": 12.5, "std": 40.0}, "landed_rate": 0.31, "flips": 7,
            "landing_error_m": {"mean": 0.071, "std": 0.02},
            "peak_voltage_v": {"mean": 20.1, "std": 1.0}, "max_peak_voltage_v": 21.5,
            "peak_power_w": {"mean": 1100.0, "std": 50.0}, "max_peak_power_w": 1290.0,
            "unstable": 2}"#;
        std::fs::write(dir.path().join("summary.json"), s).unwrap();
        let spec = format!("learned@blocks-10cm={}", dir.path().display());
        let r = read_eval(&spec).unwrap();
        assert_eq!(
            (r.policy.as_str(), r.setting.as_str()),
            ("learned", "blocks-10cm")
        );
        assert_eq!(r.summary.episodes, 100);
        assert_eq!((r.summary.reward.mean, r.summary.reward.std), (42.5, 3.25));
        assert_eq!(
            (r.summary.peak_power_w.mean, r.summary.max_peak_power_w),
            (1100.0, 1290.0)
        );
        let t = eval_table(&[r]);
        assert!(
            t.contains("| learned | blocks-10cm | 100 | 42.5 ± 3.2 | 12.5 ± 40.0 | 31 % | 7 | 0.071 ± 0.020 | 20.1, 21.5 | 1100, 1290 | 2 |"),
            "{t}"
        );
        std::fs::write(
            dir.path().join("summary.json"),
            s.replace("\"landed_rate\": 0.31,", ""),
        )
        .unwrap();
        let e = read_eval(&spec).unwrap_err().to_string();
        assert!(
            e.contains("summary.json: invalid JSON: missing field `landed_rate`"),
            "{e}"
        );
    }

    /// Every experiment config in the repository parses as `jumpctl train --config` reads it
    /// (and, with the simulator build, its `[jump.env]` as jump-env settings).
    #[test]
    fn every_config_in_configs_loads() {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../configs");
        let mut n = 0;
        for entry in std::fs::read_dir(&dir).unwrap() {
            let path = entry.unwrap().path();
            if path.extension().and_then(|e| e.to_str()) != Some("toml") {
                continue;
            }
            let cfg = crate::commands::train::load_config(&path)
                .unwrap_or_else(|e| panic!("{}: {e:#}", path.display()));
            if cfg.env == crate::commands::train::EnvKind::Jump {
                let noise = cfg.jump.noise.as_deref().unwrap_or("ideal");
                assert!(
                    ["ideal", "blocks-5cm", "blocks-10cm"].contains(&noise),
                    "{}: noise {noise}",
                    path.display()
                );
                assert!(
                    cfg.jump
                        .gains
                        .as_deref()
                        .is_none_or(|g| g.parse::<jump_control::GainPreset>().is_ok()),
                    "{}",
                    path.display()
                );
                #[cfg(feature = "mujoco")]
                {
                    let s: jump_env::EnvSettings = serde_json::from_value(cfg.jump.env.clone())
                        .unwrap_or_else(|e| panic!("{}: [jump.env]: {e}", path.display()));
                    s.validate().unwrap();
                    let stem = path.file_stem().unwrap().to_string_lossy().into_owned();
                    let stem = stem.strip_prefix("short-").unwrap_or(&stem);
                    let stem = stem.strip_suffix("-capped").unwrap_or(stem);
                    let stem = stem.strip_suffix("-bandit").unwrap_or(stem);
                    if let Some(mode) = stem.strip_prefix("ablation-") {
                        let want: motor_limits::LimitMode = mode.parse().unwrap();
                        assert_eq!(s.controller.limit_mode, want, "{}", path.display());
                    }
                }
            }
            n += 1;
        }
        assert!(n >= 11, "only {n} configs in {}", dir.display());
        // the bandit settings inherit their base's decision rate and offset bound
        let cfg = crate::commands::train::load_config(&dir.join("ideal-low-bandit.toml")).unwrap();
        assert_eq!(cfg.jump.env["physics_steps_per_action"], 1000);
        assert_eq!(cfg.jump.gains.as_deref(), Some("low"));
        let cfg = crate::commands::train::load_config(&dir.join("ablation-saturate-bandit.toml"))
            .unwrap();
        assert_eq!(cfg.jump.env["controller"]["limit_mode"], "saturate");
        assert_eq!(cfg.jump.env["controller"]["max_offset_m"], 0.02);
        // a capped ablation config: its limit mode over the capped learner over the bandit base
        let cfg =
            crate::commands::train::load_config(&dir.join("ablation-voltage-bandit-capped.toml"))
                .unwrap();
        assert_eq!(cfg.jump.env["controller"]["limit_mode"], "voltage");
        assert_eq!(cfg.jump.env["physics_steps_per_action"], 1000);
        assert_eq!(cfg.jump.noise.as_deref(), Some("blocks-10cm"));
        assert_eq!(cfg.sac.mean_penalty, 10.0);
    }
}
