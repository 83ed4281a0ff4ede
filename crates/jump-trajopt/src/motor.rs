//! The motor constants the optimizer needs (voltage and battery-power constraints), per motor.
//!
//! Private fallback until the `motor-limits` crate lands: the numbers of A1-FACTS.md (gear ratio 9,
//! K_tau = K_v = 0.118 N m/A, R = 0.348 Ohm, V_bat = 21.5 V, P_bat = 1290 W).
//! TODO(integration): delegate to `motor_limits::MotorModel` and delete the formulas here.

/// Voltage and power model of one motor, in joint-side units.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct MotorConstants {
    resistance_ohm: f64,
    torque_constant_nm_per_a: f64,
    velocity_constant_v_s_per_rad: f64,
    gear_ratio: f64,
    pub(crate) battery_voltage_v: f64,
    pub(crate) battery_power_w: f64,
}

impl MotorConstants {
    /// The A1 motor (paper Table I, gear ratio 9).
    pub(crate) fn a1() -> Self {
        Self {
            resistance_ohm: 0.348,
            torque_constant_nm_per_a: 0.118,
            velocity_constant_v_s_per_rad: 0.118,
            gear_ratio: 9.0,
            battery_voltage_v: 21.5,
            battery_power_w: 1290.0,
        }
    }

    /// alpha = R / (K_tau g_r), V per joint-side N m.
    pub(crate) fn alpha_v_per_nm(&self) -> f64 {
        self.resistance_ohm / (self.torque_constant_nm_per_a * self.gear_ratio)
    }

    /// beta = K_v g_r, V s per rad of joint speed.
    pub(crate) fn beta_v_s_per_rad(&self) -> f64 {
        self.velocity_constant_v_s_per_rad * self.gear_ratio
    }

    /// Electrical power of one motor (winding loss + mechanical), W.
    pub(crate) fn power_w(&self, torque_nm: f64, speed_rad_s: f64) -> f64 {
        let current = torque_nm / (self.torque_constant_nm_per_a * self.gear_ratio);
        current * current * self.resistance_ohm
            + self.velocity_constant_v_s_per_rad / self.torque_constant_nm_per_a
                * torque_nm
                * speed_rad_s
    }

    /// Gradient of [`Self::power_w`]: (d/d torque, d/d speed).
    pub(crate) fn power_gradient(&self, torque_nm: f64, speed_rad_s: f64) -> [f64; 2] {
        let kt = self.torque_constant_nm_per_a * self.gear_ratio;
        let ratio = self.velocity_constant_v_s_per_rad / self.torque_constant_nm_per_a;
        [
            2.0 * torque_nm * self.resistance_ohm / (kt * kt) + ratio * speed_rad_s,
            ratio * torque_nm,
        ]
    }
}
