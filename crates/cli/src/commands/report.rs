//! `jumpctl report`: gathers evaluation summaries and training runs into one Markdown page.
//! (The paper's figures — training curves, voltage/power plots — are not drawn yet.)

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use anyhow::Context;

use crate::commands::fs::write_atomic;

/// Arguments of `jumpctl report`.
#[derive(clap::Args, Debug)]
pub(crate) struct ReportArgs {
    /// Output folders of `jumpctl eval` (each with summary.json), as `label=dir` or `dir`.
    #[arg(long = "eval", num_args = 1..)]
    evals: Vec<String>,
    /// Run folders of `jumpctl train` (each with episodes.csv and eval.csv).
    #[arg(long = "train", num_args = 1..)]
    trains: Vec<PathBuf>,
    /// The Markdown file to write.
    #[arg(long)]
    out: PathBuf,
    /// The command that regenerates the inputs, written into the page.
    #[arg(long)]
    command: Option<String>,
}

fn read(path: &Path) -> anyhow::Result<String> {
    std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))
}

fn f(v: &serde_json::Value, path: &[&str]) -> f64 {
    path.iter()
        .fold(v, |v, k| &v[*k])
        .as_f64()
        .unwrap_or(f64::NAN)
}

pub(crate) fn run(args: &ReportArgs) -> anyhow::Result<()> {
    let mut md = String::from("# jumpctl report\n\n");
    if let Some(c) = &args.command {
        let _ = writeln!(md, "Regenerate with:\n\n```sh\n{c}\n```\n");
    }
    if !args.evals.is_empty() {
        md.push_str("## Evaluations\n\n| run | episodes | reward | success | landing error (m) | peak V (max) | peak W (max) | unstable |\n|---|---|---|---|---|---|---|---|\n");
        for e in &args.evals {
            let (label, dir) = e.split_once('=').unwrap_or((e, e));
            let path = Path::new(dir).join("summary.json");
            let v: serde_json::Value = serde_json::from_str(&read(&path)?)
                .with_context(|| format!("parsing {}", path.display()))?;
            let _ = writeln!(
                md,
                "| {label} | {} | {:.1} ± {:.1} | {:.0} % | {:.3} ± {:.3} | {:.1} | {:.0} | {} |",
                v["episodes"],
                f(&v, &["reward", "mean"]),
                f(&v, &["reward", "std"]),
                100.0 * f(&v, &["success_rate"]),
                f(&v, &["landing_error_m", "mean"]),
                f(&v, &["landing_error_m", "std"]),
                f(&v, &["max_peak_voltage_v"]),
                f(&v, &["max_peak_power_w"]),
                v["unstable"],
            );
        }
        md.push('\n');
    }
    if !args.trains.is_empty() {
        md.push_str("## Training runs\n\n| run | env steps | episodes | mean return, last 20 | last deterministic eval |\n|---|---|---|---|---|\n");
        for dir in &args.trains {
            let episodes = read(&dir.join("episodes.csv"))?;
            let rows: Vec<Vec<f64>> = episodes
                .lines()
                .skip(1)
                .map(|l| l.split(',').filter_map(|x| x.parse().ok()).collect())
                .collect();
            let returns: Vec<f64> = rows.iter().filter_map(|r| r.get(2).copied()).collect();
            let tail = &returns[returns.len().saturating_sub(20)..];
            let mean = tail.iter().sum::<f64>() / tail.len().max(1) as f64;
            let steps = rows.last().and_then(|r| r.first().copied()).unwrap_or(0.0);
            let eval = read(&dir.join("eval.csv")).unwrap_or_default();
            let last_eval = eval.lines().skip(1).last().unwrap_or("-").to_owned();
            let _ = writeln!(
                md,
                "| {} | {steps:.0} | {} | {mean:.1} | {last_eval} |",
                dir.display(),
                returns.len()
            );
        }
        md.push_str("\n(eval.csv columns: env_steps, episodes, mean return, std, min, max.)\n");
    }
    write_atomic(&args.out, md.as_bytes())?;
    println!("wrote {}", args.out.display());
    Ok(())
}
