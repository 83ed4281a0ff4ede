//! The motor constants the optimizer needs, delegated to `motor-limits` (no formula here).

use motor_limits::{MotorModel, MotorParams};

use crate::error::{Error, Result};

/// Voltage and power model of one motor, in joint-side units.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct MotorConstants {
    model: MotorModel,
}

impl MotorConstants {
    pub(crate) fn new(params: &MotorParams) -> Result<Self> {
        MotorModel::new(*params)
            .map(|model| Self { model })
            .map_err(|source| Error::Motor { source })
    }

    /// alpha = R / (K_tau g_r), V per joint-side N m.
    pub(crate) fn alpha_v_per_nm(&self) -> f64 {
        self.model.alpha_v_per_nm()
    }

    /// beta = K_v g_r, V s per rad of joint speed.
    pub(crate) fn beta_v_s_per_rad(&self) -> f64 {
        self.model.beta_v_s_per_rad()
    }

    pub(crate) fn battery_voltage_v(&self) -> f64 {
        self.model.battery_voltage_v()
    }

    pub(crate) fn battery_power_w(&self) -> f64 {
        self.model.battery_power_w()
    }

    /// Electrical power of one motor (winding loss + mechanical), W.
    pub(crate) fn power_w(&self, torque_nm: f64, speed_rad_s: f64) -> f64 {
        self.model.power_w(torque_nm, speed_rad_s)
    }

    /// Gradient of [`Self::power_w`]: (d/d torque, d/d speed).
    pub(crate) fn power_gradient(&self, torque_nm: f64, speed_rad_s: f64) -> [f64; 2] {
        let g = self.model.power_gradient(torque_nm, speed_rad_s);
        [g.d_torque_w_per_nm, g.d_speed_w_s_per_rad]
    }
}
