//! Pendulum-v1 (Gymnasium), written from its published definition, as a test environment with
//! known dynamics.
//!
//! State `(theta, theta_dot)`, `theta = 0` upright. Torque `u = 2 a` (max 2 N m) for the
//! normalized action `a` in `[-1, 1]`. With `g = 10`, `m = l = 1`, `dt = 0.05 s`:
//! `theta_dot' = clip(theta_dot + (3 g / (2 l) sin(theta) + 3 u / (m l^2)) dt, -8, 8)`,
//! `theta' = theta + theta_dot' dt`. Reward
//! `-(wrap(theta)^2 + 0.1 theta_dot^2 + 0.001 u^2)` (computed before the update), observation
//! `(cos theta, sin theta, theta_dot)`, initial `theta ~ U(-pi, pi)`, `theta_dot ~ U(-1, 1)`,
//! truncated after 200 steps, never terminated.

use crate::{Env, Rng, Step};

/// Pendulum-v1 with its 200-step time limit.
#[derive(Clone, Debug, Default)]
pub struct Pendulum {
    theta_rad: f64,
    omega_rad_s: f64,
    steps: usize,
}

/// Episode length of Pendulum-v1.
pub const PENDULUM_MAX_STEPS: usize = 200;

impl Pendulum {
    /// Maximum torque (N m) that action `1` maps to.
    pub const MAX_TORQUE_NM: f64 = 2.0;
    /// Angular-velocity limit (rad/s).
    pub const MAX_SPEED_RAD_S: f64 = 8.0;
    /// Time step (s).
    pub const DT_S: f64 = 0.05;
    /// Gravity (m/s^2).
    pub const G_M_S2: f64 = 10.0;

    /// A pendulum at rest upright (call [`Env::reset`] before stepping).
    pub fn new() -> Self {
        Self::default()
    }

    fn obs(&self) -> Vec<f64> {
        vec![self.theta_rad.cos(), self.theta_rad.sin(), self.omega_rad_s]
    }

    /// Sets the state directly (for tests).
    pub fn set_state(&mut self, theta_rad: f64, omega_rad_s: f64) {
        self.theta_rad = theta_rad;
        self.omega_rad_s = omega_rad_s;
        self.steps = 0;
    }
}

fn angle_normalize(x: f64) -> f64 {
    use std::f64::consts::PI;
    (x + PI).rem_euclid(2.0 * PI) - PI
}

impl Env for Pendulum {
    fn id(&self) -> String {
        "pendulum".into()
    }

    type Error = std::convert::Infallible;

    fn observation_dim(&self) -> usize {
        3
    }

    fn action_dim(&self) -> usize {
        1
    }

    fn reset(&mut self, seed: u64) -> Result<Vec<f64>, Self::Error> {
        let mut rng = Rng::new(seed);
        self.theta_rad = rng.uniform_in(-std::f64::consts::PI, std::f64::consts::PI);
        self.omega_rad_s = rng.uniform_in(-1.0, 1.0);
        self.steps = 0;
        Ok(self.obs())
    }

    fn step(&mut self, action: &[f64]) -> Result<Step, Self::Error> {
        let (g, m, l, dt) = (Self::G_M_S2, 1.0, 1.0, Self::DT_S);
        let u = (action.first().copied().unwrap_or(0.0) * Self::MAX_TORQUE_NM)
            .clamp(-Self::MAX_TORQUE_NM, Self::MAX_TORQUE_NM);
        let th = self.theta_rad;
        let thdot = self.omega_rad_s;
        let cost = angle_normalize(th).powi(2) + 0.1 * thdot * thdot + 0.001 * u * u;
        let new_thdot = (thdot + (3.0 * g / (2.0 * l) * th.sin() + 3.0 / (m * l * l) * u) * dt)
            .clamp(-Self::MAX_SPEED_RAD_S, Self::MAX_SPEED_RAD_S);
        self.theta_rad = th + new_thdot * dt;
        self.omega_rad_s = new_thdot;
        self.steps += 1;
        Ok(Step {
            obs: self.obs(),
            reward: -cost,
            terminated: false,
            truncated: self.steps >= PENDULUM_MAX_STEPS,
            failed: false,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_step_by_hand() {
        let mut p = Pendulum::new();
        p.set_state(0.5, -1.0);
        let s = p.step(&[0.25]).unwrap();
        // u = 0.5; thdot' = -1 + (15 sin 0.5 + 1.5) 0.05
        let thdot = -1.0 + (15.0 * 0.5_f64.sin() + 1.5) * 0.05;
        let th = 0.5 + thdot * 0.05;
        assert!((s.obs[2] - thdot).abs() < 1e-15);
        assert!((s.obs[0] - th.cos()).abs() < 1e-15 && (s.obs[1] - th.sin()).abs() < 1e-15);
        assert!((s.reward + (0.25 + 0.1 + 0.001 * 0.25)).abs() < 1e-15);
        assert!(!s.terminated && !s.truncated);
    }

    #[test]
    fn wraps_angle_clips_speed_and_truncates() {
        let mut p = Pendulum::new();
        p.set_state(3.0 * std::f64::consts::PI, 7.9);
        let s = p.step(&[1.0]).unwrap();
        // wrapped angle is pi (or -pi): cost pi^2 + 0.1 * 7.9^2 + 0.004
        let expected = std::f64::consts::PI.powi(2) + 0.1 * 7.9 * 7.9 + 0.004;
        assert!((s.reward + expected).abs() < 1e-9);
        assert_eq!(s.obs[2], 8.0);
        let mut last = s;
        for _ in 1..PENDULUM_MAX_STEPS {
            assert!(!last.truncated);
            last = p.step(&[0.0]).unwrap();
        }
        assert!(last.truncated && !last.terminated);
    }

    #[test]
    fn reset_is_seeded() {
        let mut p = Pendulum::new();
        let a = p.reset(4).unwrap();
        let b = p.reset(4).unwrap();
        let c = p.reset(5).unwrap();
        assert_eq!(a, b);
        assert_ne!(a, c);
        assert!(a[2].abs() <= 1.0);
    }
}
