//! Running observation normalization (mean and variance by Welford's algorithm).

use serde::{Deserialize, Serialize};

/// Scalar normalizer state (the mean and squared deviations are stored as `f64` arrays).
#[derive(Clone, Debug, Serialize, Deserialize)]
pub(crate) struct NormMeta {
    pub(crate) count: u64,
    pub(crate) clip: f64,
}

/// Running per-component mean and variance of observations; normalizes to
/// `clip((x - mean) / sqrt(var + 1e-8), -clip, clip)`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ObsNormalizer {
    /// Observations seen.
    pub count: u64,
    /// Running mean.
    pub mean: Vec<f64>,
    /// Running sum of squared deviations.
    pub m2: Vec<f64>,
    /// Clip bound of the normalized value.
    pub clip: f64,
}

impl ObsNormalizer {
    /// No observation seen yet (the identity until the first update).
    pub fn new(dim: usize, clip: f64) -> Self {
        Self {
            count: 0,
            mean: vec![0.0; dim],
            m2: vec![0.0; dim],
            clip,
        }
    }

    /// Adds one observation to the statistics.
    pub fn update(&mut self, obs: &[f64]) {
        self.count += 1;
        let n = self.count as f64;
        for ((m, s), &x) in self.mean.iter_mut().zip(self.m2.iter_mut()).zip(obs) {
            let d = x - *m;
            *m += d / n;
            *s += d * (x - *m);
        }
    }

    /// Per-component `(mean, 1 / std)` for the current statistics (identity before any data).
    pub fn scale(&self) -> (Vec<f64>, Vec<f64>) {
        if self.count == 0 {
            return (vec![0.0; self.mean.len()], vec![1.0; self.mean.len()]);
        }
        let n = self.count as f64;
        let inv = self
            .m2
            .iter()
            .map(|s| 1.0 / (s / n + 1e-8).sqrt())
            .collect();
        (self.mean.clone(), inv)
    }

    /// Normalizes `obs` in place.
    pub fn normalize(&self, obs: &mut [f64]) {
        let (mean, inv) = self.scale();
        self.normalize_with(obs, &mean, &inv);
    }

    /// Normalizes `obs` in place with a [`ObsNormalizer::scale`] computed earlier (no
    /// allocation).
    pub fn normalize_with(&self, obs: &mut [f64], mean: &[f64], inv: &[f64]) {
        for ((x, m), s) in obs.iter_mut().zip(mean).zip(inv) {
            *x = ((*x - m) * s).clamp(-self.clip, self.clip);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matches_batch_statistics() {
        let data = [[1.0, 10.0], [2.0, 20.0], [4.0, 30.0], [7.0, 60.0]];
        let mut n = ObsNormalizer::new(2, 10.0);
        for d in &data {
            n.update(d);
        }
        let mean0 = 14.0 / 4.0;
        let var0 = data.iter().map(|d| (d[0] - mean0).powi(2)).sum::<f64>() / 4.0;
        let (m, inv) = n.scale();
        assert!((m[0] - mean0).abs() < 1e-12 && (m[1] - 30.0).abs() < 1e-12);
        assert!((inv[0] - 1.0 / (var0 + 1e-8).sqrt()).abs() < 1e-9);
        let mut x = [mean0, 1e9];
        n.normalize(&mut x);
        assert!(x[0].abs() < 1e-12 && x[1] == 10.0);
    }
}
