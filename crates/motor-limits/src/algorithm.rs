//! Algorithm 1 of the paper: (i) motor-dynamics (voltage) constraint per motor, then (ii) one
//! battery-power scale `eta` for all motors, plus the per-joint torque limit.
//!
//! # Order of the stages
//!
//! [`LimitMode::Saturate`]: clip each torque to `±tau_max`. That is all.
//!
//! [`LimitMode::Voltage`]: (i) the paper's MDC block: if `V_i = alpha tau_i + beta qdot_i` exceeds
//! `V_bat`, set `tau_i = (V_bat - beta qdot_i) / alpha` (and symmetrically below `-V_bat`); then
//! clip to `±tau_max`.
//!
//! [`LimitMode::VoltageAndPower`]: as `Voltage`, then (ii) if the total power
//! `P^d = sum P_i` exceeds `P_bat`, scale every torque by the positive root `eta` of
//! `A eta^2 + B eta = P_bat`, `A = sum R tau_i^2 / (K_tau g_r)^2`,
//! `B = sum K_v tau_i qdot_i / K_tau`.
//!
//! The torque limit is applied in every mode because the hardware has it too. It comes **after**
//! the voltage stage and **before** the power stage. Whenever the voltage interval and
//! `[-tau_max, tau_max]` overlap (always at or below the no-load speed), "voltage then clip" is
//! the projection onto their intersection, the same as "clip then voltage". Only when they do
//! not overlap (a joint driven more than `(V_bat + alpha tau_max) / beta`, 30.6 rad/s on the A1,
//! faster than it can run) the order matters, and the torque limit wins: the output never
//! exceeds `tau_max`, as on the hardware, and the motor is reported in
//! [`LimitReport::over_speed`]. The power stage comes last because it only shrinks torques, so
//! it keeps the torque limit (and, under the paper's precondition, the voltage bound).
//!
//! # The paper's misprint
//!
//! The paper's equation for `f(eta)` writes the second sum as `tau qdot / (K_tau K_v)`. The power
//! formula just above it, `P_i = V_i I_i`, and the units (back-EMF `K_v g_r qdot` times current
//! `tau / (K_tau g_r)`) give `K_v tau qdot / K_tau`, which is what `B` uses here. With the A1's
//! `K_tau = K_v = 0.118` the misprinted form would overstate the mechanical power 72-fold.
//!
//! # Edge cases
//!
//! * All torques zero: `A = B = 0`, `P^d = 0 <= P_bat`, nothing is scaled, `eta = 1`.
//! * The power stage only runs when `A + B > P_bat > 0`. Then `f(0) = 0 < P_bat < f(1)`, and since
//!   `A >= 0` the product of the roots `-P_bat / A` is negative: exactly one root is positive and
//!   it lies in `(0, 1)`. The radicand `B^2 + 4 A P_bat` is never negative (guarded anyway).
//!   `eta` is computed as `2 P / (sqrt(B^2 + 4 A P) + B)` when `B > 0` (no cancellation, and
//!   correct for `A = 0`, e.g. when the squares underflow) and as the paper's
//!   `(sqrt(B^2 + 4 A P) - B) / (2 A)` when `B <= 0` (then `A > P > 0`). It is finally clamped to
//!   `(0, 1]`.
//! * Regenerating motors (`tau_i qdot_i < 0`) have negative `P_i` and count negatively in the sum,
//!   as in the paper; `B < 0` is handled by the second formula.
//! * Joint speeds above the no-load speed (`|beta qdot_i| > V_bat`): the paper's proof needs
//!   `|beta qdot_i| <= V_bat`. Above it the voltage interval excludes zero (the motor must brake).
//!   The voltage stage still moves the torque onto the nearest voltage bound, clipped to
//!   `±tau_max`; the power stage still guarantees `sum P_i <= P_bat`; but scaling that braking
//!   torque towards zero may push `|V_i|` above `V_bat` again: the voltage bound is then **not**
//!   guaranteed, the torque's sign may flip relative to the input, and the motor is listed in
//!   [`LimitReport::over_speed`] so a caller can see it.
//! * Rounding: under the precondition the voltage bound is enforced in f64 (the bounds are
//!   nudged by an ulp when rounding would put `alpha tau + beta qdot` a hair above `V_bat`, also
//!   after the power scale), so `|voltage_v(tau, qdot)| <= V_bat` holds exactly as computed.
//!   The total power after scaling equals `P_bat` to rounding (the tests check 1e-12 relative).
//! * Huge but finite speeds (beyond ~1e150 rad/s, where `B` could overflow): the power scale is
//!   solved on speeds divided by their largest magnitude, so torques and `eta` stay finite;
//!   report powers that overflow are saturated to `±f64::MAX`.
//! * NaN or infinite inputs: [`Error::NonFinite`] and the torques are left untouched.

use std::fmt;
use std::str::FromStr;

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::estimate::check_len;
use crate::mask::{MAX_MOTORS, MotorMask};
use crate::params::MotorModel;

/// Which limits [`MotorModel::apply`] enforces (kebab-case in configs).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum LimitMode {
    /// `saturate`: clip each torque to the per-joint limit (the paper's "no constraints" case).
    Saturate,
    /// `voltage`: motor-dynamics constraint (Algorithm 1 stage i), then the torque clip.
    Voltage,
    /// `voltage-and-power`: stage i, the torque clip, then the battery-power scale (stage ii).
    #[default]
    VoltageAndPower,
}

impl LimitMode {
    /// Every mode, in the order of the variants.
    pub const ALL: [LimitMode; 3] = [Self::Saturate, Self::Voltage, Self::VoltageAndPower];

    /// The name used in configs and on the command line (`saturate`, `voltage`,
    /// `voltage-and-power`): its serde name, its [`fmt::Display`] and what
    /// [`str::parse`] takes.
    pub fn name(self) -> &'static str {
        match self {
            Self::Saturate => "saturate",
            Self::Voltage => "voltage",
            Self::VoltageAndPower => "voltage-and-power",
        }
    }
}

impl fmt::Display for LimitMode {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for LimitMode {
    type Err = Error;

    /// Parses a name of [`LimitMode::name`].
    ///
    /// # Errors
    /// [`Error::UnknownLimitMode`] listing the valid names.
    fn from_str(s: &str) -> Result<Self> {
        Self::ALL
            .into_iter()
            .find(|m| m.name() == s)
            .ok_or_else(|| Error::UnknownLimitMode {
                name: s.to_owned(),
                known: Self::ALL.map(Self::name).join(", "),
            })
    }
}

/// What [`MotorModel::apply`] did, for logging and plots.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct LimitReport {
    /// The mode that was applied.
    pub mode: LimitMode,
    /// Number of motors.
    pub motors: usize,
    /// Motors whose requested voltage was outside `±V_bat` (stage i changed them).
    pub voltage_limited: MotorMask,
    /// Motors clipped to `±tau_max` (after stage i in the voltage modes).
    pub torque_saturated: MotorMask,
    /// Motors above the no-load speed (`|beta qdot| > V_bat`), where the voltage bound is not
    /// guaranteed (see the module docs). Reported in every mode.
    pub over_speed: MotorMask,
    /// Whether stage ii scaled the torques.
    pub power_limited: bool,
    /// The power scale: in `(0, 1)` when `power_limited`, else exactly 1.
    pub eta: f64,
    /// Total power of the torques as requested (W): the "no motor model" demand.
    pub power_requested_w: f64,
    /// Total power after stage i and the torque clip, `P^d` of Algorithm 1 (W).
    pub power_before_scaling_w: f64,
    /// Total power of the output torques (W).
    pub power_after_w: f64,
    /// Largest `|V_i|` of the requested torques (V).
    pub max_voltage_requested_v: f64,
    /// Largest `|V_i|` of the output torques (V).
    pub max_voltage_after_v: f64,
}

impl MotorModel {
    /// Applies the limits of `mode` to `torque_nm` in place (one entry per motor, N m, joint
    /// side) at joint speeds `speed_rad_s` (rad/s). Allocation-free; any number of motors up to
    /// [`MAX_MOTORS`]. See the [module docs](crate::algorithm) for the order of the stages and
    /// the edge cases.
    ///
    /// # Errors
    /// [`Error::LengthMismatch`], [`Error::TooManyMotors`], or [`Error::NonFinite`] for a NaN or
    /// infinite input; on error `torque_nm` is unchanged.
    pub fn apply(
        &self,
        mode: LimitMode,
        torque_nm: &mut [f64],
        speed_rad_s: &[f64],
    ) -> Result<LimitReport> {
        let n = torque_nm.len();
        check_len("speed_rad_s", n, speed_rad_s.len())?;
        if n > MAX_MOTORS {
            return Err(Error::TooManyMotors {
                got: n,
                max: MAX_MOTORS,
            });
        }
        check_finite("torque_nm", torque_nm)?;
        check_finite("speed_rad_s", speed_rad_s)?;

        let v_bat = self.params.battery_voltage_v;
        let t_max = self.params.torque_limit_nm;
        let mut report = LimitReport {
            mode,
            motors: n,
            voltage_limited: MotorMask::EMPTY,
            torque_saturated: MotorMask::EMPTY,
            over_speed: MotorMask::EMPTY,
            power_limited: false,
            eta: 1.0,
            power_requested_w: saturate(self.total_power_unchecked(torque_nm, speed_rad_s)),
            power_before_scaling_w: 0.0,
            power_after_w: 0.0,
            max_voltage_requested_v: self.max_abs_voltage(torque_nm, speed_rad_s),
            max_voltage_after_v: 0.0,
        };

        let voltage_stage = matches!(mode, LimitMode::Voltage | LimitMode::VoltageAndPower);
        for (i, (t, &w)) in torque_nm.iter_mut().zip(speed_rad_s).enumerate() {
            if (self.beta * w).abs() > v_bat {
                report.over_speed.insert(i);
            }
            // Stage (i): the motor-dynamics constraint, literally as Algorithm 1 tests it.
            if voltage_stage {
                let v = self.voltage_v(*t, w);
                if v > v_bat {
                    *t = self.voltage_torque_bounds_nm(w).1;
                    report.voltage_limited.insert(i);
                } else if v < -v_bat {
                    *t = self.voltage_torque_bounds_nm(w).0;
                    report.voltage_limited.insert(i);
                }
            }
            // The per-joint torque limit (every mode). `clamp` also turns a bound that
            // overflowed to ±inf (absurd speeds) back into ±t_max.
            if t.abs() > t_max {
                *t = t.clamp(-t_max, t_max);
                report.torque_saturated.insert(i);
            }
        }

        let p_d = self.total_power_unchecked(torque_nm, speed_rad_s);
        report.power_before_scaling_w = saturate(p_d);
        if mode == LimitMode::VoltageAndPower
            && let Some(eta) = self.power_scale(p_d, torque_nm, speed_rad_s)
        {
            report.power_limited = true;
            report.eta = eta;
            for (i, (t, &w)) in torque_nm.iter_mut().zip(speed_rad_s).enumerate() {
                *t *= eta;
                if !report.over_speed.contains(i) {
                    // Exact arithmetic keeps eta * tau inside the voltage interval (the
                    // paper's proof); undo the last ulp of rounding if it did not.
                    let v = self.voltage_v(*t, w);
                    if v > v_bat {
                        *t = self.voltage_torque_bounds_nm(w).1;
                    } else if v < -v_bat {
                        *t = self.voltage_torque_bounds_nm(w).0;
                    }
                }
            }
        }
        report.power_after_w = saturate(self.total_power_unchecked(torque_nm, speed_rad_s));
        report.max_voltage_after_v = self.max_abs_voltage(torque_nm, speed_rad_s);
        Ok(report)
    }

    /// Like [`MotorModel::apply`] for a fixed number of motors (12 for the A1), returning the
    /// limited torques instead of overwriting them.
    ///
    /// # Errors
    /// As [`MotorModel::apply`].
    pub fn limited<const N: usize>(
        &self,
        mode: LimitMode,
        torque_nm: &[f64; N],
        speed_rad_s: &[f64; N],
    ) -> Result<([f64; N], LimitReport)> {
        let mut out = *torque_nm;
        let report = self.apply(mode, &mut out, speed_rad_s)?;
        Ok((out, report))
    }

    /// Stage ii's scale: `None` when `p_d <= P_bat` (nothing to do), else `eta` in `(0, 1]`.
    fn power_scale(&self, p_d: f64, torque_nm: &[f64], speed_rad_s: &[f64]) -> Option<f64> {
        let p_bat = self.params.battery_power_w;
        let (mut a, mut b) = self.power_sums(torque_nm, speed_rad_s, 1.0);
        let mut c = p_bat;
        if !(p_d.is_finite() && a.is_finite() && b.is_finite() && b.abs() < 1e150) {
            // Absurd speeds: solve (A s) eta^2 + (B s) eta = P s with s = 1 / max |qdot|.
            let w_max = speed_rad_s.iter().fold(0.0_f64, |m, w| m.max(w.abs()));
            let s = 1.0 / w_max.max(1.0);
            (a, b) = self.power_sums(torque_nm, speed_rad_s, s);
            a *= s;
            c *= s;
            if a + b <= c {
                return None;
            }
        } else if p_d <= p_bat {
            return None;
        }
        let radicand = (b * b + 4.0 * a * c).max(0.0);
        let eta = if b > 0.0 {
            2.0 * c / (radicand.sqrt() + b)
        } else {
            (radicand.sqrt() - b) / (2.0 * a)
        };
        // eta is in (0, 1) in exact arithmetic; keep it there (and finite) after rounding.
        Some(if eta.is_finite() && eta > 0.0 {
            eta.min(1.0)
        } else {
            f64::MIN_POSITIVE
        })
    }

    /// `(A, B)` of the power equation, with speeds multiplied by `speed_scale`.
    fn power_sums(&self, torque_nm: &[f64], speed_rad_s: &[f64], speed_scale: f64) -> (f64, f64) {
        let mut a = 0.0;
        let mut b = 0.0;
        for (&t, &w) in torque_nm.iter().zip(speed_rad_s) {
            a += self.joule_coeff * t * t;
            b += self.mech_coeff * t * (w * speed_scale);
        }
        (a, b)
    }

    fn max_abs_voltage(&self, torque_nm: &[f64], speed_rad_s: &[f64]) -> f64 {
        let m = torque_nm
            .iter()
            .zip(speed_rad_s)
            .fold(0.0_f64, |m, (&t, &w)| m.max(self.voltage_v(t, w).abs()));
        saturate(m)
    }
}

fn check_finite(what: &'static str, values: &[f64]) -> Result<()> {
    match values.iter().position(|v| !v.is_finite()) {
        None => Ok(()),
        Some(index) => Err(Error::NonFinite {
            what,
            index,
            value: values[index],
        }),
    }
}

/// Report values that overflowed become ±f64::MAX (NaN, from inf - inf, becomes f64::MAX).
fn saturate(x: f64) -> f64 {
    if x.is_nan() {
        f64::MAX
    } else {
        x.clamp(-f64::MAX, f64::MAX)
    }
}
