//! Per-motor electrical estimates (voltage, current, power), the total power, and the limits in
//! the form a trajectory optimizer needs (values plus derivatives).
//!
//! The model is the paper's DC motor with negligible inductance (Section III-C-1), written on the
//! joint side of the gearbox (`tau = g_r tau_m`, `qdot = qdot_m / g_r`):
//!
//! * current `I = tau / (K_tau g_r)` (motor winding current),
//! * voltage `V = I R + K_v g_r qdot = alpha tau + beta qdot`,
//! * power `P = V I = R tau^2 / (K_tau g_r)^2 + K_v tau qdot / K_tau`
//!   (winding loss plus mechanical power).
//!
//! These are plain formulas: for inputs so large that the exact value exceeds `f64::MAX` they
//! return an infinity, like any f64 arithmetic. [`MotorModel::apply`] never does.

use crate::error::{Error, Result};
use crate::params::MotorModel;

/// Derivatives of one motor's power `P(tau, qdot)`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PowerGradient {
    /// dP/dtau = 2 R tau / (K_tau g_r)^2 + K_v qdot / K_tau (W / (N m)).
    pub d_torque_w_per_nm: f64,
    /// dP/dqdot = K_v tau / K_tau (W s / rad).
    pub d_speed_w_s_per_rad: f64,
}

/// The motor-dynamics constraint `|alpha tau + beta qdot| <= V_bat` as two linear inequalities
/// `g(tau, qdot) <= 0`; its coefficients are constant, so they are the gradient too.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VoltageConstraint {
    /// alpha (V / (N m)).
    pub alpha_v_per_nm: f64,
    /// beta (V s / rad).
    pub beta_v_s_per_rad: f64,
    /// V_bat (V).
    pub battery_voltage_v: f64,
}

impl VoltageConstraint {
    /// `[alpha tau + beta qdot - V_bat, -(alpha tau + beta qdot) - V_bat]` (V); feasible when
    /// both are `<= 0`.
    pub fn residuals_v(&self, torque_nm: f64, speed_rad_s: f64) -> [f64; 2] {
        let v = self.alpha_v_per_nm * torque_nm + self.beta_v_s_per_rad * speed_rad_s;
        [v - self.battery_voltage_v, -v - self.battery_voltage_v]
    }

    /// Gradient of [`VoltageConstraint::residuals_v`]: row k is `[d g_k / d tau, d g_k / d qdot]`.
    pub fn gradient(&self) -> [[f64; 2]; 2] {
        [
            [self.alpha_v_per_nm, self.beta_v_s_per_rad],
            [-self.alpha_v_per_nm, -self.beta_v_s_per_rad],
        ]
    }
}

impl MotorModel {
    /// Motor voltage `V = alpha tau + beta qdot` (V) for joint torque (N m) and speed (rad/s).
    pub fn voltage_v(&self, torque_nm: f64, speed_rad_s: f64) -> f64 {
        self.alpha * torque_nm + self.beta * speed_rad_s
    }

    /// Winding current `I = tau / (K_tau g_r)` (A) for a joint torque (N m).
    pub fn current_a(&self, torque_nm: f64) -> f64 {
        torque_nm / (self.params.torque_constant_nm_per_a * self.params.gear_ratio)
    }

    /// Electrical power `P = R tau^2 / (K_tau g_r)^2 + K_v tau qdot / K_tau` (W) drawn by one
    /// motor; negative when the motor regenerates (brakes a joint faster than it loses heat).
    pub fn power_w(&self, torque_nm: f64, speed_rad_s: f64) -> f64 {
        self.joule_coeff * torque_nm * torque_nm + self.mech_coeff * torque_nm * speed_rad_s
    }

    /// Derivatives of [`MotorModel::power_w`] w.r.t. torque and speed (for linearizing the
    /// battery-power constraint in an optimizer).
    pub fn power_gradient(&self, torque_nm: f64, speed_rad_s: f64) -> PowerGradient {
        PowerGradient {
            d_torque_w_per_nm: 2.0 * self.joule_coeff * torque_nm + self.mech_coeff * speed_rad_s,
            d_speed_w_s_per_rad: self.mech_coeff * torque_nm,
        }
    }

    /// Sum of [`MotorModel::power_w`] over all motors (W), summed in index order. Regenerating
    /// motors count negatively, as in the paper's sum.
    ///
    /// # Errors
    /// [`Error::LengthMismatch`] if the slices differ in length.
    pub fn total_power_w(&self, torque_nm: &[f64], speed_rad_s: &[f64]) -> Result<f64> {
        check_len("speed_rad_s", torque_nm.len(), speed_rad_s.len())?;
        Ok(self.total_power_unchecked(torque_nm, speed_rad_s))
    }

    /// Total power (W) and its gradient, written into `d_torque` (W / (N m)) and `d_speed`
    /// (W s / rad), one entry per motor.
    ///
    /// # Errors
    /// [`Error::LengthMismatch`] if any slice differs in length from `torque_nm`.
    pub fn total_power_gradient(
        &self,
        torque_nm: &[f64],
        speed_rad_s: &[f64],
        d_torque: &mut [f64],
        d_speed: &mut [f64],
    ) -> Result<f64> {
        let n = torque_nm.len();
        check_len("speed_rad_s", n, speed_rad_s.len())?;
        check_len("d_torque", n, d_torque.len())?;
        check_len("d_speed", n, d_speed.len())?;
        for i in 0..n {
            let g = self.power_gradient(torque_nm[i], speed_rad_s[i]);
            d_torque[i] = g.d_torque_w_per_nm;
            d_speed[i] = g.d_speed_w_s_per_rad;
        }
        Ok(self.total_power_unchecked(torque_nm, speed_rad_s))
    }

    /// Battery current `sum P_i / V_bat` (A) for the given torques and speeds.
    ///
    /// # Errors
    /// [`Error::LengthMismatch`] if the slices differ in length.
    pub fn battery_current_a(&self, torque_nm: &[f64], speed_rad_s: &[f64]) -> Result<f64> {
        Ok(self.total_power_w(torque_nm, speed_rad_s)? / self.params.battery_voltage_v)
    }

    /// The motor-dynamics constraint's coefficients.
    pub fn voltage_constraint(&self) -> VoltageConstraint {
        VoltageConstraint {
            alpha_v_per_nm: self.alpha,
            beta_v_s_per_rad: self.beta,
            battery_voltage_v: self.params.battery_voltage_v,
        }
    }

    /// Torque interval `[lower, upper]` (N m) that keeps `|V| <= V_bat` at joint speed
    /// `speed_rad_s`, ignoring the torque limit. The bounds are nudged by at most a few ulps so
    /// that `voltage_v(bound, speed)` itself is within `±V_bat` in f64 (when the speed is at or
    /// below the no-load speed). Above the no-load speed the interval does not contain zero.
    pub fn voltage_torque_bounds_nm(&self, speed_rad_s: f64) -> (f64, f64) {
        let v_bat = self.params.battery_voltage_v;
        let bq = self.beta * speed_rad_s;
        let mut hi = (v_bat - bq) / self.alpha;
        let mut lo = (-v_bat - bq) / self.alpha;
        if bq.abs() <= v_bat {
            // Exact arithmetic puts hi/lo on the boundary; rounding may put them an ulp outside.
            // Under this precondition 0 satisfies both, so the loops stop at or before 0.
            for _ in 0..MAX_NUDGES {
                if self.alpha * hi + bq <= v_bat {
                    break;
                }
                hi = hi.next_down();
            }
            for _ in 0..MAX_NUDGES {
                if self.alpha * lo + bq >= -v_bat {
                    break;
                }
                lo = lo.next_up();
            }
        }
        (lo, hi)
    }

    /// The torque-speed envelope at one joint speed: the torques (N m) satisfying both the
    /// voltage bound and the per-joint torque limit, or `None` when they cannot both hold (only
    /// well above the no-load speed, where `|beta qdot| > V_bat + alpha tau_max`).
    pub fn torque_envelope_nm(&self, speed_rad_s: f64) -> Option<(f64, f64)> {
        let (lo, hi) = self.voltage_torque_bounds_nm(speed_rad_s);
        let t = self.params.torque_limit_nm;
        let (lo, hi) = (lo.max(-t), hi.min(t));
        (lo <= hi).then_some((lo, hi))
    }

    pub(crate) fn total_power_unchecked(&self, torque_nm: &[f64], speed_rad_s: &[f64]) -> f64 {
        torque_nm
            .iter()
            .zip(speed_rad_s)
            .map(|(&t, &w)| self.power_w(t, w))
            .sum()
    }
}

/// Rounding puts a computed bound at most an ulp or two outside; 8 is ample.
const MAX_NUDGES: usize = 8;

pub(crate) fn check_len(what: &'static str, expected: usize, got: usize) -> Result<()> {
    if expected == got {
        Ok(())
    } else {
        Err(Error::LengthMismatch {
            what,
            expected,
            got,
        })
    }
}
