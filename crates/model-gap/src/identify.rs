//! The workflow: compare the nominal model with the log, fit every candidate effect, score it on
//! held-out windows, pick the best if it pays, repeat greedily for further effects, and decide
//! between "identified", "no significant missing effect" and "unexplained residual".

use std::time::Instant;

use serde::{Deserialize, Serialize};
use sim_mujoco::SceneSettings;

use crate::breakdown::{Breakdown, breakdown};
use crate::compare::{CompareSettings, Prepared, WindowResidual, WindowSplit, total_cost};
use crate::effects::{EffectKind, Effects};
use crate::error::{Error, Result};
use crate::fit::{Fit, FitSettings, fit, golden_refine, noise_std_errors};
use crate::log::{BaseMount, MeasuredLog};
use crate::plant::Plant;
use crate::replay::{ReplayError, full_replay};
use crate::significance::{LocalizedTest, localized_test};

/// Tunables of the whole workflow.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct GapSettings {
    /// Windows, smoothing, threads.
    pub compare: CompareSettings,
    /// Fit.
    pub fit: FitSettings,
    /// Candidate effects searched.
    pub library: Vec<EffectKind>,
    /// At most this many effects are added.
    pub max_effects: usize,
    /// The nominal held-out gap must exceed the noise floor by this factor to count as real
    /// (the global test; see also `localized_alpha`).
    pub min_gap_over_noise: f64,
    /// Family-wise false-alarm rate of the localised test (a residual concentrated in a few
    /// windows; [`crate::significance`]); 0 turns it off.
    pub localized_alpha: f64,
    /// The significant windows' excess over their noise floors must also amount to this
    /// fraction of the noise floor of all windows (a size bar next to the statistical one).
    pub min_localized_excess: f64,
    /// At least this many windows must be significant: a single one is most often a chaotic
    /// contact event whose noise-only cost is heavier-tailed than the test's model (measured: a
    /// corrected sweep with one such window).
    pub min_significant_windows: usize,
    /// An effect is named only if it removes at least this fraction of the held-out gap that is
    /// above the noise floor (the evidence bar).
    pub min_explained_fraction: f64,
    /// In-sample naming of a strongly localised residual: when the held-out windows cannot
    /// confirm any candidate (the evidence sits in one or two windows, and the split put them
    /// in the fit set), a candidate is still named if the strongest significant window is at
    /// least this many times its own noise floor, the candidate removes at least
    /// `in_sample_min_explained` of the significant windows' excess (fit and held-out), it
    /// leaves at most `in_sample_margin` of what the runner-up leaves, and it does not make the
    /// held-out windows worse than `in_sample_max_held_out_loss` x the noise floor. 0 turns it
    /// off.
    pub in_sample_min_ratio: f64,
    /// See `in_sample_min_ratio`.
    pub in_sample_min_explained: f64,
    /// See `in_sample_min_ratio`.
    pub in_sample_margin: f64,
    /// See `in_sample_min_ratio`.
    pub in_sample_max_held_out_loss: f64,
    /// Complexity penalty: each added parameter must remove at least this fraction of the
    /// remaining held-out gap (above the noise floor), else the simpler model is kept.
    pub min_gain_per_parameter: f64,
    /// A further effect must also lower the held-out cost by this multiple of the noise floor.
    pub min_gain_over_noise: f64,
    /// Below the global bar, the first effect's held-out gain must also exceed the nuisance by
    /// this many standard deviations of the held-out noise-only cost
    /// ([`LocalizedTest::held_out_noise_sd`]): the best of the library, picked by its held-out
    /// cost, gains something by luck alone. Default 2. Measured without it: foot
    /// friction was named on noise-only jumps (jump-env's old oscillating landing hold) at
    /// 0.85-1.04 of them, and motor strength 0.995 on a damped sweep already corrected for its
    /// damping (`jumpctl gap --model-overlay`) at 1.19.
    pub min_gain_over_noise_sd: f64,
    /// No further effect is tried once the held-out cost is below this multiple of the floor.
    pub stop_below_noise_ratio: f64,
    /// The named effects must bring the held-out cost below this multiple of the (corrected
    /// model's) noise floor; otherwise the outcome is "unexplained residual".
    pub max_final_over_noise: f64,
    /// Noise realizations averaged for the noise floor.
    pub noise_floor_realizations: usize,
    /// Seed of the noise-floor simulation.
    pub seed: u64,
    /// Weight each window and channel group by the inverse of the variance the sensor noise
    /// alone produces there (see `Prepared::weights`): windows where contact makes the
    /// comparison chaotic (landing impacts) count less.
    pub weight_by_noise: bool,
    /// Nominal scene (the model being corrected). Its time step is replaced by the log's (or
    /// a fraction of it, see `compare.max_sim_timestep_s`).
    pub scene: SceneSettings,
    /// Effects already in the model being corrected (e.g. an earlier overlay's); the
    /// candidates are fitted on top of them, and one of them may be re-fitted.
    pub base: Effects,
}

impl Default for GapSettings {
    fn default() -> Self {
        Self {
            compare: CompareSettings::default(),
            fit: FitSettings::default(),
            library: EffectKind::LIBRARY.to_vec(),
            max_effects: 2,
            min_gap_over_noise: 3.0,
            localized_alpha: 0.01,
            min_localized_excess: 0.1,
            min_significant_windows: 2,
            min_explained_fraction: 0.5,
            in_sample_min_ratio: 30.0,
            in_sample_min_explained: 0.9,
            in_sample_margin: 0.5,
            in_sample_max_held_out_loss: 0.05,
            min_gain_per_parameter: 0.5,
            min_gain_over_noise: 0.5,
            min_gain_over_noise_sd: 2.0,
            stop_below_noise_ratio: 1.5,
            max_final_over_noise: 6.0,
            noise_floor_realizations: 4,
            seed: 0,
            weight_by_noise: true,
            scene: SceneSettings::default(),
            base: Effects::nominal(),
        }
    }
}

/// One candidate's result in a round.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct CandidateScore {
    /// The candidate effect.
    pub kind: EffectKind,
    /// The fit (with the effects of earlier rounds re-fitted jointly).
    pub fit: Fit,
    /// Held-out cost with the fitted effects.
    pub held_out_cost: f64,
    /// Fraction of the round's starting held-out gap (above the noise floor) it removes.
    pub explained_fraction: f64,
    /// Whether the fit was refined by Levenberg-Marquardt (only the `fit.refine_top` best
    /// after the grid scan and golden section are; the others keep that coarser fit).
    pub refined: bool,
}

/// One greedy round.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Round {
    /// Effects already in the model at the start of the round.
    pub base: Effects,
    /// Held-out cost at the start of the round.
    pub start_held_out_cost: f64,
    /// Candidates, best (lowest held-out cost) first.
    pub candidates: Vec<CandidateScore>,
    /// Whether the best candidate was accepted.
    pub accepted: bool,
}

/// Which test found the gap real.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Detection {
    /// Neither: the residual is within the sensor noise.
    None,
    /// The held-out cost exceeds `min_gap_over_noise` x the noise floor.
    Global,
    /// Only the localised test: a few windows far above their own noise floors.
    Localized,
}

/// What the first named effect was confirmed on.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Evidence {
    /// Nothing named, or the held-out windows confirmed it (cross-validated).
    #[default]
    HeldOut,
    /// Only in-sample: the residual sits in a few windows far above their noise floors, the
    /// held-out windows do not show it, and the effect explains those windows (see
    /// `GapSettings::in_sample_min_ratio`).
    InSample {
        /// The significant windows it explains (indices into the windows).
        windows: Vec<usize>,
        /// Fraction of their excess over the floor it removes.
        explained: f64,
        /// The same for the runner-up candidate.
        runner_up_explained: f64,
    },
}

/// The verdict.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Outcome {
    /// The nominal model matches the data to within the sensor noise.
    NoSignificantEffect,
    /// One or more library effects explain the gap.
    Identified,
    /// There is a real gap but no library effect explains enough of it.
    UnexplainedResidual,
}

/// An effect added to the model.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct IdentifiedEffect {
    /// The effect.
    pub kind: EffectKind,
    /// Fitted value.
    pub value: f64,
    /// Standard error.
    pub std_error: f64,
    /// 95 % confidence interval.
    pub ci95: [f64; 2],
    /// Fraction of the gap above noise it removed when added.
    pub explained_fraction: f64,
    /// The windows that identified it: those (fit and held-out) whose cost rises most when
    /// this effect alone is left out of the corrected model, largest first, until they hold
    /// 80 % of the total rise (at most [`MAX_EVIDENCE_WINDOWS`]).
    #[serde(default)]
    pub windows: Vec<EvidenceWindow>,
}

/// At most this many windows are listed per identified effect.
pub const MAX_EVIDENCE_WINDOWS: usize = 10;

/// One window's evidence for an identified effect.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EvidenceWindow {
    /// Index into the compared windows.
    pub window: usize,
    /// Log time of the window's first row (s).
    pub start_s: f64,
    /// Whether the window was held out of the fit.
    pub held_out: bool,
    /// Cost without the effect minus cost with it, over the window's own noise floor.
    pub gain_over_floor: f64,
    /// Share of the effect's total cost rise over all windows that this window holds.
    pub share: f64,
}

/// The windows whose cost rises most from `with` to `without` (see
/// [`IdentifiedEffect::windows`]).
fn identifying_windows(
    prep: &Prepared,
    without: &[WindowResidual],
    with: &[f64],
    floor: &[f64],
) -> Vec<EvidenceWindow> {
    let gains: Vec<(usize, f64)> = without
        .iter()
        .map(|r| (r.window, r.cost() - with[r.window]))
        .collect();
    let total: f64 = gains.iter().map(|g| g.1.max(0.0)).sum();
    if total <= 0.0 {
        return Vec::new();
    }
    let mut order = gains.clone();
    order.sort_by(|a, b| b.1.total_cmp(&a.1).then(a.0.cmp(&b.0)));
    let mut out = Vec::new();
    let mut held = 0.0;
    for (w, g) in order {
        if g <= 0.0 || held >= 0.8 * total || out.len() >= MAX_EVIDENCE_WINDOWS {
            break;
        }
        held += g;
        let win = &prep.windows[w];
        out.push(EvidenceWindow {
            window: w,
            start_s: prep.log.samples[win.start].time_s,
            held_out: win.held_out,
            gain_over_floor: g / floor[w].max(1e-300),
            share: g / total,
        });
    }
    out
}

/// Timings of the stages (s).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Timings {
    /// Preparing windows and the nominal comparison.
    pub compare_s: f64,
    /// Fitting and scoring candidates.
    pub fit_s: f64,
    /// Full-trajectory replays and breakdowns.
    pub evaluate_s: f64,
    /// Model evaluations (each simulates the fit or held-out windows once).
    pub evaluations: usize,
}

/// Everything the workflow found.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct GapAnalysis {
    /// The robot the model is of (its `robot.toml` name); the overlay records it.
    pub robot: String,
    /// Verdict.
    pub outcome: Outcome,
    /// Effects added, in order.
    pub identified: Vec<IdentifiedEffect>,
    /// The corrected model's effects.
    pub effects: Effects,
    /// Log duration (s), time step (s), number of windows (fit, held out).
    pub log_summary: LogSummary,
    /// Held-out cost of the nominal model.
    pub nominal_held_out_cost: f64,
    /// Expected held-out cost of a perfect model (sensor noise only).
    pub noise_floor_cost: f64,
    /// Which test found the gap real.
    pub detection: Detection,
    /// What the first named effect was confirmed on (held-out windows, or in-sample only).
    #[serde(default)]
    pub evidence: Evidence,
    /// The localised test (every window against its own noise floor).
    pub localized: LocalizedTest,
    /// The held-out nuisance: (localised scale - 1) x the noise floor, the mismatch the typical
    /// window shows above the white-noise floor. Below the global bar, an effect must gain
    /// more than this to be named.
    pub nuisance_cost: f64,
    /// Held-out cost of the corrected model.
    pub final_held_out_cost: f64,
    /// Noise floor re-estimated with the corrected model.
    pub final_noise_floor_cost: f64,
    /// The greedy rounds.
    pub rounds: Vec<Round>,
    /// Where the held-out residual lives, before and after.
    pub breakdown: Breakdown,
    /// Open-loop replay of the whole log from its first state: nominal model.
    pub replay_nominal: Option<ReplayError>,
    /// The same with the corrected model.
    pub replay_corrected: Option<ReplayError>,
    /// First log row of every window (index = window number).
    pub window_starts: Vec<usize>,
    /// Half-width of the start-state smoothing (ticks).
    pub smoothing_half_width: usize,
    /// Per-channel estimated sensor noise (SI units).
    pub noise_sigma: Vec<f64>,
    /// Timings.
    pub timings: Timings,
    /// Held-out residuals of the nominal model (for plots; not serialized).
    #[serde(skip)]
    pub held_out_nominal: Vec<WindowResidual>,
    /// Held-out residuals of the corrected model (for plots; not serialized).
    #[serde(skip)]
    pub held_out_corrected: Vec<WindowResidual>,
    /// Channel scales used to normalize the residuals (SI units; not serialized).
    #[serde(skip)]
    pub channel_scale: Vec<f64>,
}

/// Facts about the analysed log.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LogSummary {
    /// Samples.
    pub samples: usize,
    /// Duration (s).
    pub duration_s: f64,
    /// Median time step (s).
    pub dt_s: f64,
    /// Fit windows.
    pub fit_windows: usize,
    /// Held-out windows.
    pub held_out_windows: usize,
    /// Window length (s).
    pub window_s: f64,
    /// Simulator steps per log row.
    pub sim_substeps: usize,
    /// Windows the log holds (before the `compare.max_windows` selection).
    pub windows_available: usize,
    /// Whether the log has foot contacts (else the phases come from the simulation).
    pub has_contacts: bool,
    /// How the trunk was held (the log's `# base=` line): a fixed base is simulated fixed.
    #[serde(default)]
    pub base: BaseMount,
}

impl GapAnalysis {
    /// Held-out gap reduction: 1 - (final - final floor) / (nominal - nominal floor), the costs
    /// above the noise floor of each model.
    pub fn gap_reduction(&self) -> f64 {
        let excess0 = (self.nominal_held_out_cost - self.noise_floor_cost).max(1e-12);
        let excess1 = (self.final_held_out_cost - self.final_noise_floor_cost).max(0.0);
        1.0 - excess1 / excess0
    }

    /// Held-out cost reduction without subtracting the noise floor: 1 - final / nominal.
    pub fn raw_reduction(&self) -> f64 {
        1.0 - self.final_held_out_cost / self.nominal_held_out_cost.max(1e-300)
    }
}

/// Runs the workflow on `log`: compares the nominal model with it, decides whether the gap is
/// real, names effects greedily round by round, confirms them or withdraws them, and replays
/// the whole log with both models (one private step function each).
///
/// # Errors
/// [`Error::WindowDoesNotFit`] for a window (or another length of `settings.compare`) that does
/// not fit the log, [`Error::NotEnoughData`] for a log of fewer than two rows,
/// [`Error::InvalidSetting`], simulator errors building scenes.
pub fn analyze(log: &MeasuredLog, settings: &GapSettings) -> Result<GapAnalysis> {
    analyze_for(&a1_model::RobotFolder::a1(), log, settings)
}

/// [`analyze`] with `robot` as the model: its URDF and motor constants. A log that records its
/// robot (`# robot=<name>`) is refused for a robot of another name.
///
/// # Errors
/// As [`analyze`]; [`Error::InvalidSetting`] (`robot`) naming both robots.
pub fn analyze_for(
    robot: &a1_model::RobotFolder,
    log: &MeasuredLog,
    settings: &GapSettings,
) -> Result<GapAnalysis> {
    // a joined log keeps each part's key as `log<i>.robot`
    let suffix = format!(".{}", crate::log::ROBOT_META_KEY);
    if let Some(recorded) = log
        .meta
        .iter()
        .filter(|(k, _)| k.as_str() == crate::log::ROBOT_META_KEY || k.ends_with(&suffix))
        .map(|(_, v)| v)
        .find(|v| v.as_str() != robot.name())
    {
        return Err(Error::InvalidSetting {
            field: "robot",
            reason: format!(
                "the log was recorded on robot `{recorded}`, not on robot `{}`",
                robot.name()
            ),
        });
    }
    let t0 = Instant::now();
    if settings.library.is_empty() {
        return Err(Error::InvalidSetting {
            field: "library",
            reason: "the candidate library is empty".into(),
        });
    }
    let nominal = compare_nominal(robot, log, settings)?;
    let compare_s = t0.elapsed().as_secs_f64();
    tracing::info!(
        s0 = nominal.cost,
        nominal_noise_floor = nominal.noise_floor,
        "nominal held-out cost"
    );

    let t1 = Instant::now();
    let detection = detect(&nominal, settings);
    let mut search = Search::start(&nominal, settings, detection);
    // Below the global bar the candidates are still fitted: a library effect fitted on the fit
    // windows that removes a large part of the held-out gap is itself the evidence (a
    // cross-validated test). The typical window's mismatch with the model (the localised
    // test's scale: median window ratio over the null median) shows a nuisance above the white
    // noise floor that no effect causes (start-state smoothing bias, coloured noise); an effect
    // is only named below the global bar if its held-out gain exceeds that whole nuisance (so
    // absorbing nuisance alone cannot pay) and it removes at least `min_explained_fraction` of
    // the gap above the nuisance-corrected floor.
    let worth_fitting =
        detection != Detection::None || nominal.cost > nominal.noise_floor + nominal.nuisance;
    if worth_fitting {
        for round in 0..settings.max_effects {
            if !search.round(&nominal, settings, detection, round)? {
                break;
            }
        }
    }
    let corrected_held = search.conclude(&nominal, settings)?;
    let fit_s = t1.elapsed().as_secs_f64();

    let t2 = Instant::now();
    let bd = breakdown(&nominal.prep, &nominal.held_residuals, &corrected_held);
    let (replay_nominal, replay_corrected) = replay_both(&nominal, &search.current, settings)?;
    let evaluate_s = t2.elapsed().as_secs_f64();
    let prep = &nominal.prep;
    Ok(GapAnalysis {
        robot: robot.name().to_owned(),
        outcome: search.outcome,
        identified: search.identified,
        effects: search.current,
        log_summary: LogSummary {
            samples: log.len(),
            duration_s: log.duration_s(),
            dt_s: prep.dt_s,
            fit_windows: prep.window_indices(false).len(),
            held_out_windows: nominal.held.len(),
            window_s: settings.compare.window_s,
            sim_substeps: prep.substeps,
            windows_available: prep.windows_available,
            has_contacts: log.has_contacts(),
            base: nominal.base_mount,
        },
        nominal_held_out_cost: nominal.cost,
        noise_floor_cost: nominal.noise_floor,
        detection,
        evidence: search.evidence,
        localized: nominal.localized.clone(),
        nuisance_cost: nominal.nuisance,
        final_noise_floor_cost: search.noise_floor,
        final_held_out_cost: total_cost(&corrected_held),
        rounds: search.rounds,
        breakdown: bd,
        replay_nominal,
        replay_corrected,
        window_starts: prep.windows.iter().map(|w| w.start).collect(),
        smoothing_half_width: prep.smoothing_half_width,
        noise_sigma: prep.noise_sigma.to_vec(),
        timings: Timings {
            compare_s,
            fit_s,
            evaluate_s,
            evaluations: search.evaluations,
        },
        held_out_nominal: nominal.held_residuals,
        held_out_corrected: corrected_held,
        channel_scale: prep.scale.to_vec(),
    })
}

/// The nominal model against the log: the windows and their fit / held-out split, the noise
/// floor and the localised test. What every later step compares with.
struct Nominal {
    /// The windows of the log, with their weights and split.
    prep: Prepared,
    /// The scene every plant is built on (fixed base for a robot on a stand).
    scene: SceneSettings,
    /// How the trunk was held.
    base_mount: BaseMount,
    /// The nominal plant (the settings' base effects).
    plant: Plant,
    /// Every window's index.
    all: Vec<usize>,
    /// The held-out windows' indices.
    held: Vec<usize>,
    /// Noise-only cost of every window, per realization.
    per_window: Vec<Vec<f64>>,
    /// The nominal model's held-out residuals.
    held_residuals: Vec<WindowResidual>,
    /// Their cost (the nominal held-out cost).
    cost: f64,
    /// Expected held-out cost of a perfect model with the sensor noise.
    noise_floor: f64,
    /// Every window against its own noise floor.
    localized: LocalizedTest,
    /// The mismatch the typical window shows above the white-noise floor (see
    /// [`GapAnalysis::nuisance_cost`]).
    nuisance: f64,
}

/// Compares the nominal model with `log`: cuts the windows, weighs the channels by their noise,
/// simulates every window, estimates each window's noise-only cost, splits the windows
/// (stratified by their residual unless `compare.split` says otherwise), and runs the localised
/// test.
///
/// # Errors
/// As [`analyze`].
fn compare_nominal(
    robot: &a1_model::RobotFolder,
    log: &MeasuredLog,
    settings: &GapSettings,
) -> Result<Nominal> {
    let mut prep = Prepared::for_robot(robot, log, &settings.compare)?;
    // A log of a robot hung on a stand (`# base=fixed`) is compared and replayed with the trunk
    // held at its logged pose.
    let base_mount = log.base_mount()?;
    let mut scene = settings.scene.clone();
    scene.fixed_base = base_mount == BaseMount::Fixed;
    let plant = prep.plant(&scene, &settings.base)?;
    if settings.weight_by_noise {
        prep.calibrate_weights(
            &plant,
            settings.noise_floor_realizations,
            settings.seed ^ 0x5eed_5eed,
        )?;
    }
    let all: Vec<usize> = (0..prep.windows.len()).collect();
    let nominal_all = prep.simulate(&plant, &all)?;
    // Noise-only costs of every window, per realization: the held-out sum is the noise floor,
    // the per-window values feed the localised test and the stratified split.
    let per_window = noise_window_realizations(&prep, &plant, settings, &all)?;
    let window_cost: Vec<f64> = nominal_all.iter().map(WindowResidual::cost).collect();
    if settings.compare.split == WindowSplit::StratifiedByResidual {
        let key: Vec<f64> = window_cost
            .iter()
            .zip(&per_window)
            .map(|(c, r)| c * r.len() as f64 / r.iter().sum::<f64>().max(1e-300))
            .collect();
        prep.stratify(&key);
    }
    let held = prep.window_indices(true);
    let held_residuals: Vec<WindowResidual> = nominal_all
        .iter()
        .filter(|r| prep.windows[r.window].held_out)
        .cloned()
        .collect();
    let cost = total_cost(&held_residuals);
    let noise_floor = per_window
        .iter()
        .zip(&prep.windows)
        .filter(|(_, w)| w.held_out)
        .map(|(r, _)| r.iter().sum::<f64>() / r.len() as f64)
        .sum::<f64>();
    let localized = localized_test(
        &all,
        &prep.windows.iter().map(|w| w.held_out).collect::<Vec<_>>(),
        &window_cost,
        &per_window,
        settings.localized_alpha,
    );
    let nuisance = (localized.scale - 1.0).max(0.0) * noise_floor;
    Ok(Nominal {
        prep,
        scene,
        base_mount,
        plant,
        all,
        held,
        per_window,
        held_residuals,
        cost,
        noise_floor,
        localized,
        nuisance,
    })
}

/// Whether the gap is real: globally (the held-out cost above `min_gap_over_noise` x the noise
/// floor), or localised (enough windows far enough above their own floors), or not.
fn detect(nominal: &Nominal, settings: &GapSettings) -> Detection {
    let localized = &nominal.localized;
    let detection = if nominal.cost > settings.min_gap_over_noise * nominal.noise_floor {
        Detection::Global
    } else if settings.localized_alpha > 0.0
        && localized.significant_windows() >= settings.min_significant_windows.max(1)
        && localized.excess >= settings.min_localized_excess * localized.noise_total
    {
        Detection::Localized
    } else {
        Detection::None
    };
    tracing::info!(
        ?detection,
        significant = localized.significant_windows(),
        excess = localized.excess,
        "significance"
    );
    detection
}

/// The greedy search's state: the model so far, the rounds run and what was named.
struct Search {
    rounds: Vec<Round>,
    identified: Vec<IdentifiedEffect>,
    /// The corrected model's effects.
    current: Effects,
    /// The joint fit of the named effects.
    current_fit: Option<Fit>,
    /// The held-out cost of `current`.
    current_cost: f64,
    /// The noise floor of `current`.
    noise_floor: f64,
    evidence: Evidence,
    outcome: Outcome,
    /// Model evaluations so far (the comparison of the nominal model counts 4).
    evaluations: usize,
}

impl Search {
    /// The nominal model, nothing named yet.
    fn start(nominal: &Nominal, settings: &GapSettings, detection: Detection) -> Self {
        Self {
            rounds: Vec::new(),
            identified: Vec::new(),
            current: settings.base.clone(),
            current_fit: None,
            current_cost: nominal.cost,
            noise_floor: nominal.noise_floor,
            evidence: Evidence::HeldOut,
            outcome: if detection == Detection::None {
                Outcome::NoSignificantEffect
            } else {
                Outcome::UnexplainedResidual
            },
            evaluations: 4,
        }
    }

    /// Greedy round `round`: fits and scores every candidate not yet in the model
    /// ([`Search::score_candidates`]), accepts the best if it pays (or names it on in-sample
    /// evidence), and adds it to the model ([`Search::add`]). Returns whether to go on.
    fn round(
        &mut self,
        nominal: &Nominal,
        settings: &GapSettings,
        detection: Detection,
        round: usize,
    ) -> Result<bool> {
        let (noise_floor, nuisance, localized) =
            (self.noise_floor, nominal.nuisance, &nominal.localized);
        // The gap a candidate must explain: the held-out cost above the noise floor, or
        // after a localised detection the significant held-out windows' excess if larger.
        let excess = match detection {
            _ if round > 0 => (self.current_cost - noise_floor).max(1e-12),
            Detection::Global => (self.current_cost - noise_floor).max(1e-12),
            Detection::Localized => (self.current_cost - noise_floor - nuisance)
                .max(localized.excess_held_out)
                .max(1e-12),
            Detection::None => (self.current_cost - noise_floor - nuisance).max(1e-12),
        };
        let mut cands = self.score_candidates(nominal, settings, round, excess)?;
        let Some(mut best) = cands.first().cloned() else {
            return Ok(false);
        };
        let mut accepted = if round == 0 {
            best.explained_fraction >= settings.min_explained_fraction
                && (detection == Detection::Global
                    || self.current_cost - best.held_out_cost
                        > nuisance + settings.min_gain_over_noise_sd * localized.held_out_noise_sd)
        } else {
            best.explained_fraction >= settings.min_gain_per_parameter
                && self.current_cost - best.held_out_cost
                    >= settings.min_gain_over_noise * noise_floor
        };
        if round == 0
            && !accepted
            && let Some((i, e)) = in_sample_naming(
                &nominal.prep,
                &nominal.scene,
                &settings.base,
                &cands,
                localized,
                self.current_cost,
                noise_floor,
                settings,
                &mut self.evaluations,
            )?
        {
            tracing::info!(kind = %cands[i].kind, ?e, "named on in-sample evidence");
            best = cands[i].clone();
            // The named candidate first, as the report lists the round.
            let c = cands.remove(i);
            cands.insert(0, c);
            self.evidence = e;
            accepted = true;
        }
        self.rounds.push(Round {
            base: self.current.clone(),
            start_held_out_cost: self.current_cost,
            candidates: cands,
            accepted,
        });
        if !accepted {
            return Ok(false);
        }
        self.outcome = Outcome::Identified;
        self.add(nominal, settings, best)?;
        // No further effect once the held-out cost is near the noise floor.
        let near_floor = self.current_cost <= settings.stop_below_noise_ratio * self.noise_floor;
        Ok(!near_floor)
    }

    /// Every library candidate not yet in the model, fitted together with the named effects and
    /// scored on the held-out windows, best (lowest held-out cost) first.
    fn score_candidates(
        &mut self,
        nominal: &Nominal,
        settings: &GapSettings,
        round: usize,
        excess: f64,
    ) -> Result<Vec<CandidateScore>> {
        let (prep, scene, base) = (&nominal.prep, &nominal.scene, &settings.base);
        let prior_kinds: Vec<EffectKind> = self
            .current_fit
            .as_ref()
            .map(|f| f.kinds.clone())
            .unwrap_or_default();
        let prior_values: Vec<f64> = self
            .current_fit
            .as_ref()
            .map(|f| f.values.clone())
            .unwrap_or_default();
        let lm_iterations = if round == 0 {
            settings.fit.max_iterations
        } else {
            settings.fit.max_iterations.min(5)
        };
        // Stage 1: grid scan for every candidate, golden section for the `golden_top` best
        // by fit cost (no Levenberg-Marquardt yet).
        let coarse = FitSettings {
            max_iterations: 0,
            golden_iterations: 0,
            ..settings.fit.clone()
        };
        let mut fits = Vec::new();
        for &kind in &settings.library {
            if prior_kinds.contains(&kind) {
                continue;
            }
            let mut kinds = prior_kinds.clone();
            kinds.push(kind);
            // Companion parameters (the payload's position) are fitted with it, grid-scanned
            // from the middle of their bounds (the trunk origin).
            kinds.extend(
                kind.companions()
                    .iter()
                    .filter(|c| !prior_kinds.contains(c)),
            );
            let f = fit(prep, scene, base, &kinds, &prior_values, &coarse)?;
            self.evaluations += f.evaluations;
            fits.push((kind, f, false));
        }
        let mut order: Vec<usize> = (0..fits.len()).collect();
        order.sort_by(|&a, &b| fits[a].1.fit_cost.total_cmp(&fits[b].1.fit_cost));
        let top = match settings.fit.golden_top {
            0 => fits.len(),
            n => n,
        };
        for &i in order.iter().take(top) {
            let f = golden_refine(prep, scene, base, &fits[i].1, &settings.fit)?;
            self.evaluations += f.evaluations;
            fits[i].1 = f;
        }
        // Stage 2: Levenberg-Marquardt (all parameters jointly) for the `refine_top` best
        // by fit cost; the others cannot win unless the coarse search was far off.
        order.sort_by(|&a, &b| fits[a].1.fit_cost.total_cmp(&fits[b].1.fit_cost));
        let top = if settings.fit.refine_top == 0 {
            fits.len()
        } else {
            settings.fit.refine_top
        };
        for &i in order.iter().take(top) {
            refine(
                prep,
                scene,
                base,
                &mut fits[i],
                lm_iterations,
                settings,
                &mut self.evaluations,
            )?;
        }
        let mut cands = Vec::new();
        for (kind, f, refined) in fits {
            let plant = prep.plant(scene, &f.effects(base))?;
            let hc = total_cost(&prep.simulate(&plant, &nominal.held)?);
            self.evaluations += 1;
            cands.push(CandidateScore {
                kind,
                explained_fraction: (self.current_cost - hc) / excess,
                fit: f,
                held_out_cost: hc,
                refined,
            });
            tracing::info!(%kind, hc, refined, "candidate scored");
        }
        // A coarse candidate that scores best on the held-out windows is refined too.
        if let Some(bi) = (0..cands.len())
            .min_by(|&a, &b| cands[a].held_out_cost.total_cmp(&cands[b].held_out_cost))
            .filter(|&bi| !cands[bi].refined)
        {
            let c = &mut cands[bi];
            let mut slot = (c.kind, c.fit.clone(), false);
            refine(
                prep,
                scene,
                base,
                &mut slot,
                lm_iterations,
                settings,
                &mut self.evaluations,
            )?;
            let plant = prep.plant(scene, &slot.1.effects(base))?;
            let hc = total_cost(&prep.simulate(&plant, &nominal.held)?);
            self.evaluations += 1;
            c.fit = slot.1;
            c.refined = true;
            c.held_out_cost = hc;
            c.explained_fraction = (self.current_cost - hc) / excess;
        }
        cands.sort_by(|a, b| a.held_out_cost.total_cmp(&b.held_out_cost));
        Ok(cands)
    }

    /// Adds the accepted candidate `best` to the model: its confidence intervals, the named
    /// effects re-read from the joint fit, the new held-out cost and noise floor.
    fn add(
        &mut self,
        nominal: &Nominal,
        settings: &GapSettings,
        mut best: CandidateScore,
    ) -> Result<()> {
        let (prep, scene, base) = (&nominal.prep, &nominal.scene, &settings.base);
        // Confidence intervals: the cluster-robust ones fail when the evidence sits in a
        // few windows; the noise-propagated ones (the score's spread under the estimated
        // sensor noise, simulated) do not. Each parameter keeps the larger.
        let (se, n_evals) = noise_std_errors(
            prep,
            scene,
            base,
            &best.fit,
            settings.noise_floor_realizations,
            settings.seed ^ 0xc1c1_c1c1,
        )?;
        self.evaluations += n_evals;
        for (a, b) in best.fit.std_errors.iter_mut().zip(se) {
            *a = if a.is_finite() { a.max(b) } else { b };
        }
        if let Some(r) = self.rounds.last_mut()
            && let Some(c) = r.candidates.first_mut()
        {
            c.fit.std_errors.clone_from(&best.fit.std_errors);
        }
        // Re-read every parameter from the joint fit (earlier ones were re-fitted).
        self.identified.clear();
        for (i, &k) in best.fit.kinds.iter().enumerate() {
            let frac = if k == best.kind {
                best.explained_fraction
            } else {
                self.rounds
                    .iter()
                    .find_map(|r| {
                        r.candidates
                            .first()
                            .filter(|c| c.kind == k && r.accepted)
                            .map(|c| c.explained_fraction)
                    })
                    .unwrap_or(0.0)
            };
            self.identified.push(IdentifiedEffect {
                kind: k,
                value: best.fit.values[i],
                std_error: best.fit.std_errors[i],
                ci95: best.fit.ci95(i),
                explained_fraction: frac,
                windows: Vec::new(),
            });
        }
        self.current = best.fit.effects(base);
        self.current_cost = best.held_out_cost;
        self.current_fit = Some(best.fit);
        // The noise floor depends on the dynamics (more vigorous motion amplifies the start
        // state's noise more): re-estimate it with the corrected model.
        self.noise_floor = noise_floor(prep, &prep.plant(scene, &self.current)?, settings)?;
        self.evaluations += 1;
        Ok(())
    }

    /// After the rounds: named effects that leave a residual far above the noise are withdrawn
    /// (the outcome becomes an unexplained residual); otherwise each one's identifying windows
    /// are found. Returns the corrected model's held-out residuals.
    fn conclude(
        &mut self,
        nominal: &Nominal,
        settings: &GapSettings,
    ) -> Result<Vec<WindowResidual>> {
        let (prep, scene, base) = (&nominal.prep, &nominal.scene, &settings.base);
        if self.outcome != Outcome::Identified {
            return Ok(nominal.held_residuals.clone());
        }
        // The floor estimate is itself noisy (a few windows, one seed): judge against the larger
        // of the nominal and the corrected model's floors.
        if self.current_cost
            > settings.max_final_over_noise * self.noise_floor.max(nominal.noise_floor)
        {
            // The named effects leave a residual far above the noise: they do not explain the
            // gap, they only absorb part of it. Do not name them.
            tracing::info!(
                current_cost = self.current_cost,
                noise_floor = self.noise_floor,
                "named effects leave a real residual"
            );
            self.outcome = Outcome::UnexplainedResidual;
            self.evidence = Evidence::HeldOut;
            self.identified.clear();
            self.current = base.clone();
            self.noise_floor = nominal.noise_floor;
            return Ok(nominal.held_residuals.clone());
        }
        let plant = prep.plant(scene, &self.current)?;
        let corrected_held = prep.simulate(&plant, &nominal.held)?;
        self.evaluations += 1;
        // Which windows identified each effect: every window (fit and held-out) simulated
        // with all named effects and with all but this one; the windows where leaving it out
        // costs the most, relative to their own noise floor.
        let with_all: Vec<f64> = prep
            .simulate(&plant, &nominal.all)?
            .iter()
            .map(WindowResidual::cost)
            .collect();
        self.evaluations += 1;
        let floor: Vec<f64> = nominal
            .per_window
            .iter()
            .map(|r| r.iter().sum::<f64>() / r.len().max(1) as f64)
            .collect();
        for e in &mut self.identified {
            let mut without = self.current.clone();
            match base.get(e.kind) {
                Some(v) => without.set(e.kind, v),
                None => {
                    without.0.remove(&e.kind);
                }
            }
            let costs = prep.simulate(&prep.plant(scene, &without)?, &nominal.all)?;
            self.evaluations += 1;
            e.windows = identifying_windows(prep, &costs, &with_all, &floor);
        }
        Ok(corrected_held)
    }
}

/// Open-loop replays of the whole log from its first state: the nominal model and the
/// corrected one (`corrected`; the same replay when it is the nominal model).
///
/// # Errors
/// Simulator errors building the corrected scene (a failed replay is `None`, not an error).
fn replay_both(
    nominal: &Nominal,
    corrected: &Effects,
    settings: &GapSettings,
) -> Result<(Option<ReplayError>, Option<ReplayError>)> {
    let replay_nominal = full_replay(&nominal.prep, &nominal.plant).ok();
    let replay_corrected = if *corrected == settings.base {
        replay_nominal.clone()
    } else {
        full_replay(
            &nominal.prep,
            &nominal.prep.plant(&nominal.scene, corrected)?,
        )
        .ok()
    };
    Ok((replay_nominal, replay_corrected))
}

/// In-sample naming of a strongly localised residual (see `GapSettings::in_sample_min_ratio`):
/// the candidate (index into `cands`) that explains the significant windows, if one does
/// clearly, with the evidence.
#[allow(clippy::too_many_arguments)]
fn in_sample_naming(
    prep: &Prepared,
    scene: &SceneSettings,
    base: &Effects,
    cands: &[CandidateScore],
    localized: &LocalizedTest,
    held_out_cost: f64,
    noise_floor: f64,
    settings: &GapSettings,
    evaluations: &mut usize,
) -> Result<Option<(usize, Evidence)>> {
    if settings.in_sample_min_ratio <= 0.0 || cands.len() < 2 {
        return Ok(None);
    }
    let sig: Vec<&crate::significance::WindowEvidence> =
        localized.windows.iter().filter(|w| w.significant).collect();
    let strongest = sig.iter().map(|w| w.ratio).fold(0.0, f64::max);
    if sig.is_empty() || strongest < settings.in_sample_min_ratio {
        return Ok(None);
    }
    let idx: Vec<usize> = sig.iter().map(|w| w.window).collect();
    // The excess over the nuisance-corrected floor, as in the localised test.
    let floor: Vec<f64> = sig.iter().map(|w| localized.scale * w.noise_mean).collect();
    let excess0: f64 = sig
        .iter()
        .zip(&floor)
        .map(|(w, f)| (w.cost - f).max(0.0))
        .sum();
    if excess0 <= 0.0 {
        return Ok(None);
    }
    let mut explained = Vec::with_capacity(cands.len());
    for c in cands {
        let plant = prep.plant(scene, &c.fit.effects(base))?;
        let res = prep.simulate(&plant, &idx)?;
        *evaluations += 1;
        let left: f64 = res
            .iter()
            .map(|r| {
                let f = idx
                    .iter()
                    .position(|&i| i == r.window)
                    .map_or(0.0, |k| floor[k]);
                (r.cost() - f).max(0.0)
            })
            .sum();
        explained.push(1.0 - left / excess0);
    }
    let mut order: Vec<usize> = (0..cands.len()).collect();
    order.sort_by(|&a, &b| explained[b].total_cmp(&explained[a]));
    let (i, j) = (order[0], order[1]);
    let left_best = 1.0 - explained[i];
    let left_runner = 1.0 - explained[j];
    let ok = explained[i] >= settings.in_sample_min_explained
        && left_best <= settings.in_sample_margin * left_runner
        && cands[i].held_out_cost
            <= held_out_cost + settings.in_sample_max_held_out_loss * noise_floor;
    tracing::info!(
        best = %cands[i].kind,
        explained = explained[i],
        runner_up = %cands[j].kind,
        runner_up_explained = explained[j],
        ok,
        "in-sample test of the localised windows"
    );
    Ok(ok.then(|| {
        (
            i,
            Evidence::InSample {
                windows: idx,
                explained: explained[i],
                runner_up_explained: explained[j],
            },
        )
    }))
}

/// The noise floor averaged over `settings.noise_floor_realizations` seeds (one realization is
/// noisy: a few windows with contact changes dominate it).
fn noise_floor(prep: &Prepared, plant: &Plant, settings: &GapSettings) -> Result<f64> {
    let n = settings.noise_floor_realizations.max(1);
    let mut sum = 0.0;
    for r in 0..n {
        sum += prep.noise_floor_cost(plant, settings.seed.wrapping_add(1_000_003 * r as u64))?;
    }
    Ok(sum / n as f64)
}

/// Noise-only costs of windows `which` on `plant`: `out[i][r]` for window `which[i]` and
/// realization `r` (the seeds of [`noise_floor`]).
fn noise_window_realizations(
    prep: &Prepared,
    plant: &Plant,
    settings: &GapSettings,
    which: &[usize],
) -> Result<Vec<Vec<f64>>> {
    let n = settings.noise_floor_realizations.max(2);
    let mut out = vec![Vec::with_capacity(n); which.len()];
    for r in 0..n {
        let costs = prep.noise_window_costs(
            plant,
            settings.seed.wrapping_add(1_000_003 * r as u64),
            which,
        )?;
        for (o, c) in out.iter_mut().zip(costs) {
            o.push(c);
        }
    }
    Ok(out)
}

/// Levenberg-Marquardt refinement of a coarse candidate fit (`slot`: kind, fit, refined).
fn refine(
    prep: &Prepared,
    scene: &SceneSettings,
    base: &Effects,
    slot: &mut (EffectKind, Fit, bool),
    lm_iterations: usize,
    settings: &GapSettings,
    evaluations: &mut usize,
) -> Result<()> {
    // A candidate with companions (the payload's mass and position) has correlated parameters
    // that coordinate-wise grid scans leave far from the joint optimum: two more iterations per
    // companion.
    let fs = FitSettings {
        max_iterations: lm_iterations + 2 * slot.0.companions().len(),
        ..settings.fit.clone()
    };
    let f = fit(prep, scene, base, &slot.1.kinds, &slot.1.values, &fs)?;
    *evaluations += f.evaluations;
    slot.1 = f;
    slot.2 = true;
    Ok(())
}

/// Held-out residuals of `effects` (for plots).
///
/// # Errors
/// Simulator errors.
pub fn held_out_residuals(
    prep: &Prepared,
    scene: &SceneSettings,
    effects: &Effects,
) -> Result<Vec<WindowResidual>> {
    let plant = prep.plant(scene, effects)?;
    prep.simulate(&plant, &prep.window_indices(true))
}
