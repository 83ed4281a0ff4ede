//! `jumpctl gap`: compare measured logs with the model, name and fit the missing effect, write
//! the corrected model and a Markdown report.

use std::path::PathBuf;

use anyhow::Context;
use model_gap::log::{MeasuredLog, ReadOptions, SkippedRow, read_log};
use model_gap::{EffectKind, GapSettings, Outcome, Overlay, analyze_for, write_report};

/// Arguments of `jumpctl gap`.
#[derive(clap::Args, Debug)]
pub(crate) struct GapArgs {
    /// Measured log(s) in the measured-log format (docs/measured-log-format.md). Several logs
    /// are analysed together (windows never cross from one log to the next).
    #[arg(long, required = true, num_args = 1..)]
    measured: Vec<PathBuf>,
    /// Output directory for report.md, the plots, model-overlay.toml and analysis.json.
    #[arg(long)]
    out: PathBuf,
    /// Skip corrupt rows (they are listed and counted in the report) instead of failing.
    #[arg(long)]
    skip_corrupt_rows: bool,
    /// With --skip-corrupt-rows, fail anyway above this many corrupt rows per log.
    #[arg(long, default_value_t = 100)]
    max_skipped_rows: usize,
    /// Shooting window length (s).
    #[arg(long, default_value_t = 0.1)]
    window_s: f64,
    /// Window budget: at most this many shooting windows are compared (bounds the time of a
    /// long log). When the logs hold more, the most excited windows (push-offs, impacts,
    /// joint-limit approaches) are kept first and the rest are spread over the excitation
    /// distribution, chosen by content, never by position or by the order of --measured.
    #[arg(long, default_value_t = 120)]
    max_windows: usize,
    /// Share of --max-windows reserved for the most excited windows, in [0, 1].
    #[arg(long, default_value_t = 0.25)]
    rare_window_share: f64,
    /// Worker threads.
    #[arg(long, default_value_t = 2)]
    threads: usize,
    /// At most this many effects are added.
    #[arg(long, default_value_t = 2)]
    max_effects: usize,
    /// Candidate effects (comma-separated names); default: the whole library.
    #[arg(long)]
    library: Option<String>,
    /// Seed of the noise-floor simulation.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Start from a model overlay (model-overlay.toml of an earlier `jumpctl gap`): the model
    /// being corrected is the nominal one plus the overlay's effects; the written overlay holds
    /// both the old and the newly identified effects.
    #[arg(long)]
    model_overlay: Option<PathBuf>,
}

pub(crate) fn run(args: &GapArgs, robot: &super::Robot) -> anyhow::Result<()> {
    let folder = robot.load()?;
    let options = ReadOptions {
        skip_corrupt_rows: args.skip_corrupt_rows,
        max_skipped_rows: args.max_skipped_rows,
        ..ReadOptions::default()
    };
    let mut logs = Vec::new();
    let mut skipped: Vec<SkippedRow> = Vec::new();
    for p in &args.measured {
        let l = read_log(p, &options).with_context(|| format!("reading {}", p.display()))?;
        if !l.skipped.is_empty() {
            println!(
                "{}: skipped {} corrupt row(s), first at line {}: {}",
                p.display(),
                l.skipped.len(),
                l.skipped[0].line,
                l.skipped[0].reason
            );
        }
        skipped.extend(l.skipped);
        logs.push(l.log);
    }
    // Joined in a canonical (content) order: the verdict does not depend on the order of
    // --measured.
    let log = MeasuredLog::concat_canonical(logs);
    let mut settings = GapSettings::default();
    settings.compare.window_s = args.window_s;
    settings.compare.threads = args.threads;
    settings.compare.max_windows = args.max_windows;
    settings.compare.rare_window_share = args.rare_window_share;
    settings.max_effects = args.max_effects;
    settings.seed = args.seed;
    if let Some(p) = &args.model_overlay {
        let o = Overlay::load(p).with_context(|| format!("loading {}", p.display()))?;
        o.check_robot(folder.name())
            .with_context(|| format!("--model-overlay {}", p.display()))?;
        settings.base = o.effects()?;
        let dt = settings.scene.timestep_s;
        settings.scene = o.scene.clone();
        settings.scene.timestep_s = dt;
    }
    if let Some(lib) = &args.library {
        settings.library = lib
            .split(',')
            .map(|s| s.trim().parse::<EffectKind>())
            .collect::<Result<_, _>>()
            .context("parsing --library")?;
    }
    let t = std::time::Instant::now();
    let analysis = analyze_for(&folder, &log, &settings).context("analysing the model gap")?;
    let name = args
        .measured
        .iter()
        .map(|p| p.display().to_string())
        .collect::<Vec<_>>()
        .join(", ");
    let files = write_report(&args.out, &name, &log, &skipped, &analysis, &settings.scene)
        .with_context(|| format!("writing the report into {}", args.out.display()))?;
    match analysis.outcome {
        Outcome::NoSignificantEffect => println!(
            "no significant missing effect (held-out gap {:.2}x the noise floor)",
            analysis.nominal_held_out_cost / analysis.noise_floor_cost.max(1e-300)
        ),
        Outcome::UnexplainedResidual => println!(
            "unexplained residual: the gap is {:.1}x the noise floor{} but no library effect explains it; see the report",
            analysis.nominal_held_out_cost / analysis.noise_floor_cost.max(1e-300),
            if analysis.detection == model_gap::identify::Detection::Localized {
                format!(
                    ", localised in {} window(s) far above their own noise floors,",
                    analysis.localized.significant_windows()
                )
            } else {
                String::new()
            }
        ),
        Outcome::Identified => {
            for e in &analysis.identified {
                println!(
                    "identified {} = {:.4} {} (95 % CI [{:.4}, {:.4}])",
                    e.kind,
                    e.value,
                    e.kind.info().unit,
                    e.ci95[0],
                    e.ci95[1]
                );
            }
            println!(
                "held-out gap above noise reduced by {:.1} %",
                100.0 * analysis.gap_reduction()
            );
            if let model_gap::identify::Evidence::InSample {
                windows, explained, ..
            } = &analysis.evidence
            {
                println!(
                    "note: named on in-sample evidence only: it explains {:.1} % of the excess of {} window(s) far above their noise floors, which the held-out windows do not show (see the report)",
                    100.0 * explained,
                    windows.len()
                );
            }
        }
    }
    let overlay = Overlay::load(&files.overlay)?;
    let env = jump_env::EnvSettings::for_robot(&folder)
        .with_overlay(&overlay, jump_env::EnvOverlayOptions::default())?;
    if !env.unsupported.is_empty() {
        println!(
            "note: jump-env (eval/train) cannot represent yet: {}",
            env.unsupported
                .iter()
                .map(|u| format!("{} ({})", u.kind, u.reason))
                .collect::<Vec<_>>()
                .join("; ")
        );
    }
    println!(
        "report {} , overlay {} ({:.1} s)",
        files.report.display(),
        files.overlay.display(),
        t.elapsed().as_secs_f64()
    );
    Ok(())
}
