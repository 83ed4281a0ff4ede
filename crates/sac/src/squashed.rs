//! The tanh-squashed diagonal Gaussian policy head: reparameterised sampling, log-probability with
//! the change-of-variables correction, and its backward pass.
//!
//! The actor network outputs `2 * act_dim` columns per sample: the means `mu` and the raw
//! log-standard deviations, clamped to `[log_std_min, log_std_max]` (gradient zero outside, as in
//! Stable-Baselines3). With noise `eps ~ N(0, I)`, `u = mu + exp(log_std) * eps` and `a = tanh(u)`;
//!
//! `log pi(a|s) = sum_j [ -eps_j^2 / 2 - log_std_j - ln(2 pi) / 2 - ln(1 - tanh(u_j)^2) ]`,
//!
//! with `ln(1 - tanh(u)^2) = 2 (ln 2 - u - softplus(-2u))` evaluated in that stable form (exact,
//! unlike the `+1e-6` variant, so the correction stays finite when `a` saturates).

use crate::Scalar;

const HALF_LN_2PI: f64 = 0.918_938_533_204_672_8;

/// `ln(1 - tanh(u)^2)`, stable for large `|u|`.
pub fn log_one_minus_tanh_sq<T: Scalar>(u: T) -> T {
    T::of(2.0) * (T::of(std::f64::consts::LN_2) - u - (T::of(-2.0) * u).softplus())
}

/// Bounds of the log standard deviation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LogStdBounds {
    /// Lower bound (Stable-Baselines3: -20).
    pub min: f64,
    /// Upper bound (Stable-Baselines3: 2).
    pub max: f64,
}

/// Samples actions and their log-probabilities for a batch.
///
/// `head` is the actor output (`batch x 2*act_dim`, column-major, means first), `eps` the standard
/// normal noise (`batch x act_dim`). Writes `action` (`batch x act_dim`) and `log_prob` (`batch`).
pub fn sample<T: Scalar>(
    head: &[T],
    eps: &[T],
    batch: usize,
    bounds: LogStdBounds,
    action: &mut [T],
    log_prob: &mut [T],
) {
    let act_dim = eps.len() / batch.max(1);
    let (lo, hi) = (T::of(bounds.min), T::of(bounds.max));
    log_prob.fill(T::of(-HALF_LN_2PI * act_dim as f64));
    for j in 0..act_dim {
        let mu = &head[j * batch..(j + 1) * batch];
        let ls = &head[(act_dim + j) * batch..(act_dim + j + 1) * batch];
        let e = &eps[j * batch..(j + 1) * batch];
        let a = &mut action[j * batch..(j + 1) * batch];
        for i in 0..batch {
            let log_std = ls[i].max(lo).min(hi);
            let u = mu[i] + log_std.exp() * e[i];
            a[i] = u.tanh();
            log_prob[i] += T::of(-0.5) * e[i] * e[i] - log_std - log_one_minus_tanh_sq(u);
        }
    }
}

/// The deterministic (evaluation) action `tanh(mu)` of a batch.
pub fn deterministic<T: Scalar>(head: &[T], batch: usize, action: &mut [T]) {
    let n = action.len();
    action.copy_from_slice(&head[..n]);
    let _ = batch;
    T::tanh_in_place(action);
}

/// Backward pass of [`sample`]: given `d_action` = dL/da (`batch x act_dim`) and `d_log_prob` =
/// dL/d log pi (`batch`), writes dL/d head (`batch x 2*act_dim`) into `d_head`. `action` is the
/// output of [`sample`] for the same `head` and `eps`.
#[allow(clippy::too_many_arguments)]
pub fn sample_backward<T: Scalar>(
    head: &[T],
    eps: &[T],
    action: &[T],
    d_action: &[T],
    d_log_prob: &[T],
    batch: usize,
    bounds: LogStdBounds,
    d_head: &mut [T],
) {
    let act_dim = eps.len() / batch.max(1);
    let (lo, hi) = (T::of(bounds.min), T::of(bounds.max));
    let (one, two, zero) = (T::of(1.0), T::of(2.0), T::of(0.0));
    let (d_mu, d_ls) = d_head.split_at_mut(act_dim * batch);
    for j in 0..act_dim {
        let r = j * batch..(j + 1) * batch;
        let ls = &head[(act_dim + j) * batch..(act_dim + j + 1) * batch];
        let (e, a, da) = (&eps[r.clone()], &action[r.clone()], &d_action[r.clone()]);
        let (dmu, dls) = (&mut d_mu[r.clone()], &mut d_ls[r]);
        for i in 0..batch {
            // dL/du = dL/da (1 - a^2) + dL/dlogp * d logp/du, with d logp/du = 2 tanh(u).
            let du = da[i] * (one - a[i] * a[i]) + d_log_prob[i] * two * a[i];
            dmu[i] = du;
            let raw = ls[i];
            dls[i] = if raw < lo || raw > hi {
                zero
            } else {
                du * raw.exp() * e[i] - d_log_prob[i]
            };
        }
    }
}

/// Log-probability density of an action `a` in (-1, 1)^n under the squashed Gaussian with
/// per-dimension `mean` and (already clamped) `log_std`; used in tests and diagnostics.
pub fn log_prob(mean: &[f64], log_std: &[f64], action: &[f64]) -> f64 {
    mean.iter()
        .zip(log_std)
        .zip(action)
        .map(|((&m, &ls), &a)| {
            let u = a.atanh();
            let z = (u - m) / ls.exp();
            -0.5 * z * z - ls - HALF_LN_2PI - log_one_minus_tanh_sq(u)
        })
        .sum()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Rng;

    const B: LogStdBounds = LogStdBounds {
        min: -20.0,
        max: 2.0,
    };

    #[test]
    fn density_integrates_to_one() {
        // Midpoint rule on a = tanh(u), da = (1 - a^2) du, over u in [-15, 15] (tails below 1e-8 here).
        for (m, ls) in [(0.0, 0.0), (0.7, -0.5), (-1.5, 0.8)] {
            let n = 400_000;
            let (lo, hi) = (-15.0_f64, 15.0_f64);
            let du = (hi - lo) / n as f64;
            let mut total = 0.0;
            for k in 0..n {
                let u = lo + (k as f64 + 0.5) * du;
                let a = u.tanh();
                total += log_prob(&[m], &[ls], &[a]).exp() * (1.0 - a * a) * du;
            }
            assert!(
                (total - 1.0).abs() < 1e-6,
                "mean {m} log_std {ls}: integral {total}"
            );
        }
    }

    #[test]
    fn known_value_at_zero() {
        // a = 0, mu = 0, log_std = 0: density N(0;0,1) / (1 - 0) = 1/sqrt(2 pi).
        let lp = log_prob(&[0.0], &[0.0], &[0.0]);
        assert!((lp + HALF_LN_2PI).abs() < 1e-12);
        let stable = log_one_minus_tanh_sq(30.0_f64);
        assert!((stable - (2.0 * 2.0_f64.ln() - 60.0)).abs() < 1e-9);
    }

    #[test]
    fn sampled_log_prob_matches_density() {
        let mut rng = Rng::new(2);
        let (batch, act) = (5, 3);
        let mut head = vec![0.0_f64; batch * 2 * act];
        rng.fill_normal(&mut head);
        let mut eps = vec![0.0_f64; batch * act];
        rng.fill_normal(&mut eps);
        let (mut a, mut lp) = (vec![0.0; batch * act], vec![0.0; batch]);
        sample(&head, &eps, batch, B, &mut a, &mut lp);
        for i in 0..batch {
            let col = |c: usize| head[c * batch + i];
            let mean: Vec<f64> = (0..act).map(col).collect();
            let ls: Vec<f64> = (act..2 * act).map(col).collect();
            let ai: Vec<f64> = (0..act).map(|j| a[j * batch + i]).collect();
            assert!((log_prob(&mean, &ls, &ai) - lp[i]).abs() < 1e-8);
        }
    }

    #[test]
    fn backward_matches_finite_differences() {
        let mut rng = Rng::new(4);
        let (batch, act) = (4, 2);
        let mut head = vec![0.0_f64; batch * 2 * act];
        rng.fill_normal(&mut head);
        head[batch * act] = 3.0; // a clamped log-std: zero gradient
        let mut eps = vec![0.0_f64; batch * act];
        rng.fill_normal(&mut eps);
        let ca: Vec<f64> = (0..batch * act).map(|k| 0.2 + 0.1 * k as f64).collect();
        let cl: Vec<f64> = (0..batch).map(|k| 0.5 - 0.2 * k as f64).collect();
        let f = |h: &[f64]| {
            let (mut a, mut lp) = (vec![0.0; batch * act], vec![0.0; batch]);
            sample(h, &eps, batch, B, &mut a, &mut lp);
            a.iter().zip(&ca).map(|(a, c)| a * c).sum::<f64>()
                + lp.iter().zip(&cl).map(|(l, c)| l * c).sum::<f64>()
        };
        let (mut a, mut lp) = (vec![0.0; batch * act], vec![0.0; batch]);
        sample(&head, &eps, batch, B, &mut a, &mut lp);
        let mut dh = vec![0.0; head.len()];
        sample_backward(&head, &eps, &a, &ca, &cl, batch, B, &mut dh);
        for k in 0..head.len() {
            let (mut hp, mut hm) = (head.clone(), head.clone());
            hp[k] += 1e-6;
            hm[k] -= 1e-6;
            let fd = (f(&hp) - f(&hm)) / 2e-6;
            assert!(
                (fd - dh[k]).abs() < 1e-6 * (1.0 + fd.abs()),
                "k {k}: fd {fd} vs {}",
                dh[k]
            );
        }
        assert_eq!(dh[batch * act], 0.0);
    }
}
