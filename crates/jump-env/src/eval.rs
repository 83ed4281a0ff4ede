//! Evaluating a controller over many seeded episodes, in parallel, with a summary table: the
//! feed-forward baseline (zero offsets) or any policy.

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use jump_runner::ACTION_DIM;

use crate::env::{EpisodeReport, JumpEnv};
use crate::error::{Error, Result};
use crate::reference::JumpReference;
use crate::settings::EnvSettings;

/// Maps an observation to an action in `[-1, 1]^12`. `Sync` so episodes can run on threads.
pub trait ActionSource: Sync {
    /// The action for `obs`.
    ///
    /// # Errors
    /// A description of what failed (e.g. a policy of the wrong input size).
    fn action(&self, obs: &[f64]) -> std::result::Result<Vec<f64>, String>;
}

/// The paper's feed-forward baseline: the tracking controller with no offsets.
#[derive(Clone, Copy, Debug, Default)]
pub struct FeedForward;

impl ActionSource for FeedForward {
    fn action(&self, _obs: &[f64]) -> std::result::Result<Vec<f64>, String> {
        Ok(vec![0.0; ACTION_DIM])
    }
}

impl ActionSource for sac::Policy {
    fn action(&self, obs: &[f64]) -> std::result::Result<Vec<f64>, String> {
        self.act(obs).map_err(|e| e.to_string())
    }
}

/// Runs one episode with `source` and returns its report.
///
/// # Errors
/// Environment errors, or [`Error::InvalidAction`] carrying the source's message.
pub fn run_episode(
    env: &mut JumpEnv,
    source: &dyn ActionSource,
    seed: u64,
) -> Result<EpisodeReport> {
    let mut obs = env.reset_episode(seed)?;
    loop {
        let action = source
            .action(&obs)
            .map_err(|reason| Error::InvalidAction { reason })?;
        let step = env.step_episode(&action)?;
        if step.terminated || step.truncated {
            break;
        }
        obs = step.obs;
    }
    env.last_report().cloned().ok_or(Error::NoEpisode)
}

/// Evaluates `source` on `episodes` episodes with seeds `seed, seed + 1, ...`, on `threads`
/// threads (each with its own env); `progress` is called after each episode with the number
/// done. The reports come back in seed order, identical for any thread count.
///
/// # Errors
/// The first environment error.
pub fn evaluate(
    settings: &EnvSettings,
    references: &[JumpReference],
    source: &dyn ActionSource,
    episodes: usize,
    seed: u64,
    threads: usize,
    progress: &(dyn Fn(usize) + Sync),
) -> Result<Vec<EpisodeReport>> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads.max(1))
        .build()
        .map_err(|e| Error::InvalidSetting {
            field: "threads",
            reason: e.to_string(),
        })?;
    let done = std::sync::atomic::AtomicUsize::new(0);
    pool.install(|| {
        (0..episodes)
            .into_par_iter()
            .map_init(
                || JumpEnv::new(settings.clone(), references.to_vec()),
                |env, i| {
                    let env = env.as_mut().map_err(|e| Error::InvalidSetting {
                        field: "env",
                        reason: e.to_string(),
                    })?;
                    let r = run_episode(env, source, seed + i as u64);
                    progress(done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1);
                    r
                },
            )
            .collect()
    })
}

/// Mean and standard deviation.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct MeanStd {
    /// Mean.
    pub mean: f64,
    /// Population standard deviation.
    pub std: f64,
}

impl MeanStd {
    /// Of `xs` (zeros for an empty slice).
    pub fn of(xs: &[f64]) -> Self {
        if xs.is_empty() {
            return Self::default();
        }
        let n = xs.len() as f64;
        let mean = xs.iter().sum::<f64>() / n;
        let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / n;
        Self {
            mean,
            std: var.sqrt(),
        }
    }
}

/// The summary of an evaluation.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EvalSummary {
    /// Number of episodes.
    pub episodes: usize,
    /// The MDP's terminal reward (by default the paper's score at the end of the trajectory).
    pub reward: MeanStd,
    /// The same formula after the landing hold.
    pub post_hold_score: MeanStd,
    /// Fraction of episodes that landed (within 5 cm and 10 degrees after the hold).
    pub landed_rate: f64,
    /// Episodes whose trunk ended the hold upside down.
    pub flips: usize,
    /// Position error at the end of the trajectory (m; unstable episodes left out).
    pub end_position_error_m: MeanStd,
    /// Landing position error after the hold (m).
    pub landing_error_m: MeanStd,
    /// Peak voltage demand per episode (V).
    pub peak_voltage_v: MeanStd,
    /// Largest peak voltage demand over all episodes (V).
    pub max_peak_voltage_v: f64,
    /// Peak total power per episode (W).
    pub peak_power_w: MeanStd,
    /// Largest peak total power over all episodes (W).
    pub max_peak_power_w: f64,
    /// Episodes cut by a simulator instability.
    pub unstable: usize,
    /// Starts rejected for their tilt and drawn anew, over all episodes.
    pub start_redraws: u64,
}

impl EvalSummary {
    /// Summarizes `reports`.
    pub fn of(reports: &[EpisodeReport]) -> Self {
        let col = |f: fn(&EpisodeReport) -> f64| reports.iter().map(f).collect::<Vec<_>>();
        let max = |xs: &[f64]| xs.iter().fold(0.0_f64, |m, &x| m.max(x));
        let v = col(|r| r.peak_voltage_v);
        let p = col(|r| r.peak_power_w);
        let end: Vec<f64> = reports
            .iter()
            .filter_map(|r| r.end_position_error_m)
            .collect();
        Self {
            episodes: reports.len(),
            reward: MeanStd::of(&col(|r| r.reward)),
            post_hold_score: MeanStd::of(&col(|r| r.post_hold_score)),
            landed_rate: if reports.is_empty() {
                0.0
            } else {
                reports.iter().filter(|r| r.landed).count() as f64 / reports.len() as f64
            },
            flips: reports.iter().filter(|r| r.flipped).count(),
            end_position_error_m: MeanStd::of(&end),
            landing_error_m: MeanStd::of(&col(|r| r.landing_error_m)),
            peak_voltage_v: MeanStd::of(&v),
            max_peak_voltage_v: max(&v),
            peak_power_w: MeanStd::of(&p),
            max_peak_power_w: max(&p),
            unstable: reports.iter().filter(|r| r.unstable).count(),
            start_redraws: reports.iter().map(|r| u64::from(r.start_redraws)).sum(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn mean_std_of_known_values() {
        let m = MeanStd::of(&[1.0, 2.0, 3.0, 4.0]);
        assert_eq!(m.mean, 2.5);
        assert!((m.std - 1.25_f64.sqrt()).abs() < 1e-15);
        assert_eq!(MeanStd::of(&[]), MeanStd::default());
    }
}
