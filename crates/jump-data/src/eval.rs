//! [`EvalSummary`]: an evaluation's episodes in one record, as `jumpctl eval` writes it to
//! `summary.json` and `jumpctl report` reads it back ([`EvalSummary::load`]).

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result, read_text};
use crate::report::EpisodeReport;

/// What the errors call a summary file.
const WHAT: &str = "evaluation summary";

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
    /// Position error at the end of the trajectory (m; unstable episodes left out). Zero when
    /// a summary does not record it.
    #[serde(default)]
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
    /// Starts rejected for their tilt and drawn anew, over all episodes. Zero when a summary
    /// does not record it.
    #[serde(default)]
    pub start_redraws: u64,
    /// The episodes by their block step (front minus rear block height,
    /// [`BLOCK_STEP_EDGES_M`]); empty when no episode starts on blocks.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub by_block_step: Vec<BlockStepBin>,
}

/// The inner edges of the block-step bins (m): steps below -5 cm, -5 to -2 cm, within ±2 cm,
/// 2 to 5 cm and above 5 cm. A 5 cm step pitches the A1 by about 8 degrees at the start.
pub const BLOCK_STEP_EDGES_M: [f64; 4] = [-0.05, -0.02, 0.02, 0.05];

/// The episodes whose block step (front minus rear block height,
/// [`crate::NoiseSample::block_step_m`]) lies in `[lower_m, upper_m)`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct BlockStepBin {
    /// Lower edge (m); `None`: open below.
    pub lower_m: Option<f64>,
    /// Upper edge (m); `None`: open above.
    pub upper_m: Option<f64>,
    /// Episodes in the bin.
    pub episodes: usize,
    /// Their reward.
    pub reward: MeanStd,
    /// Fraction of them that landed.
    pub landed_rate: f64,
    /// How many of them flipped.
    pub flips: usize,
}

impl BlockStepBin {
    /// The bins of `reports` over [`BLOCK_STEP_EDGES_M`]; empty when no episode has blocks.
    pub fn of(reports: &[EpisodeReport]) -> Vec<Self> {
        if !reports.iter().any(|r| r.noise.has_blocks()) {
            return Vec::new();
        }
        let e = BLOCK_STEP_EDGES_M;
        let mut bounds = vec![(None, Some(e[0]))];
        bounds.extend(e.windows(2).map(|w| (Some(w[0]), Some(w[1]))));
        bounds.push((Some(e[e.len() - 1]), None));
        bounds
            .into_iter()
            .map(|(lower_m, upper_m)| {
                let inside: Vec<&EpisodeReport> = reports
                    .iter()
                    .filter(|r| {
                        let s = r.noise.block_step_m();
                        lower_m.is_none_or(|l| s >= l) && upper_m.is_none_or(|u| s < u)
                    })
                    .collect();
                let n = inside.len();
                Self {
                    lower_m,
                    upper_m,
                    episodes: n,
                    reward: MeanStd::of(&inside.iter().map(|r| r.reward).collect::<Vec<_>>()),
                    landed_rate: if n == 0 {
                        0.0
                    } else {
                        inside.iter().filter(|r| r.landed).count() as f64 / n as f64
                    },
                    flips: inside.iter().filter(|r| r.flipped).count(),
                }
            })
            .collect()
    }

    /// The bin's range in cm, e.g. `< -5 cm`, `-5 to -2 cm`, `>= 5 cm`.
    pub fn label(&self) -> String {
        let cm = |m: f64| format!("{:+}", (m * 100.0).round());
        match (self.lower_m, self.upper_m) {
            (None, Some(u)) => format!("< {} cm", cm(u)),
            (Some(l), None) => format!(">= {} cm", cm(l)),
            (Some(l), Some(u)) => format!("{} to {} cm", cm(l), cm(u)),
            (None, None) => "all".to_owned(),
        }
    }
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
            by_block_step: BlockStepBin::of(reports),
        }
    }

    /// Reads a `summary.json`.
    ///
    /// # Errors
    /// [`Error::Io`], [`Error::Json`] (not a summary: a missing or mistyped field, named; a
    /// mean written as `null` for NaN included).
    pub fn load(path: &Path) -> Result<Self> {
        Self::from_json_str(&read_text(WHAT, path)?, path)
    }

    /// Parses the text of a `summary.json` (`path` is only used in errors).
    ///
    /// # Errors
    /// As [`EvalSummary::load`], without the I/O error.
    pub fn from_json_str(text: &str, path: &Path) -> Result<Self> {
        serde_json::from_str(text).map_err(|source| Error::Json {
            what: WHAT,
            path: path.to_path_buf(),
            source,
        })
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
