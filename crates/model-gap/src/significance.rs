//! Is the gap real? Two tests of the nominal model's residual against what the sensor noise
//! alone produces:
//!
//! - **global**: the held-out cost must exceed the noise floor by a factor
//!   (`GapSettings::min_gap_over_noise`);
//! - **localised**: a residual concentrated in a few windows is evidence even when the global
//!   ratio is small (a power limit binding only during a push-off). Every window (fit and
//!   held-out alike: the nominal model has no fitted parameter) is compared with its own noise
//!   floor. Under noise alone a window's cost `c` is modelled as `m chi2_k / k` (Satterthwaite:
//!   `m` the expected noise-only cost, `k = 2 / relative variance`, the relative variance the
//!   larger of the window's own and the pooled one, so heavy-tailed windows such as landing
//!   impacts are not under-protected); `m` is estimated by the mean of `R` realizations, so
//!   `c / mean` is `F(k, R k)`. The ratios `c / m` are first divided by their
//!   median over windows relative to the null median (if above 1), so a noise level
//!   misestimated by the same factor everywhere does not make every window significant. A
//!   window is significant when its p-value is below `alpha / windows` (Bonferroni: the
//!   family-wise false-alarm rate is at most `alpha`).

use serde::{Deserialize, Serialize};

/// The localised test's result for one window.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct WindowEvidence {
    /// Index into `Prepared::windows`.
    pub window: usize,
    /// Whether the window is held out of the fit.
    pub held_out: bool,
    /// The nominal model's cost in the window.
    pub cost: f64,
    /// Mean noise-only cost of the window.
    pub noise_mean: f64,
    /// Effective degrees of freedom of the window's noise-only cost.
    pub dof: f64,
    /// Cost over the noise mean, after the global scale correction (F-distributed under the
    /// null).
    pub ratio: f64,
    /// Significance threshold of `ratio` (Bonferroni-corrected).
    pub threshold: f64,
    /// Whether the window's residual is significant.
    pub significant: bool,
}

/// The localised test over all windows.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct LocalizedTest {
    /// Family-wise false-alarm rate.
    pub alpha: f64,
    /// Factor the raw ratios were divided by (>= 1: their median over the null median).
    pub scale: f64,
    /// Pooled relative variance of the windows' noise-only costs.
    pub pooled_rel_variance: f64,
    /// Every window, in window order.
    pub windows: Vec<WindowEvidence>,
    /// Sum over the significant windows of cost - scale x noise mean (all windows).
    pub excess: f64,
    /// The same over the significant held-out windows only.
    pub excess_held_out: f64,
    /// Sum of the noise means of all windows.
    pub noise_total: f64,
    /// Standard deviation of the held-out windows' summed noise-only cost (each window's
    /// variance 2 mean^2 / dof): how much the held-out cost of a perfect model varies with the
    /// noise alone.
    #[serde(default)]
    pub held_out_noise_sd: f64,
}

impl LocalizedTest {
    /// Number of significant windows.
    pub fn significant_windows(&self) -> usize {
        self.windows.iter().filter(|w| w.significant).count()
    }
}

/// Runs the localised test. `cost[i]` is the nominal model's cost in window `window[i]`,
/// `noise[i]` its noise-only costs (one per realization, at least 2), `held_out[i]` whether it
/// is a held-out window.
pub fn localized_test(
    window: &[usize],
    held_out: &[bool],
    cost: &[f64],
    noise: &[Vec<f64>],
    alpha: f64,
) -> LocalizedTest {
    let n = cost.len();
    let mean: Vec<f64> = noise
        .iter()
        .map(|r| r.iter().sum::<f64>() / r.len().max(1) as f64)
        .collect();
    let rel_var: Vec<f64> = noise
        .iter()
        .zip(&mean)
        .map(|(r, &m)| {
            if r.len() < 2 || m <= 0.0 {
                return f64::NAN;
            }
            let v = r.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (r.len() - 1) as f64;
            v / (m * m)
        })
        .collect();
    let finite: Vec<f64> = rel_var.iter().copied().filter(|v| v.is_finite()).collect();
    let pooled = if finite.is_empty() {
        2.0
    } else {
        finite.iter().sum::<f64>() / finite.len() as f64
    };
    let dof = |rv: f64| -> f64 {
        let v = if rv.is_finite() {
            rv.max(pooled)
        } else {
            pooled
        };
        (2.0 / v.max(1e-6)).clamp(1.0, 1.0e5)
    };
    let k: Vec<f64> = rel_var.iter().map(|&v| dof(v)).collect();
    let raw: Vec<f64> = cost
        .iter()
        .zip(&mean)
        .map(|(&c, &m)| c / m.max(1e-300))
        .collect();
    // Global scale: the median ratio over the median of the null (chi2_k / k at the pooled k).
    let mut sorted = raw.clone();
    sorted.sort_by(f64::total_cmp);
    let med = if sorted.is_empty() {
        1.0
    } else {
        sorted[sorted.len() / 2]
    };
    let reps = noise.iter().map(Vec::len).min().unwrap_or(2).max(1) as f64;
    // The ratio of a window's cost to the mean of `reps` noise-only realizations is F(k, reps k)
    // under the null (the mean is itself noisy).
    let scale = (med / f_quantile(dof(pooled), reps * dof(pooled), 0.5)).max(1.0);
    let tail = alpha / n.max(1) as f64;
    let mut out = LocalizedTest {
        alpha,
        scale,
        pooled_rel_variance: pooled,
        windows: Vec::with_capacity(n),
        excess: 0.0,
        excess_held_out: 0.0,
        noise_total: mean.iter().sum(),
        held_out_noise_sd: (0..n)
            .filter(|&i| held_out[i])
            .map(|i| 2.0 * mean[i] * mean[i] / k[i])
            .sum::<f64>()
            .sqrt(),
    };
    for i in 0..n {
        let threshold = f_quantile(k[i], reps * k[i], 1.0 - tail);
        let ratio = raw[i] / scale;
        let significant = ratio > threshold && mean[i] > 0.0;
        if significant {
            let e = cost[i] - scale * mean[i];
            out.excess += e;
            if held_out[i] {
                out.excess_held_out += e;
            }
        }
        out.windows.push(WindowEvidence {
            window: window[i],
            held_out: held_out[i],
            cost: cost[i],
            noise_mean: mean[i],
            dof: k[i],
            ratio,
            threshold,
            significant,
        });
    }
    out
}

/// Quantile `p` of the F distribution with `d1` and `d2` degrees of freedom (Paulson's
/// cube-root normal approximation); infinite where the approximation has no root (far tails
/// with few `d2`).
pub fn f_quantile(d1: f64, d2: f64, p: f64) -> f64 {
    let (v1, v2) = (2.0 / (9.0 * d1), 2.0 / (9.0 * d2));
    let (a, b) = (1.0 - v2, 1.0 - v1);
    let z = normal_quantile(p);
    let qa = a * a - z * z * v2;
    let qc = b * b - z * z * v1;
    let disc = a * a * b * b - qa * qc;
    if qa <= 0.0 || disc < 0.0 {
        return f64::INFINITY;
    }
    let y = (a * b + z.signum() * disc.sqrt()) / qa;
    y.max(0.0).powi(3)
}

/// Quantile `p` of `chi2_k / k` (Wilson-Hilferty: `(chi2_k / k)^(1/3)` is nearly normal with
/// mean `1 - 2/(9k)` and variance `2/(9k)`).
pub fn chi2_over_k_quantile(k: f64, p: f64) -> f64 {
    let v = 2.0 / (9.0 * k);
    let z = normal_quantile(p);
    (1.0 - v + z * v.sqrt()).max(0.0).powi(3)
}

/// Complementary error function (Numerical Recipes' Chebyshev fit, relative error < 1.2e-7).
fn erfc(x: f64) -> f64 {
    let z = x.abs();
    let t = 1.0 / (1.0 + 0.5 * z);
    let poly = -z * z - 1.265_512_23
        + t * (1.000_023_68
            + t * (0.374_091_96
                + t * (0.096_784_18
                    + t * (-0.186_288_06
                        + t * (0.278_868_07
                            + t * (-1.135_203_98
                                + t * (1.488_515_87 + t * (-0.822_152_23 + t * 0.170_872_77))))))));
    let r = t * poly.exp();
    if x >= 0.0 { r } else { 2.0 - r }
}

/// Standard normal upper tail `P(Z > z)`.
pub fn normal_tail(z: f64) -> f64 {
    0.5 * erfc(z / std::f64::consts::SQRT_2)
}

/// Standard normal quantile (bisection on [`normal_tail`]; `p` in (0, 1)).
pub fn normal_quantile(p: f64) -> f64 {
    let p = p.clamp(1e-300, 1.0 - 1e-16);
    let (mut lo, mut hi) = (-40.0_f64, 40.0_f64);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if 1.0 - normal_tail(mid) < p {
            lo = mid;
        } else {
            hi = mid;
        }
        if hi - lo < 1e-12 {
            break;
        }
    }
    0.5 * (lo + hi)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_distr::{ChiSquared, Distribution};

    #[test]
    fn normal_quantiles_match_tables() {
        assert!((normal_quantile(0.975) - 1.959_964).abs() < 1e-5);
        assert!((normal_quantile(0.5)).abs() < 1e-6);
        assert!((normal_quantile(1.0 - 1e-4) - 3.719_016).abs() < 1e-4);
        assert!((normal_tail(-1.0) - 0.841_344_7).abs() < 1e-6);
    }

    #[test]
    fn f_quantile_close_to_tables() {
        // F(5, 20) 0.99 = 4.103; F(3, 12) 0.999 = 10.80; F(10, 40) 0.5 = 0.950.
        assert!((f_quantile(5.0, 20.0, 0.99) - 4.103).abs() < 0.1);
        assert!((f_quantile(3.0, 12.0, 0.999) - 10.80).abs() < 0.6);
        assert!((f_quantile(10.0, 40.0, 0.5) - 0.950).abs() < 0.01);
    }

    #[test]
    fn chi2_quantile_close_to_tables() {
        // chi2_10 0.99 quantile = 23.209; chi2_3 0.999 = 16.266.
        assert!((10.0 * chi2_over_k_quantile(10.0, 0.99) - 23.209).abs() < 0.15);
        assert!((3.0 * chi2_over_k_quantile(3.0, 0.999) - 16.266).abs() < 0.6);
    }

    /// Noise-only windows (scaled chi-square costs, 4 realizations) rarely give a significant
    /// window; one window with a localised excess is found, even though the global ratio is
    /// only about 1.25.
    #[test]
    fn localized_excess_found_noise_alone_not() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(5);
        let chi = ChiSquared::new(8.0).unwrap();
        let n = 80;
        let mut false_alarms = 0;
        for trial in 0..50 {
            let m: Vec<f64> = (0..n).map(|i| 10.0 + (i % 7) as f64).collect();
            let draw = |mi: f64, rng: &mut rand_chacha::ChaCha8Rng| mi * chi.sample(rng) / 8.0;
            let noise: Vec<Vec<f64>> = m
                .iter()
                .map(|&mi| (0..4).map(|_| draw(mi, &mut rng)).collect())
                .collect();
            let mut cost: Vec<f64> = m.iter().map(|&mi| draw(mi, &mut rng)).collect();
            let idx: Vec<usize> = (0..n).collect();
            let held: Vec<bool> = (0..n).map(|i| i % 2 == 1).collect();
            let t = localized_test(&idx, &held, &cost, &noise, 0.01);
            false_alarms += usize::from(t.significant_windows() > 0);
            if trial == 0 {
                cost[17] += 20.0 * m[17];
                let total: f64 = cost.iter().sum::<f64>() / m.iter().sum::<f64>();
                assert!(total < 1.4, "{total}");
                let t = localized_test(&idx, &held, &cost, &noise, 0.01);
                assert_eq!(t.significant_windows(), 1);
                assert!(t.windows[17].significant);
                assert!(t.excess > 15.0 * m[17], "{}", t.excess);
            }
        }
        assert!(false_alarms <= 3, "{false_alarms} of 50");
    }
}
