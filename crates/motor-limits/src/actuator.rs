//! [`Actuator`]: what a simulated robot's motors make of the commanded torques, the "plant" side
//! of the motor model. In this order: a transport delay (linearly interpolated between ticks),
//! the limits of a [`LimitMode`] at the joint speeds of the tick, a strength (torque-constant
//! error: applied = strength x command) and constant offsets. jump-env's `SimPlant` and
//! model-gap's `PlantSim` put it between a command and the simulated joint torques.

use std::collections::VecDeque;

use crate::algorithm::LimitMode;
use crate::error::{Error, Result};
use crate::params::MotorModel;

/// The actuator chain of `N` motors, with the commands of the last ticks for its delay. Holds no
/// more than [`Actuator::history_needed`] + 1 commands and allocates nothing per tick.
#[derive(Clone, Debug)]
pub struct Actuator<const N: usize> {
    delay_s: f64,
    dt_s: f64,
    limits: Option<(MotorModel, LimitMode)>,
    strength: f64,
    offset_nm: Option<[f64; N]>,
    /// Commanded torques, newest first.
    history: VecDeque<[f64; N]>,
}

impl<const N: usize> Actuator<N> {
    /// An actuator with an empty delay line: commands come out `delay_s` later (s, linearly
    /// interpolated between ticks of `dt_s`), through the limits of `limits` (the motor model
    /// and mode; `None`: no limits), times `strength`, plus `offset_nm` (N m, `None`: no
    /// offsets, the product is the torque).
    ///
    /// # Errors
    /// [`Error::InvalidActuator`] for a delay or strength that is negative or not finite, or a
    /// tick that is not positive.
    pub fn new(
        delay_s: f64,
        dt_s: f64,
        limits: Option<(MotorModel, LimitMode)>,
        strength: f64,
        offset_nm: Option<[f64; N]>,
    ) -> Result<Self> {
        for (name, value, ok) in [
            ("delay_s", delay_s, delay_s.is_finite() && delay_s >= 0.0),
            ("dt_s", dt_s, dt_s.is_finite() && dt_s > 0.0),
            (
                "strength",
                strength,
                strength.is_finite() && strength >= 0.0,
            ),
        ] {
            if !ok {
                return Err(Error::InvalidActuator { name, value });
            }
        }
        let mut a = Self {
            delay_s,
            dt_s,
            limits,
            strength,
            offset_nm,
            history: VecDeque::new(),
        };
        a.history.reserve(a.history_needed() + 2);
        Ok(a)
    }

    /// The motor model and mode of the limits, if any.
    pub fn limits(&self) -> Option<&(MotorModel, LimitMode)> {
        self.limits.as_ref()
    }

    /// Number of past commands the delay line interpolates between (at least 2).
    pub fn history_needed(&self) -> usize {
        (self.delay_s / self.dt_s).ceil() as usize + 2
    }

    /// Empties the delay line and fills it with `past_newest_first` (the commands of the ticks
    /// before now, newest first; as many as it holds). With fewer, the oldest one given is
    /// repeated; with none, the first command is.
    pub fn reset_history(&mut self, past_newest_first: impl IntoIterator<Item = [f64; N]>) {
        self.history.clear();
        let keep = self.history_needed() + 1;
        self.history
            .extend(past_newest_first.into_iter().take(keep));
    }

    /// The torques the motors apply now (N m) for the command `command_nm`, at the joint speeds
    /// `speed_rad_s` (rad/s).
    ///
    /// # Errors
    /// The limits' errors ([`Error::NonFinite`] for a NaN or infinite torque or speed).
    pub fn apply(&mut self, command_nm: &[f64; N], speed_rad_s: &[f64; N]) -> Result<[f64; N]> {
        self.history.push_front(*command_nm);
        self.history.truncate(self.history_needed() + 1);
        let mut torque = if self.delay_s > 0.0 {
            let x = self.delay_s / self.dt_s;
            let n = x.floor() as usize;
            let frac = x - n as f64;
            let at = |i: usize| {
                self.history
                    .get(i)
                    .or_else(|| self.history.back())
                    .copied()
                    .unwrap_or(*command_nm)
            };
            let (a, b) = (at(n), at(n + 1));
            std::array::from_fn(|j| (1.0 - frac) * a[j] + frac * b[j])
        } else {
            *command_nm
        };
        if let Some((model, mode)) = &self.limits {
            model.apply(*mode, &mut torque, speed_rad_s)?;
        }
        match &self.offset_nm {
            Some(offset) => {
                for (t, o) in torque.iter_mut().zip(offset) {
                    *t = *t * self.strength + o;
                }
            }
            None if self.strength != 1.0 => {
                for t in &mut torque {
                    *t *= self.strength;
                }
            }
            None => {}
        }
        Ok(torque)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::MotorParams;

    #[test]
    fn delay_interpolates_between_ticks_then_limits_strength_and_offsets() {
        // A 2.5-tick delay: halfway between the commands of 2 and 3 ticks ago.
        let mut a = Actuator::<2>::new(0.0025, 0.001, None, 0.5, Some([1.0, 0.0])).unwrap();
        assert_eq!(a.history_needed(), 5);
        a.reset_history((0..5).rev().map(|k| [k as f64; 2]));
        // newest first now: 10, then 4, 3, 2, 1, 0
        let tau = a.apply(&[10.0; 2], &[0.0; 2]).unwrap();
        assert_eq!(tau, [0.5 * 2.5 + 1.0, 0.5 * 2.5]);
        // an empty line repeats the oldest command it has
        let mut fresh = Actuator::<2>::new(0.0025, 0.001, None, 1.0, None).unwrap();
        assert_eq!(fresh.apply(&[3.0; 2], &[0.0; 2]).unwrap(), [3.0; 2]);
        assert_eq!(fresh.apply(&[5.0; 2], &[0.0; 2]).unwrap(), [3.0; 2]);

        let motors = MotorModel::new(MotorParams::a1()).unwrap();
        let mut limited =
            Actuator::<2>::new(0.0, 0.001, Some((motors, LimitMode::Saturate)), 1.0, None).unwrap();
        let tau = limited.apply(&[100.0, -1.0], &[0.0; 2]).unwrap();
        assert_eq!(tau, [motors.torque_limit_nm(), -1.0]);
        assert!(matches!(
            limited.apply(&[f64::NAN, 0.0], &[0.0; 2]),
            Err(Error::NonFinite { .. })
        ));
        for (delay, strength) in [(-1e-3, 1.0), (f64::NAN, 1.0), (0.0, f64::INFINITY)] {
            assert!(matches!(
                Actuator::<2>::new(delay, 0.001, None, strength, None),
                Err(Error::InvalidActuator { .. })
            ));
        }
    }
}
