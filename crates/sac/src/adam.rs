//! The Adam optimizer (Kingma and Ba), in PyTorch's formulation.

use faer::traits::pulp::Arch;

use crate::Scalar;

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
pub struct Adam<T> {
    /// Hyper-parameters.
    pub config: AdamConfig,
    /// First moments.
    pub m: Vec<T>,
    /// Second moments.
    pub v: Vec<T>,
    /// Steps taken.
    pub t: u64,
}

impl<T: Scalar> Adam<T> {
    /// Zeroed state for `n` parameters.
    pub fn new(config: AdamConfig, n: usize) -> Self {
        Self {
            config,
            m: vec![T::of(0.0); n],
            v: vec![T::of(0.0); n],
            t: 0,
        }
    }

    fn coefficients(&mut self) -> [T; 6] {
        self.t += 1;
        let c = self.config;
        let t = self.t as f64;
        let bc1 = 1.0 - c.beta1.powf(t);
        let bc2 = 1.0 - c.beta2.powf(t);
        [
            T::of(c.beta1),
            T::of(1.0 - c.beta1),
            T::of(c.beta2),
            T::of(1.0 - c.beta2),
            T::of(c.learning_rate / bc1),
            T::of(1.0 / bc2.sqrt()),
        ]
    }

    /// One step: `params -= lr * m_hat / (sqrt(v_hat) + eps)`.
    ///
    /// # Panics
    /// If the lengths differ from the state's (internal invariant).
    pub fn step(&mut self, params: &mut [T], grad: &[T]) {
        let [b1, nb1, b2, nb2, step, inv_sqrt_bc2] = self.coefficients();
        let eps = T::of(self.config.epsilon);
        assert!(
            params.len() == self.m.len() && grad.len() == self.m.len(),
            "Adam length"
        );
        let (m, v) = (&mut self.m, &mut self.v);
        Arch::new().dispatch(
            #[inline(always)]
            || {
                for (((p, &g), m), v) in params.iter_mut().zip(grad).zip(m.iter_mut()).zip(v) {
                    *m = b1 * *m + nb1 * g;
                    *v = b2 * *v + nb2 * g * g;
                    *p -= step * *m / (v.sqrt() * inv_sqrt_bc2 + eps);
                }
            },
        );
    }

    /// [`Adam::step`] fused with the Polyak update of a target copy:
    /// `target <- (1 - tau) target + tau * params_new` (one pass over memory instead of two).
    ///
    /// # Panics
    /// If the lengths differ from the state's (internal invariant).
    pub fn step_with_polyak(&mut self, params: &mut [T], grad: &[T], target: &mut [T], tau: f64) {
        let [b1, nb1, b2, nb2, step, inv_sqrt_bc2] = self.coefficients();
        let eps = T::of(self.config.epsilon);
        let (tau, keep) = (T::of(tau), T::of(1.0 - tau));
        assert!(
            params.len() == self.m.len()
                && grad.len() == self.m.len()
                && target.len() == self.m.len(),
            "Adam length"
        );
        let (m, v) = (&mut self.m, &mut self.v);
        Arch::new().dispatch(
            #[inline(always)]
            || {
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
            },
        );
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
