//! Motor and battery constants ([`MotorParams`]) and their validated form ([`MotorModel`]).

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};

/// Raw motor, gearbox and battery constants (a settings struct: every field has a default).
///
/// All quantities are per motor and, unless marked "motor side", on the **joint side** of the
/// gearbox. Defaults are the Unitree A1 with the paper's gear ratio 9 ([`MotorParams::a1`]);
/// the DRCL lab's code uses 8.5 ([`MotorParams::a1_lab_gear`]). The paper's gear ratio is the
/// default because it is the published figure (Table I and Section II-A) that Algorithm 1 is
/// stated with; 8.5 is kept for reproducing the lab code.
///
/// Validate with [`MotorModel::new`], which every computation goes through.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct MotorParams {
    /// Winding resistance R (Ohm).
    pub winding_resistance_ohm: f64,
    /// Torque constant K_tau, motor side (N m / A).
    pub torque_constant_nm_per_a: f64,
    /// Velocity (back-EMF) constant K_v, motor side (V s / rad).
    pub velocity_constant_v_s_per_rad: f64,
    /// Gear ratio g_r (motor speed / joint speed).
    pub gear_ratio: f64,
    /// Battery (supply) voltage V_bat (V).
    pub battery_voltage_v: f64,
    /// Battery power P_bat available to all motors together (W).
    pub battery_power_w: f64,
    /// Per-joint torque limit (N m, joint side), applied in every [`crate::LimitMode`].
    pub torque_limit_nm: f64,
}

impl MotorParams {
    /// Gear ratio of the paper (Table I): 9.
    pub const A1_GEAR_RATIO_PAPER: f64 = 9.0;
    /// Gear ratio in the DRCL lab's code: 8.5.
    pub const A1_GEAR_RATIO_LAB: f64 = 8.5;

    /// Unitree A1 with the paper's gear ratio 9: R = 0.348 Ohm, K_tau = K_v = 0.118,
    /// V_bat = 21.5 V, P_bat = 1290 W, torque limit 33.5 N m.
    pub fn a1() -> Self {
        Self {
            winding_resistance_ohm: 0.348,
            torque_constant_nm_per_a: 0.118,
            velocity_constant_v_s_per_rad: 0.118,
            gear_ratio: Self::A1_GEAR_RATIO_PAPER,
            battery_voltage_v: 21.5,
            battery_power_w: 1290.0,
            torque_limit_nm: 33.5,
        }
    }

    /// Unitree A1 with the lab code's gear ratio 8.5 (everything else as [`MotorParams::a1`]).
    pub fn a1_lab_gear() -> Self {
        Self {
            gear_ratio: Self::A1_GEAR_RATIO_LAB,
            ..Self::a1()
        }
    }

    /// Checks that every constant is finite and strictly positive.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] naming the first bad field.
    pub fn validate(&self) -> Result<()> {
        let fields = [
            ("winding_resistance_ohm", self.winding_resistance_ohm),
            ("torque_constant_nm_per_a", self.torque_constant_nm_per_a),
            (
                "velocity_constant_v_s_per_rad",
                self.velocity_constant_v_s_per_rad,
            ),
            ("gear_ratio", self.gear_ratio),
            ("battery_voltage_v", self.battery_voltage_v),
            ("battery_power_w", self.battery_power_w),
            ("torque_limit_nm", self.torque_limit_nm),
        ];
        for (name, value) in fields {
            if !(value.is_finite() && value > 0.0) {
                return Err(Error::InvalidParameter { name, value });
            }
        }
        Ok(())
    }
}

impl Default for MotorParams {
    fn default() -> Self {
        Self::a1()
    }
}

/// Validated motor constants with the derived coefficients precomputed.
///
/// Built once with [`MotorModel::new`]; the estimates ([`MotorModel::voltage_v`],
/// [`MotorModel::power_w`], ...) and Algorithm 1 ([`MotorModel::apply`]) are methods on it.
/// Every motor of a robot shares these constants (the A1 has 12 identical motors).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MotorModel {
    pub(crate) params: MotorParams,
    /// alpha = R / (K_tau g_r), V per joint N m.
    pub(crate) alpha: f64,
    /// beta = K_v g_r, V s / rad (joint side).
    pub(crate) beta: f64,
    /// R / (K_tau g_r)^2: winding loss per squared joint torque, W / (N m)^2.
    pub(crate) joule_coeff: f64,
    /// K_v / K_tau: mechanical power per (joint torque x joint speed), dimensionless.
    pub(crate) mech_coeff: f64,
}

impl MotorModel {
    /// Validates `params` and precomputes alpha, beta and the power coefficients.
    ///
    /// # Errors
    /// [`Error::InvalidParameter`] if a constant is not finite and positive.
    pub fn new(params: MotorParams) -> Result<Self> {
        params.validate()?;
        let kt_g = params.torque_constant_nm_per_a * params.gear_ratio;
        Ok(Self {
            params,
            alpha: params.winding_resistance_ohm / kt_g,
            beta: params.velocity_constant_v_s_per_rad * params.gear_ratio,
            joule_coeff: params.winding_resistance_ohm / (kt_g * kt_g),
            mech_coeff: params.velocity_constant_v_s_per_rad / params.torque_constant_nm_per_a,
        })
    }

    /// The constants this model was built from.
    pub fn params(&self) -> &MotorParams {
        &self.params
    }

    /// alpha = R / (K_tau g_r): voltage per joint torque (V / (N m)).
    pub fn alpha_v_per_nm(&self) -> f64 {
        self.alpha
    }

    /// beta = K_v g_r: back-EMF voltage per joint speed (V s / rad).
    pub fn beta_v_s_per_rad(&self) -> f64 {
        self.beta
    }

    /// Battery voltage V_bat (V).
    pub fn battery_voltage_v(&self) -> f64 {
        self.params.battery_voltage_v
    }

    /// Battery power P_bat (W).
    pub fn battery_power_w(&self) -> f64 {
        self.params.battery_power_w
    }

    /// Per-joint torque limit (N m).
    pub fn torque_limit_nm(&self) -> f64 {
        self.params.torque_limit_nm
    }

    /// No-load joint speed V_bat / beta (rad/s): the speed where the back-EMF alone reaches the
    /// battery voltage, the precondition `|beta qdot| <= V_bat` of the paper's proof.
    pub fn no_load_speed_rad_s(&self) -> f64 {
        self.params.battery_voltage_v / self.beta
    }
}
