//! The Markdown report with PNG plots, the overlay and a JSON dump of the analysis, all written
//! into one output directory.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use sim_mujoco::SceneSettings;

use crate::compare::{ChannelGroup, NUM_CHANNELS, channel_name};
use crate::effects::EffectKind;
use crate::error::{Error, Result};
use crate::identify::{GapAnalysis, Outcome};
use crate::log::write::write_atomic;
use crate::log::{MeasuredLog, SkippedRow, joint_label};
use crate::overlay::Overlay;
use crate::plot::{CORRECTED, MEASURED, NOMINAL, grouped_bars, lines};

/// Paths of the files written by [`write_report`].
#[derive(Clone, Debug, PartialEq)]
pub struct ReportFiles {
    /// `report.md`.
    pub report: PathBuf,
    /// `model-overlay.toml`.
    pub overlay: PathBuf,
    /// `analysis.json`.
    pub json: PathBuf,
    /// The PNG plots.
    pub plots: Vec<PathBuf>,
}

fn fmt_value(v: f64) -> String {
    if v == 0.0 {
        "0".into()
    } else if v.abs() >= 100.0 {
        format!("{v:.1}")
    } else if v.abs() >= 0.1 {
        format!("{v:.3}")
    } else {
        format!("{v:.3e}")
    }
}

fn nominal_text(k: EffectKind) -> String {
    match k.info().nominal {
        Some(v) => fmt_value(v),
        None => "none (no limit)".into(),
    }
}

fn pct(x: f64) -> String {
    format!("{:.1} %", 100.0 * x)
}

/// Writes `report.md`, the plots, `model-overlay.toml` and `analysis.json` into `dir` (created if
/// needed). `log_name` names the input in the report; `skipped` are rows the reader skipped.
///
/// # Errors
/// [`Error::Io`], [`Error::Plot`], [`Error::Format`].
pub fn write_report(
    dir: &Path,
    log_name: &str,
    log: &MeasuredLog,
    skipped: &[SkippedRow],
    analysis: &GapAnalysis,
    scene: &SceneSettings,
) -> Result<ReportFiles> {
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    let a = analysis;
    let mut plots = Vec::new();
    let mut md = String::new();
    let w = &mut md;
    header(w, log_name, a, skipped);
    verdict(w, a, log);
    localized_note(w, a, log);
    identified_effects(w, a);
    gap_before_and_after(w, a);
    per_window_plot(w, dir, a, &mut plots)?;
    let worst = where_the_gap_lives(w, dir, a, &mut plots)?;
    worst_channel_trace(w, dir, a, log, &worst, &mut plots)?;
    candidates(w, dir, a, &mut plots)?;
    let overlay_path = corrected_model(w, dir, a, scene, log_name)?;
    method(w, a);
    let report = dir.join("report.md");
    write_atomic(&report, md.as_bytes())?;
    let json = dir.join("analysis.json");
    let text = serde_json::to_string_pretty(a).map_err(|e| Error::Format {
        path: json.clone(),
        message: e.to_string(),
    })?;
    write_atomic(&json, text.as_bytes())?;
    Ok(ReportFiles {
        report,
        overlay: overlay_path,
        json,
        plots,
    })
}

/// The held-out cost of the nominal model over the noise floor.
fn held_out_over_floor(a: &GapAnalysis) -> f64 {
    a.nominal_held_out_cost / a.noise_floor_cost.max(1e-300)
}

/// The windows of the localised test above their own noise floors, as "t = .. s (..x its
/// floor)".
fn significant_windows(a: &GapAnalysis, log: &MeasuredLog) -> Vec<String> {
    a.localized
        .windows
        .iter()
        .filter(|e| e.significant)
        .map(|e| {
            let t = log
                .samples
                .get(a.window_starts.get(e.window).copied().unwrap_or(0))
                .map_or(f64::NAN, |s| s.time_s);
            format!("t = {t:.2} s ({:.1}x its floor)", e.ratio)
        })
        .collect()
}

/// The title and what was compared: the log, the windows, the skipped rows.
fn header(w: &mut String, log_name: &str, a: &GapAnalysis, skipped: &[SkippedRow]) {
    let _ = writeln!(w, "# Model-gap report: `{log_name}`\n");
    let ls = &a.log_summary;
    let _ = writeln!(
        w,
        "{} samples, {:.3} s at {:.1} Hz (simulated in {} step(s) per row); {} shooting windows of {} s ({} fit, {} held out, stratified by peak commanded power unless `compare.split` says otherwise{}); foot contacts {}.{}\n",
        ls.samples,
        ls.duration_s,
        1.0 / ls.dt_s,
        ls.sim_substeps,
        ls.fit_windows + ls.held_out_windows,
        ls.window_s,
        ls.fit_windows,
        ls.held_out_windows,
        if ls.windows_available > ls.fit_windows + ls.held_out_windows {
            format!(", evenly chosen from {} available", ls.windows_available)
        } else {
            String::new()
        },
        if ls.has_contacts {
            "logged"
        } else {
            "not logged (phases from the simulation)"
        },
        if skipped.is_empty() {
            String::new()
        } else {
            format!(
                " **{} corrupt rows were skipped** (first: line {}: {}).",
                skipped.len(),
                skipped[0].line,
                skipped[0].reason
            )
        }
    );
}

/// "Verdict": what the workflow concluded, and why.
fn verdict(w: &mut String, a: &GapAnalysis, log: &MeasuredLog) {
    // Verdict.
    let _ = writeln!(w, "## Verdict\n");
    let ratio = held_out_over_floor(a);
    let loc = &a.localized;
    let sig = significant_windows(a, log);
    match a.outcome {
        Outcome::NoSignificantEffect => {
            let _ = writeln!(
                w,
                "**No significant missing effect.** The nominal model's held-out gap is {:.2}x the gap \
                 expected from sensor noise alone (the bar is {:.1}x), and {}{}, so nothing beyond noise is missing.\n",
                ratio,
                3.0,
                if sig.is_empty() {
                    format!(
                        "no window is significantly above its own noise floor (localised test, \
                         family-wise false-alarm rate {})",
                        pct(loc.alpha)
                    )
                } else {
                    format!(
                        "the windows above their own noise floors ({}) hold too small an excess to count",
                        sig.join(", ")
                    )
                },
                if a.rounds.is_empty() {
                    String::new()
                } else {
                    format!(
                        "; the candidates fitted below the bar do not pay (the best gains {:.2}x the \
                         floor on the held-out windows, the nuisance every window shows is {:.2}x)",
                        a.rounds[0]
                            .candidates
                            .first()
                            .map_or(0.0, |c| (a.nominal_held_out_cost - c.held_out_cost)
                                / a.noise_floor_cost.max(1e-300)),
                        a.nuisance_cost / a.noise_floor_cost.max(1e-300)
                    )
                },
            );
        }
        Outcome::Identified => {
            let names: Vec<String> = a
                .identified
                .iter()
                .map(|e| format!("**{}**", e.kind))
                .collect();
            let _ = writeln!(
                w,
                "**Missing effect(s) identified: {}.** With {} added, the held-out gap above the noise floor \
                 shrinks by **{}** (raw held-out cost by {}).\n",
                names.join(" and "),
                if names.len() > 1 { "them" } else { "it" },
                pct(a.gap_reduction()),
                pct(a.raw_reduction()),
            );
            if let crate::identify::Evidence::InSample {
                windows,
                explained,
                runner_up_explained,
            } = &a.evidence
            {
                let times: Vec<String> = windows
                    .iter()
                    .map(|&k| {
                        let t = log
                            .samples
                            .get(a.window_starts.get(k).copied().unwrap_or(0))
                            .map_or(f64::NAN, |s| s.time_s);
                        format!("t = {t:.2} s")
                    })
                    .collect();
                let _ = writeln!(
                    w,
                    "**Named on in-sample evidence only.** The residual sits in {} window(s) far above their own \
                     noise floors ({}), which the held-out windows do not show, so they cannot confirm any \
                     candidate. {} is named because it removes {} of those windows' excess over the floor \
                     (the runner-up {}) without making the held-out windows worse. Check it on a log where \
                     the effect shows more often (e.g. several jumps).\n",
                    windows.len(),
                    times.join(", "),
                    a.identified
                        .first()
                        .map_or(String::new(), |e| e.kind.to_string()),
                    pct(*explained),
                    pct(*runner_up_explained),
                );
            }
        }
        Outcome::UnexplainedResidual => {
            let best = a.rounds.first().and_then(|r| r.candidates.first());
            let _ = writeln!(
                w,
                "**Unexplained residual.** The held-out gap is {:.1}x the noise floor, so the model \
                 really misses something, but no effect of the library explains it{}. No effect is \
                 named and the overlay is the nominal model. See \"Where the gap lives\" for where it is.\n",
                ratio,
                best.map(|b| {
                    let floor = a.noise_floor_cost.max(1e-300);
                    let start = a.rounds.first().map_or(a.nominal_held_out_cost, |r| r.start_held_out_cost);
                    format!(
                        " (the best single candidate, {}, removes {} of the gap above noise and leaves \
                         {:.1}x the noise floor; it gains {:.2}x the floor on the held-out windows \
                         against a nuisance of {:.2}x and a noise-only spread (1 SD) of {:.2}x. With \
                         the default `GapSettings` a named effect must remove at least 50 %, end below \
                         6x the floor and, below the global bar, gain more than the nuisance plus 2 SD)",
                        b.kind,
                        pct(b.explained_fraction),
                        b.held_out_cost / floor,
                        (start - b.held_out_cost) / floor,
                        a.nuisance_cost / floor,
                        a.localized.held_out_noise_sd / floor,
                    )
                })
                .unwrap_or_default()
            );
        }
    }
}

/// After a localised detection: which windows are far above their floors.
fn localized_note(w: &mut String, a: &GapAnalysis, log: &MeasuredLog) {
    if a.detection == crate::identify::Detection::Localized {
        let ratio = held_out_over_floor(a);
        let loc = &a.localized;
        let sig = significant_windows(a, log);
        let _ = writeln!(
            w,
            "The global held-out gap is only {:.2}x the noise floor (under the {:.1}x bar), but the residual is \
             **localised**: {} window(s) are far above their own noise floors (localised test, family-wise \
             false-alarm rate {}): {}. Their excess over the floor is {:.2}x the noise floor of all windows.\n",
            ratio,
            3.0,
            sig.len(),
            pct(loc.alpha),
            sig.join(", "),
            loc.excess / loc.noise_total.max(1e-300)
        );
    }
}

/// The named effects: values, intervals, and the windows that identified each.
fn identified_effects(w: &mut String, a: &GapAnalysis) {
    if !a.identified.is_empty() {
        let _ = writeln!(
            w,
            "| effect | fitted value | 95 % CI | nominal | unit | gap removed when added | meaning |\n|---|---|---|---|---|---|---|"
        );
        for e in &a.identified {
            let i = e.kind.info();
            let _ = writeln!(
                w,
                "| {} | {} | [{}, {}] | {} | {} | {} | {} |",
                e.kind,
                fmt_value(e.value),
                fmt_value(e.ci95[0]),
                fmt_value(e.ci95[1]),
                nominal_text(e.kind),
                i.unit,
                pct(e.explained_fraction),
                i.meaning
            );
        }
        let _ = writeln!(
            w,
            "\n**Which windows identified each effect** (the windows whose cost rises most when this \
             effect alone is left out of the corrected model, largest first, until they hold 80 % of \
             the rise; time of the window's first row, fit or held-out, rise over the window's own \
             noise floor, share of the total rise):\n"
        );
        for e in &a.identified {
            let list = e
                .windows
                .iter()
                .map(|v| {
                    format!(
                        "t = {:.2} s ({}, {:.1}x, {:.0} %)",
                        v.start_s,
                        if v.held_out { "held-out" } else { "fit" },
                        v.gain_over_floor,
                        100.0 * v.share
                    )
                })
                .collect::<Vec<_>>()
                .join("; ");
            let _ = writeln!(
                w,
                "- {}: {}",
                e.kind,
                if list.is_empty() {
                    "no window's cost rises without it".to_owned()
                } else {
                    list
                }
            );
        }
        let _ = writeln!(
            w,
            "\nEach confidence interval is the wider of two: cluster-robust (sandwich estimate with one \
             cluster per window, so correlated residuals inside a window do not make it too narrow) and \
             noise-propagated (the score's spread over simulated sensor-noise realizations; it stays honest \
             when the evidence sits in one or two windows, where the cluster estimate collapses).\n"
        );
    }
}

/// "The gap, before and after": held-out costs and the full-trajectory replays.
fn gap_before_and_after(w: &mut String, a: &GapAnalysis) {
    let ratio = held_out_over_floor(a);
    let _ = writeln!(w, "## The gap, before and after (held-out windows)\n");
    let _ = writeln!(
        w,
        "| | held-out cost | over noise floor |\n|---|---|---|\n| noise floor (perfect model + sensor noise) | {:.4e} | 1.00x |\n| nominal model | {:.4e} | {:.2}x |\n| corrected model | {:.4e} | {:.2}x (its own noise floor: {:.4e}) |\n",
        a.noise_floor_cost,
        a.nominal_held_out_cost,
        ratio,
        a.final_held_out_cost,
        a.final_held_out_cost / a.final_noise_floor_cost.max(1e-300),
        a.final_noise_floor_cost
    );
    let _ = writeln!(
        w,
        "Cost = sum over held-out windows, compared ticks and the 36 channels of (sim - measured)^2 / scale^2, \
         scale = max(estimated sensor noise, a floor per channel group).\n"
    );
    if let (Some(n), Some(c)) = (&a.replay_nominal, &a.replay_corrected) {
        let _ = writeln!(
            w,
            "Full-trajectory open-loop replay of the logged commands from the first state ({:.2} s nominal, {:.2} s corrected):\n\n\
             | | final base position error | RMS base error | RMS joint error |\n|---|---|---|---|\n\
             | nominal | {:.4} m | {:.4} m | {:.4} rad |\n| corrected | {:.4} m | {:.4} m | {:.4} rad |\n",
            n.duration_s,
            c.duration_s,
            n.final_base_error_m,
            n.rms_base_error_m,
            n.rms_joint_error_rad,
            c.final_base_error_m,
            c.rms_base_error_m,
            c.rms_joint_error_rad
        );
    }
}

/// The plot of the held-out cost per window.
fn per_window_plot(
    w: &mut String,
    dir: &Path,
    a: &GapAnalysis,
    plots: &mut Vec<PathBuf>,
) -> Result<()> {
    let p = dir.join("gap_per_window.png");
    let before: Vec<f64> = a.held_out_nominal.iter().map(|r| r.cost()).collect();
    let after: Vec<f64> = a.held_out_corrected.iter().map(|r| r.cost()).collect();
    if !before.is_empty() {
        grouped_bars(&p, &[before, after], &[NOMINAL, CORRECTED])?;
        let _ = writeln!(
            w,
            "![held-out cost per window](gap_per_window.png)\n\n*Held-out cost per window, in time order: red = nominal, blue = corrected.*\n"
        );
        plots.push(p);
    }
    Ok(())
}

/// "Where the gap lives": the breakdown tables, the worst channels and their plots. Returns the
/// channels, worst first.
fn where_the_gap_lives(
    w: &mut String,
    dir: &Path,
    a: &GapAnalysis,
    plots: &mut Vec<PathBuf>,
) -> Result<Vec<usize>> {
    let _ = writeln!(w, "## Where the gap lives\n");
    let tb = a.breakdown.total_before.max(1e-300);
    for dim in [
        "channel group",
        "phase",
        "leg",
        "joint",
        "speed",
        "torque",
        "power",
        "direction",
    ] {
        let _ = writeln!(
            w,
            "**By {dim}** (share of the nominal model's held-out residual; after = corrected model, same scale)\n\n| {dim} | ticks | nominal | corrected |\n|---|---|---|---|"
        );
        let mut rows: Vec<_> = a.breakdown.dimension(dim).collect();
        if dim != "joint" {
            rows.sort_by(|x, y| y.before.total_cmp(&x.before));
        }
        for s in rows {
            let _ = writeln!(
                w,
                "| {} | {} | {} | {} |",
                s.bin,
                s.count,
                pct(s.before / tb),
                pct(s.after / tb)
            );
        }
        let _ = writeln!(w);
    }
    let mut ch: Vec<usize> = (0..NUM_CHANNELS).collect();
    ch.sort_by(|&x, &y| a.breakdown.channel_before[y].total_cmp(&a.breakdown.channel_before[x]));
    let _ = writeln!(
        w,
        "**Worst channels**\n\n| channel | nominal | corrected |\n|---|---|---|"
    );
    for &c in ch.iter().take(8) {
        let _ = writeln!(
            w,
            "| {} | {} | {} |",
            channel_name(c),
            pct(a.breakdown.channel_before[c] / tb),
            pct(a.breakdown.channel_after[c] / tb)
        );
    }
    let _ = writeln!(w);
    let p = dir.join("gap_by_joint.png");
    let labels: Vec<String> = a1_model::JointId::ALL
        .iter()
        .map(|&j| joint_label(j))
        .collect();
    let jb: Vec<f64> = labels
        .iter()
        .map(|l| {
            a.breakdown
                .dimension("joint")
                .find(|s| &s.bin == l)
                .map_or(0.0, |s| s.before)
        })
        .collect();
    let ja: Vec<f64> = labels
        .iter()
        .map(|l| {
            a.breakdown
                .dimension("joint")
                .find(|s| &s.bin == l)
                .map_or(0.0, |s| s.after)
        })
        .collect();
    grouped_bars(&p, &[jb, ja], &[NOMINAL, CORRECTED])?;
    let _ = writeln!(
        w,
        "![residual by joint](gap_by_joint.png)\n\n*Joint residual (q and qd) by joint, in the order {}: red = nominal, blue = corrected.*\n",
        labels.join(", ")
    );
    plots.push(p);
    let p = dir.join("gap_by_group.png");
    let gb: Vec<f64> = ChannelGroup::ALL
        .iter()
        .map(|g| {
            a.breakdown
                .dimension("channel group")
                .find(|s| s.bin == g.label())
                .map_or(0.0, |s| s.before)
        })
        .collect();
    let ga: Vec<f64> = ChannelGroup::ALL
        .iter()
        .map(|g| {
            a.breakdown
                .dimension("channel group")
                .find(|s| s.bin == g.label())
                .map_or(0.0, |s| s.after)
        })
        .collect();
    grouped_bars(&p, &[gb, ga], &[NOMINAL, CORRECTED])?;
    let _ = writeln!(
        w,
        "![residual by channel group](gap_by_group.png)\n\n*Residual by channel group ({}): red = nominal, blue = corrected.*\n",
        ChannelGroup::ALL.map(|g| g.label()).join(", ")
    );
    plots.push(p);
    Ok(ch)
}

/// The worst channel (`worst[0]`) over the first held-out windows: measured, nominal, corrected.
fn worst_channel_trace(
    w: &mut String,
    dir: &Path,
    a: &GapAnalysis,
    log: &MeasuredLog,
    worst: &[usize],
    plots: &mut Vec<PathBuf>,
) -> Result<()> {
    if let Some(&c) = worst.first()
        && !a.held_out_nominal.is_empty()
        && a.channel_scale.len() == NUM_CHANNELS
        && a.held_out_nominal
            .iter()
            .chain(&a.held_out_corrected)
            .flat_map(|r| &r.sample_index)
            .all(|&i| i < log.len())
    {
        let scale = a.channel_scale[c];
        let meas_val = |idx: usize| -> f64 {
            let s = &log.samples[idx];
            match c {
                0..12 => s.q_rad[c],
                12..24 => s.qd_rad_s[c - 12],
                24..27 => s.base_pos_m[c - 24],
                27..30 => 0.0,
                30..33 => s.base_lin_vel_m_s[c - 30],
                _ => s.base_ang_vel_rad_s[c - 33],
            }
        };
        let take = a.held_out_nominal.len().min(6);
        let mk = |rs: &[crate::compare::WindowResidual], with_res: bool| -> Vec<Vec<(f64, f64)>> {
            rs.iter()
                .take(take)
                .map(|r| {
                    r.sample_index
                        .iter()
                        .zip(&r.samples)
                        .map(|(&i, v)| {
                            let t = log.samples[i].time_s;
                            let m = meas_val(i);
                            (t, if with_res { m + v[c] * scale } else { m })
                        })
                        .collect()
                })
                .collect()
        };
        let p = dir.join("worst_channel_trace.png");
        lines(
            &p,
            &[
                (mk(&a.held_out_nominal, false), MEASURED),
                (mk(&a.held_out_nominal, true), NOMINAL),
                (mk(&a.held_out_corrected, true), CORRECTED),
            ],
        )?;
        let _ = writeln!(
            w,
            "![worst channel](worst_channel_trace.png)\n\n*{} over the first {} held-out windows (each simulated from the measured state at its start{}): black = measured, red = nominal model, blue = corrected model.*\n",
            channel_name(c),
            take,
            if (27..30).contains(&c) {
                "; orientation error shown about 0"
            } else {
                ""
            }
        );
        plots.push(p);
    }
    Ok(())
}

/// "Candidates": every greedy round's table and the first round's plot.
fn candidates(w: &mut String, dir: &Path, a: &GapAnalysis, plots: &mut Vec<PathBuf>) -> Result<()> {
    let _ = writeln!(w, "## Candidates\n");
    for (ri, r) in a.rounds.iter().enumerate() {
        let _ = writeln!(
            w,
            "**Round {}** (model: {}; held-out cost {:.4e}; {})\n\n| rank | effect | fitted values | held-out cost | gap above noise removed |\n|---|---|---|---|---|",
            ri + 1,
            if r.base.is_empty() {
                "nominal".to_owned()
            } else {
                r.base.to_spec()
            },
            r.start_held_out_cost,
            if r.accepted {
                "best accepted"
            } else {
                "best rejected: it does not remove enough"
            }
        );
        for (i, c) in r.candidates.iter().enumerate() {
            let vals: Vec<String> = c
                .fit
                .kinds
                .iter()
                .zip(&c.fit.values)
                .zip(&c.fit.std_errors)
                .map(|((k, v), s)| format!("{k} = {} ± {}", fmt_value(*v), fmt_value(1.96 * s)))
                .collect();
            let _ = writeln!(
                w,
                "| {} | {} | {}{} | {:.4e} | {} |",
                i + 1,
                c.kind,
                vals.join(", "),
                if c.refined {
                    ""
                } else {
                    " (coarse: grid + golden section only)"
                },
                c.held_out_cost,
                pct(c.explained_fraction)
            );
        }
        let _ = writeln!(w);
    }
    if let Some(r) = a.rounds.first() {
        let p = dir.join("candidates.png");
        let mut order: Vec<_> = r.candidates.iter().collect();
        order.sort_by_key(|c| EffectKind::LIBRARY.iter().position(|k| *k == c.kind));
        let v: Vec<f64> = order
            .iter()
            .map(|c| c.explained_fraction.max(0.0))
            .collect();
        grouped_bars(&p, &[v], &[CORRECTED])?;
        let _ = writeln!(
            w,
            "![candidates](candidates.png)\n\n*First greedy round: fraction of the gap above noise removed by each candidate alone, in the order {} (full bar height = the best).*\n",
            order
                .iter()
                .map(|c| c.kind.name())
                .collect::<Vec<_>>()
                .join(", ")
        );
        plots.push(p);
    }
    Ok(())
}

/// "The corrected model": writes `model-overlay.toml` and says what the jump env takes from it.
/// Returns the overlay's path.
fn corrected_model(
    w: &mut String,
    dir: &Path,
    a: &GapAnalysis,
    scene: &SceneSettings,
    log_name: &str,
) -> Result<PathBuf> {
    let overlay = Overlay::new(&a.robot, scene, &a.effects, log_name);
    let overlay_path = dir.join("model-overlay.toml");
    overlay.write(&overlay_path)?;
    let _ = writeln!(
        w,
        "## The corrected model\n\n`model-overlay.toml` holds the nominal model plus the identified effects ({}). Its `[scene]` table \
         is a complete `SceneSettings`; `[effects]` also lists actuator-level effects. Load it with \
         `model_gap::Overlay::load(path)?.plant(&robot)?` (every effect), or deserialize only its `[scene]` table into a \
         `SceneSettings` (scene-level effects only).\n",
        if a.effects.is_empty() {
            "none: the nominal model".to_owned()
        } else {
            a.effects.to_spec()
        }
    );
    // What a simulator of the robot, such as jump-env's, takes from the overlay.
    let (applied, unsupported) = overlay.robot_effects()?;
    let _ = writeln!(
        w,
        "For the jump environment (`jumpctl eval`, training), `EnvSettings::with_overlay` applies {}{}.\n",
        if applied.is_empty() {
            "nothing (no effect)".to_owned()
        } else {
            applied
                .0
                .keys()
                .map(|k| k.name())
                .collect::<Vec<_>>()
                .join(", ")
        },
        if unsupported.is_empty() {
            String::new()
        } else {
            format!(
                "; it cannot represent yet: {}",
                unsupported
                    .iter()
                    .map(|u| format!("{} ({})", u.kind, u.reason))
                    .collect::<Vec<_>>()
                    .join("; ")
            )
        }
    );
    Ok(overlay_path)
}

/// "Method": how the windows were simulated and scored, and the timings.
fn method(w: &mut String, a: &GapAnalysis) {
    let _ = writeln!(
        w,
        "## Method\n\nThe log is cut into {} s windows; each is simulated in MuJoCo from the measured state at its start \
         (quadratic Savitzky-Golay smoothing over ±{} ticks) with the logged commanded torques (multiple shooting). \
         Every candidate effect is fitted on the fit windows (grid scan + golden section + bounded Levenberg-Marquardt) \
         and scored on the held-out windows. An effect is named only if it removes >= 50 % of the held-out gap above the \
         noise floor; a further effect must remove >= 50 % of what is left (complexity penalty); the named effects must bring the held-out cost below 6x the noise floor, else the outcome is an unexplained residual. The noise floor is the \
         held-out cost of the nominal model against itself with the estimated sensor noise. Timings: compare {:.1} s, \
         fit {:.1} s, replay {:.1} s, {} model evaluations.\n",
        a.log_summary.window_s,
        a.smoothing_half_width,
        a.timings.compare_s,
        a.timings.fit_s,
        a.timings.evaluate_s,
        a.timings.evaluations
    );
}
