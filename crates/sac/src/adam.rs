//! The Adam optimizer (Kingma and Ba), in PyTorch's formulation.

use faer::traits::pulp::Arch;

use crate::{Buffer, Scalar};

/// Adam hyper-parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct AdamConfig {
    /// Learning rate.
    pub learning_rate: f64,
    /// First-moment decay.
    pub beta1: f64,
    /// Second-moment decay.
    pub beta2: f64,
    /// Denominator guard.
    pub epsilon: f64,
}

impl AdamConfig {
    /// PyTorch's defaults (betas 0.9, 0.999; eps 1e-8) with the given learning rate.
    pub fn with_learning_rate(learning_rate: f64) -> Self {
        Self {
            learning_rate,
            beta1: 0.9,
            beta2: 0.999,
            epsilon: 1e-8,
        }
    }
}

/// Adam state for one flat parameter vector.
#[derive(Clone, Debug, PartialEq)]
pub struct Adam<T: Scalar> {
    /// Hyper-parameters.
    pub config: AdamConfig,
    /// First moments.
    pub m: Buffer<T>,
    /// Second moments.
    pub v: Buffer<T>,
    /// Steps taken.
    pub t: u64,
}

impl<T: Scalar> Adam<T> {
    /// Zeroed state for `n` parameters.
    pub fn new(config: AdamConfig, n: usize) -> Self {
        Self {
            config,
            m: Buffer::zeroed(n),
            v: Buffer::zeroed(n),
            t: 0,
        }
    }

    /// Starts one optimizer step (increments the step count) and returns the coefficients that
    /// [`Adam::apply`] uses for every part of the parameter vector in this step.
    pub(crate) fn begin_step(&mut self) -> AdamStep<T> {
        self.t += 1;
        let c = self.config;
        let t = self.t as f64;
        let bc1 = 1.0 - c.beta1.powf(t);
        let bc2 = 1.0 - c.beta2.powf(t);
        AdamStep {
            b1: T::of(c.beta1),
            nb1: T::of(1.0 - c.beta1),
            b2: T::of(c.beta2),
            nb2: T::of(1.0 - c.beta2),
            step: T::of(c.learning_rate / bc1),
            inv_sqrt_bc2: T::of(1.0 / bc2.sqrt()),
            eps: T::of(c.epsilon),
        }
    }

    /// Applies the step `k` (from [`Adam::begin_step`]) to the parameters
    /// `offset..offset + params.len()` of the vector, fused with the Polyak update
    /// `target <- (1 - tau) target + tau * params_new` of the same range when `target` is given
    /// (one pass over memory). Splitting a step into ranges gives exactly the result of one
    /// call on the whole vector.
    ///
    /// # Panics
    /// If the lengths differ or the range leaves the state (internal invariant).
    pub(crate) fn apply(
        &mut self,
        k: &AdamStep<T>,
        offset: usize,
        params: &mut [T],
        grad: &[T],
        target: Option<(&mut [T], f64)>,
    ) {
        let n = params.len();
        assert!(grad.len() == n && offset + n <= self.m.len(), "Adam length");
        let m = &mut self.m[offset..offset + n];
        let v = &mut self.v[offset..offset + n];
        let AdamStep {
            b1,
            nb1,
            b2,
            nb2,
            step,
            inv_sqrt_bc2,
            eps,
        } = *k;
        let coefficients = [b1, nb1, b2, nb2, step, inv_sqrt_bc2, eps];
        let target = target.map(|(t, tau)| {
            assert_eq!(t.len(), n, "Polyak target length");
            (t, T::of(tau))
        });
        Arch::new().dispatch(
            #[inline(always)]
            || adam_exact(&coefficients, params, grad, m, v, target),
        );
    }

    /// One step: `params -= lr * m_hat / (sqrt(v_hat) + eps)`.
    ///
    /// # Panics
    /// If the lengths differ from the state's (internal invariant).
    pub fn step(&mut self, params: &mut [T], grad: &[T]) {
        assert_eq!(params.len(), self.m.len(), "Adam length");
        let k = self.begin_step();
        self.apply(&k, 0, params, grad, None);
    }

    /// [`Adam::step`] fused with the Polyak update of a target copy:
    /// `target <- (1 - tau) target + tau * params_new` (one pass over memory instead of two).
    ///
    /// # Panics
    /// If the lengths differ from the state's (internal invariant).
    pub fn step_with_polyak(&mut self, params: &mut [T], grad: &[T], target: &mut [T], tau: f64) {
        assert_eq!(params.len(), self.m.len(), "Adam length");
        let k = self.begin_step();
        self.apply(&k, 0, params, grad, Some((target, tau)));
    }
}

/// The coefficients of one Adam step (bias corrections folded in), shared by all the ranges of
/// the parameter vector that the step is applied to.
#[derive(Clone, Copy, Debug)]
pub(crate) struct AdamStep<T> {
    b1: T,
    nb1: T,
    b2: T,
    nb2: T,
    step: T,
    inv_sqrt_bc2: T,
    eps: T,
}

/// The element-wise Adam update with
/// `k = [beta1, 1 - beta1, beta2, 1 - beta2, lr / (1 - beta1^t), 1 / sqrt(1 - beta2^t), eps]`:
/// `m <- b1 m + (1 - b1) g`, `v <- b2 v + (1 - b2) g^2`,
/// `p <- p - step m / (sqrt(v) / sqrt(bc2) + eps)` and, with `target = Some((t, tau))`,
/// `t <- (1 - tau) t + tau p`. Each element's result depends only on that element.
#[inline(always)]
fn adam_exact<T: Scalar>(
    k: &[T; 7],
    params: &mut [T],
    grad: &[T],
    m: &mut [T],
    v: &mut [T],
    target: Option<(&mut [T], T)>,
) {
    let [b1, nb1, b2, nb2, step, inv_sqrt_bc2, eps] = *k;
    match target {
        None => {
            for (((p, &g), m), v) in params.iter_mut().zip(grad).zip(m.iter_mut()).zip(v) {
                *m = b1 * *m + nb1 * g;
                *v = b2 * *v + nb2 * g * g;
                *p -= step * *m / (v.sqrt() * inv_sqrt_bc2 + eps);
            }
        }
        Some((target, tau)) => {
            let keep = T::of(1.0) - tau;
            for ((((p, &g), m), v), tg) in params
                .iter_mut()
                .zip(grad)
                .zip(m.iter_mut())
                .zip(v)
                .zip(target.iter_mut())
            {
                *m = b1 * *m + nb1 * g;
                *v = b2 * *v + nb2 * g * g;
                *p -= step * *m / (v.sqrt() * inv_sqrt_bc2 + eps);
                *tg = keep * *tg + tau * *p;
            }
        }
    }
}

/// Polyak (soft) target update `target <- (1 - tau) target + tau * source`.
pub fn polyak<T: Scalar>(target: &mut [T], source: &[T], tau: f64) {
    let (tau, keep) = (T::of(tau), T::of(1.0 - tau));
    for (t, &s) in target.iter_mut().zip(source) {
        *t = keep * *t + tau * s;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn first_step_moves_by_learning_rate() {
        // With bias correction the first Adam step is lr * sign(g) (up to eps).
        let mut adam = Adam::<f64>::new(AdamConfig::with_learning_rate(0.1), 3);
        let mut p = vec![1.0, 2.0, 3.0];
        adam.step(&mut p, &[0.5, -2.0, 1e-3]);
        assert!((p[0] - 0.9).abs() < 1e-6 && (p[1] - 2.1).abs() < 1e-6);
        assert!((p[2] - (3.0 - 0.1 * 1e-3 / (1e-3 + 1e-8))).abs() < 1e-9);
    }

    #[test]
    fn minimises_a_quadratic() {
        let mut adam = Adam::<f64>::new(AdamConfig::with_learning_rate(0.05), 2);
        let mut p = vec![3.0, -2.0];
        for _ in 0..2000 {
            let g = [2.0 * (p[0] - 1.0), 4.0 * (p[1] + 0.5)];
            adam.step(&mut p, &g);
        }
        assert!(
            (p[0] - 1.0).abs() < 1e-3 && (p[1] + 0.5).abs() < 1e-3,
            "{p:?}"
        );
    }

    #[test]
    fn a_step_applied_in_ranges_equals_one_call() {
        let cfg = AdamConfig::with_learning_rate(0.01);
        let n = 37;
        let grad: Vec<f32> = (0..n).map(|i| ((i * 7 % 11) as f32 - 5.0) * 0.1).collect();
        let mut whole = Adam::<f32>::new(cfg, n);
        let mut parts = whole.clone();
        let (mut pw, mut pp) = (vec![0.5f32; n], vec![0.5f32; n]);
        let (mut tw, mut tp) = (vec![-0.25f32; n], vec![-0.25f32; n]);
        for _ in 0..3 {
            whole.step_with_polyak(&mut pw, &grad, &mut tw, 0.1);
            let k = parts.begin_step();
            for (a, b) in [(0, 5), (5, 21), (21, n)] {
                parts.apply(
                    &k,
                    a,
                    &mut pp[a..b],
                    &grad[a..b],
                    Some((&mut tp[a..b], 0.1)),
                );
            }
        }
        assert_eq!(pw, pp);
        assert_eq!(tw, tp);
        assert_eq!(whole, parts);
        assert!(pw.iter().zip(&grad).all(|(p, g)| *g == 0.0 || *p != 0.5));
    }

    #[test]
    fn soft_update_and_fused_step() {
        let mut target = vec![1.0_f64, -1.0];
        polyak(&mut target, &[3.0, 1.0], 0.005);
        assert!((target[0] - (0.995 + 0.015)).abs() < 1e-15);
        assert!((target[1] - (-0.995 + 0.005)).abs() < 1e-15);
        // tau = 1 copies, tau = 0 keeps.
        let mut t1 = vec![5.0_f64];
        polyak(&mut t1, &[7.0], 1.0);
        assert_eq!(t1, [7.0]);
        polyak(&mut t1, &[9.0], 0.0);
        assert_eq!(t1, [7.0]);
        // The fused step equals a step followed by polyak.
        let cfg = AdamConfig::with_learning_rate(0.01);
        let (mut a, mut b) = (Adam::<f64>::new(cfg, 2), Adam::<f64>::new(cfg, 2));
        let (mut pa, mut pb) = (vec![0.3, -0.7], vec![0.3, -0.7]);
        let (mut ta, mut tb) = (vec![0.1, 0.2], vec![0.1, 0.2]);
        a.step_with_polyak(&mut pa, &[0.4, -0.1], &mut ta, 0.005);
        b.step(&mut pb, &[0.4, -0.1]);
        polyak(&mut tb, &pb, 0.005);
        assert_eq!(pa, pb);
        assert!(ta.iter().zip(&tb).all(|(x, y)| (x - y).abs() < 1e-16));
    }
}
