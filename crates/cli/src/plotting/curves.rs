//! Training curves of `jumpctl train` run folders, and their mean and spread over seeds on a
//! common step grid.
//!
//! Runs of different lengths are **cut to the shortest**: the grid spans the steps every seed
//! has reached (from the latest first point to the earliest last point), and each seed is
//! linearly interpolated onto it. Nothing is extrapolated.

use std::path::{Path, PathBuf};

use anyhow::bail;

use crate::commands::plot::plotting::table::Table;

/// What a training curve shows.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub(crate) enum Metric {
    /// Rolling mean of the training episodes' returns (`episodes.csv`), like the paper's
    /// "episode reward mean" (Stable-Baselines3's `ep_rew_mean`).
    Rolling,
    /// The periodic deterministic evaluations (`eval.csv`, `mean_return`).
    Eval,
}

impl Metric {
    /// Axis text.
    pub(crate) fn describe(self, window: usize) -> String {
        match self {
            Metric::Rolling => format!("episode reward, rolling mean of {window} episodes"),
            Metric::Eval => "deterministic evaluation, mean return".to_owned(),
        }
    }
}

/// How the spread over seeds is shown.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub(crate) enum Spread {
    /// Between the lowest and the highest seed.
    MinMax,
    /// Mean ± one (population) standard deviation.
    Std,
    /// No band.
    None,
}

/// One seed's curve: (environment steps, value) points in step order.
#[derive(Clone, Debug)]
pub(crate) struct Curve {
    /// Environment steps.
    pub(crate) steps: Vec<f64>,
    /// Values.
    pub(crate) values: Vec<f64>,
    /// The file the curve was read from.
    pub(crate) source: PathBuf,
}

/// Reads a run folder's curve.
pub(crate) fn read_curve(run: &Path, metric: Metric, window: usize) -> anyhow::Result<Curve> {
    if !run.is_dir() {
        bail!("{}: not a run folder (no such directory)", run.display());
    }
    let (file, column) = match metric {
        Metric::Rolling => ("episodes.csv", "return"),
        Metric::Eval => ("eval.csv", "mean_return"),
    };
    let path = run.join(file);
    let table = Table::read(&path)?;
    if table.is_empty() {
        match metric {
            Metric::Rolling => bail!("{}: no episodes (only the header)", path.display()),
            Metric::Eval => bail!(
                "{}: no evaluation rows (the run has not reached its first evaluation; \
                 `--metric rolling` uses episodes.csv)",
                path.display()
            ),
        }
    }
    let steps = table.numbers("env_steps")?;
    table.require_non_decreasing("env_steps", &steps)?;
    let raw = table.numbers(column)?;
    let values = match metric {
        Metric::Rolling => rolling_mean(&raw, window.max(1)),
        Metric::Eval => raw,
    };
    Ok(Curve {
        steps,
        values,
        source: path,
    })
}

/// Trailing mean over up to `window` values (fewer at the start).
pub(crate) fn rolling_mean(xs: &[f64], window: usize) -> Vec<f64> {
    let mut out = Vec::with_capacity(xs.len());
    let mut sum = 0.0;
    for (i, &x) in xs.iter().enumerate() {
        sum += x;
        if i >= window {
            sum -= xs[i - window];
        }
        out.push(sum / (i + 1).min(window) as f64);
    }
    out
}

/// Linear interpolation of a curve at `x` (inside its step range).
fn interpolate(c: &Curve, x: f64) -> f64 {
    let k = c.steps.partition_point(|&s| s <= x);
    if k == 0 {
        return c.values[0];
    }
    if k >= c.steps.len() {
        return c.values[c.steps.len() - 1];
    }
    let (x0, x1) = (c.steps[k - 1], c.steps[k]);
    let (y0, y1) = (c.values[k - 1], c.values[k]);
    if x1 > x0 {
        y0 + (y1 - y0) * (x - x0) / (x1 - x0)
    } else {
        y1
    }
}

/// Mean and spread of several seeds on a common step grid.
#[derive(Clone, Debug)]
pub(crate) struct Aggregate {
    /// Grid (environment steps).
    pub(crate) steps: Vec<f64>,
    /// Mean over seeds.
    pub(crate) mean: Vec<f64>,
    /// Population standard deviation over seeds.
    pub(crate) std: Vec<f64>,
    /// Lowest seed.
    pub(crate) min: Vec<f64>,
    /// Highest seed.
    pub(crate) max: Vec<f64>,
    /// Number of seeds.
    pub(crate) seeds: usize,
}

impl Aggregate {
    /// The band's (lower, upper) edges.
    pub(crate) fn band(&self, spread: Spread) -> Option<(Vec<f64>, Vec<f64>)> {
        match spread {
            Spread::None => None,
            Spread::MinMax => Some((self.min.clone(), self.max.clone())),
            Spread::Std => Some((
                self.mean
                    .iter()
                    .zip(&self.std)
                    .map(|(m, s)| m - s)
                    .collect(),
                self.mean
                    .iter()
                    .zip(&self.std)
                    .map(|(m, s)| m + s)
                    .collect(),
            )),
        }
    }
}

/// Aggregates `curves` on a common grid: the union of their steps inside the range all of them
/// cover (cut to the shortest run), thinned to at most `max_points` evenly spaced steps.
pub(crate) fn aggregate(curves: &[Curve], max_points: usize) -> anyhow::Result<Aggregate> {
    let Some(first) = curves.first() else {
        bail!("no runs given");
    };
    for c in curves {
        if c.steps.is_empty() {
            bail!("{}: no points", c.source.display());
        }
    }
    let lo = curves.iter().map(|c| c.steps[0]).fold(f64::MIN, f64::max);
    let hi = curves
        .iter()
        .map(|c| c.steps[c.steps.len() - 1])
        .fold(f64::MAX, f64::min);
    if lo > hi {
        bail!(
            "the runs do not overlap in environment steps (one starts at {lo}, another ends at \
             {hi}; first: {})",
            first.source.display()
        );
    }
    let mut grid: Vec<f64> = curves
        .iter()
        .flat_map(|c| c.steps.iter().copied())
        .filter(|&s| (lo..=hi).contains(&s))
        .collect();
    grid.sort_by(f64::total_cmp);
    grid.dedup();
    let max_points = max_points.max(2);
    if grid.len() > max_points {
        grid = (0..max_points)
            .map(|i| lo + (hi - lo) * i as f64 / (max_points - 1) as f64)
            .collect();
    }
    let n = curves.len() as f64;
    let mut a = Aggregate {
        steps: grid.clone(),
        mean: Vec::with_capacity(grid.len()),
        std: Vec::with_capacity(grid.len()),
        min: Vec::with_capacity(grid.len()),
        max: Vec::with_capacity(grid.len()),
        seeds: curves.len(),
    };
    for &x in &grid {
        let ys: Vec<f64> = curves.iter().map(|c| interpolate(c, x)).collect();
        let mean = ys.iter().sum::<f64>() / n;
        let var = ys.iter().map(|y| (y - mean).powi(2)).sum::<f64>() / n;
        a.mean.push(mean);
        a.std.push(var.sqrt());
        a.min.push(ys.iter().copied().fold(f64::MAX, f64::min));
        a.max.push(ys.iter().copied().fold(f64::MIN, f64::max));
    }
    Ok(a)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn curve(steps: &[f64], values: &[f64]) -> Curve {
        Curve {
            steps: steps.to_vec(),
            values: values.to_vec(),
            source: PathBuf::from("c"),
        }
    }

    #[test]
    fn rolling_mean_is_trailing() {
        assert_eq!(
            rolling_mean(&[1.0, 3.0, 5.0, 7.0], 2),
            vec![1.0, 2.0, 4.0, 6.0]
        );
        assert_eq!(rolling_mean(&[4.0, 2.0], 100), vec![4.0, 3.0]);
    }

    #[test]
    fn aggregate_cuts_to_the_shortest_and_interpolates() {
        let a = curve(&[0.0, 10.0, 20.0, 30.0], &[0.0, 10.0, 20.0, 30.0]);
        let b = curve(&[0.0, 5.0, 20.0], &[2.0, 2.0, 2.0]);
        let g = aggregate(&[a, b], 100).unwrap();
        assert_eq!(g.steps, vec![0.0, 5.0, 10.0, 20.0]);
        assert_eq!(g.seeds, 2);
        // At 5: a interpolates to 5, b is 2.
        assert!((g.mean[1] - 3.5).abs() < 1e-12);
        assert!((g.std[1] - 1.5).abs() < 1e-12);
        assert_eq!((g.min[1], g.max[1]), (2.0, 5.0));
        assert!((g.mean[3] - 11.0).abs() < 1e-12);
        let (lo, hi) = g.band(Spread::Std).unwrap();
        assert!((lo[3] - 2.0).abs() < 1e-12 && (hi[3] - 20.0).abs() < 1e-12);
    }

    #[test]
    fn aggregate_thins_long_grids_and_rejects_disjoint_runs() {
        let steps: Vec<f64> = (0..1000).map(f64::from).collect();
        let g = aggregate(&[curve(&steps, &steps)], 50).unwrap();
        assert_eq!(g.steps.len(), 50);
        assert_eq!(g.steps[49], 999.0);
        assert!((g.mean[10] - g.steps[10]).abs() < 1e-9);
        let e = aggregate(
            &[curve(&[0.0, 1.0], &[0.0; 2]), curve(&[5.0, 6.0], &[0.0; 2])],
            10,
        );
        assert!(e.is_err());
    }
}
