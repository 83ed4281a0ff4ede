//! [`SafetyLayer`]: the hardware side of [`RobotIo`]. It wraps a back end and, on every tick,
//!
//! * clips each torque to `±torque_limit_nm` (and refuses a NaN command);
//! * watches the tick: a write later than `max_tick_gap_s` after the previous one is a
//!   [`Fault::LateTick`];
//! * watches the state: a state whose time stamp has not advanced for more than
//!   `max_stale_ticks` reads is a [`Fault::StaleState`]; a non-finite state is a
//!   [`Fault::BadState`]; a joint faster than `max_joint_speed_rad_s` is a [`Fault::OverSpeed`];
//! * honours an [`EStop`] that any thread may trigger.
//!
//! A fault latches a **damped stop**: from that tick on, every write sends
//! [`MotorCommand::Damping`] (the drives' own `-kd qdot` from their encoders, which needs no
//! fresh state) instead of the runner's command, and returns [`IoError::SafetyStop`] so that
//! the runner stops. Only [`SafetyLayer::clear`] releases it. How fast the stop is, measured in
//! MuJoCo, is stated in jump-env's `safety` test.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use a1_model::{JointId, NUM_JOINTS, RobotState};

use crate::error::{Error, Result};
use crate::io::{IoError, MotorCommand, RobotIo};

/// The limits and timeouts of a [`SafetyLayer`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SafetySettings {
    /// Largest torque sent to any motor (N m).
    pub torque_limit_nm: f64,
    /// A joint faster than this stops the robot (rad/s).
    pub max_joint_speed_rad_s: f64,
    /// Largest time between two writes before the tick counts as late (s).
    pub max_tick_gap_s: f64,
    /// Consecutive reads with an unchanged time stamp before the state counts as stale.
    pub max_stale_ticks: u32,
    /// Damping gain of the damped stop (N m s/rad).
    pub damping_nm_s_per_rad: f64,
}

impl SafetySettings {
    /// For the A1 at 1 kHz: `torque_limit_nm` from the motor model
    /// (`motor_limits::MotorModel::torque_limit_nm`, where the A1's numbers live), 30 rad/s
    /// (above the motors' no-load speed at the joint, so only a runaway trips it), a tick late
    /// by 3 ms, 5 stale reads, and a damping of 2 N m s/rad.
    pub fn a1(torque_limit_nm: f64) -> Self {
        Self {
            torque_limit_nm,
            max_joint_speed_rad_s: 30.0,
            max_tick_gap_s: 0.004,
            max_stale_ticks: 5,
            damping_nm_s_per_rad: 2.0,
        }
    }

    /// Checks the ranges.
    ///
    /// # Errors
    /// [`Error::InvalidSetting`] naming the field.
    pub fn validate(&self) -> Result<()> {
        let positive = [
            ("safety.torque_limit_nm", self.torque_limit_nm),
            ("safety.max_joint_speed_rad_s", self.max_joint_speed_rad_s),
            ("safety.max_tick_gap_s", self.max_tick_gap_s),
            ("safety.damping_nm_s_per_rad", self.damping_nm_s_per_rad),
        ];
        for (field, v) in positive {
            if !(v.is_finite() && v > 0.0) {
                return Err(Error::InvalidSetting {
                    field,
                    reason: format!("{v} must be a finite number > 0"),
                });
            }
        }
        Ok(())
    }
}

/// Why the safety layer stopped the robot.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
pub enum Fault {
    /// A write came too late after the previous one.
    #[error("tick late: {gap_s} s since the previous write")]
    LateTick {
        /// Time since the previous write (s).
        gap_s: f64,
    },
    /// The state's time stamp did not advance.
    #[error("state stale for {ticks} reads")]
    StaleState {
        /// Consecutive reads with the same time stamp.
        ticks: u32,
    },
    /// A value of the state is NaN or infinite.
    #[error("non-finite state")]
    BadState,
    /// A joint moved faster than the limit.
    #[error("joint {joint:?} at {speed_rad_s} rad/s")]
    OverSpeed {
        /// The joint.
        joint: JointId,
        /// Its speed (rad/s).
        speed_rad_s: f64,
    },
    /// The emergency stop was triggered.
    #[error("emergency stop")]
    EStop,
    /// The back end failed to read or write.
    #[error("back end failed")]
    Backend,
}

/// An emergency-stop handle: clone it to any thread; [`EStop::trigger`] latches a damped stop
/// at the next read or write.
#[derive(Clone, Debug, Default)]
pub struct EStop(Arc<AtomicBool>);

impl EStop {
    /// Requests the stop.
    pub fn trigger(&self) {
        self.0.store(true, Ordering::SeqCst);
    }

    /// Whether the stop was requested.
    pub fn is_triggered(&self) -> bool {
        self.0.load(Ordering::SeqCst)
    }

    fn reset(&self) {
        self.0.store(false, Ordering::SeqCst);
    }
}

/// What the layer has done so far.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct SafetyStats {
    /// Writes passed on.
    pub writes: u64,
    /// Torque components clipped to the limit.
    pub clipped: u64,
    /// The latched fault and the back end's time when it latched (s).
    pub fault: Option<(Fault, f64)>,
}

/// A [`RobotIo`] that enforces [`SafetySettings`] on another one (see the [module docs](self)).
#[derive(Debug)]
pub struct SafetyLayer<R> {
    inner: R,
    settings: SafetySettings,
    estop: EStop,
    stats: SafetyStats,
    last_write_s: Option<f64>,
    last_state_time_s: Option<f64>,
    stale_reads: u32,
}

impl<R: RobotIo> SafetyLayer<R> {
    /// Wraps `inner`.
    ///
    /// # Errors
    /// [`Error::InvalidSetting`] for settings out of range.
    pub fn new(inner: R, settings: SafetySettings) -> Result<Self> {
        settings.validate()?;
        Ok(Self {
            inner,
            settings,
            estop: EStop::default(),
            stats: SafetyStats::default(),
            last_write_s: None,
            last_state_time_s: None,
            stale_reads: 0,
        })
    }

    /// A handle that triggers this layer's emergency stop.
    pub fn estop(&self) -> EStop {
        self.estop.clone()
    }

    /// The latched fault, if any.
    pub fn fault(&self) -> Option<Fault> {
        self.stats.fault.map(|(f, _)| f)
    }

    /// Counters and the fault.
    pub fn stats(&self) -> SafetyStats {
        self.stats
    }

    /// The wrapped back end.
    pub fn inner(&self) -> &R {
        &self.inner
    }

    /// The wrapped back end, mutably (bypassing the layer: for tests and shutdown).
    pub fn inner_mut(&mut self) -> &mut R {
        &mut self.inner
    }

    /// The wrapped back end, unwrapped.
    pub fn into_inner(self) -> R {
        self.inner
    }

    /// Releases a latched fault and the emergency stop (an operator's decision); the watchdog
    /// starts afresh.
    pub fn clear(&mut self) {
        self.stats.fault = None;
        self.estop.reset();
        self.last_write_s = None;
        self.last_state_time_s = None;
        self.stale_reads = 0;
    }

    fn latch(&mut self, fault: Fault) {
        if self.stats.fault.is_none() {
            self.stats.fault = Some((fault, self.inner.now_s()));
        }
    }

    fn damping(&self) -> MotorCommand {
        MotorCommand::Damping {
            kd_nm_s_per_rad: self.settings.damping_nm_s_per_rad,
        }
    }

    fn check_state(&mut self, s: &RobotState) {
        let finite = s.time_s.is_finite()
            && s.q.iter().chain(&s.qdot).all(|v| v.is_finite())
            && s.base_pos_world.iter().all(|v| v.is_finite())
            && s.base_quat.coords.iter().all(|v| v.is_finite());
        if !finite {
            self.latch(Fault::BadState);
            return;
        }
        if self.last_state_time_s == Some(s.time_s) {
            self.stale_reads += 1;
            if self.stale_reads > self.settings.max_stale_ticks {
                self.latch(Fault::StaleState {
                    ticks: self.stale_reads,
                });
            }
        } else {
            self.stale_reads = 0;
        }
        self.last_state_time_s = Some(s.time_s);
        if let Some(id) = JointId::ALL
            .into_iter()
            .find(|id| s.qdot[id.index()].abs() > self.settings.max_joint_speed_rad_s)
        {
            self.latch(Fault::OverSpeed {
                joint: id,
                speed_rad_s: s.qdot[id.index()],
            });
        }
    }
}

impl<R: RobotIo> RobotIo for SafetyLayer<R> {
    fn read_state(&mut self, out: &mut RobotState) -> std::result::Result<(), IoError> {
        if let Err(e) = self.inner.read_state(out) {
            self.latch(Fault::Backend);
            let _ = self.inner.write(&self.damping());
            return Err(e);
        }
        self.check_state(out);
        if self.estop.is_triggered() {
            self.latch(Fault::EStop);
        }
        Ok(())
    }

    fn write(&mut self, command: &MotorCommand) -> std::result::Result<(), IoError> {
        let now = self.inner.now_s();
        if let Some(last) = self.last_write_s {
            let gap_s = now - last;
            if gap_s.is_nan() || gap_s > self.settings.max_tick_gap_s {
                self.latch(Fault::LateTick { gap_s });
            }
        }
        self.last_write_s = Some(now);
        if self.estop.is_triggered() {
            self.latch(Fault::EStop);
        }
        if let Some((fault, _)) = self.stats.fault {
            let damping = self.damping();
            self.inner.write(&damping)?;
            return Err(IoError::SafetyStop(fault));
        }
        let limited = match *command {
            MotorCommand::Torque(tau) => {
                if let Some(i) = tau.iter().position(|t| !t.is_finite()) {
                    return Err(IoError::Refused(format!("torque {i} is {}", tau[i])));
                }
                let lim = self.settings.torque_limit_nm;
                let mut out = [0.0; NUM_JOINTS];
                for (o, &t) in out.iter_mut().zip(&tau) {
                    *o = t.clamp(-lim, lim);
                    if *o != t {
                        self.stats.clipped += 1;
                    }
                }
                MotorCommand::Torque(out)
            }
            MotorCommand::Damping { kd_nm_s_per_rad } => {
                if !(kd_nm_s_per_rad.is_finite() && kd_nm_s_per_rad >= 0.0) {
                    return Err(IoError::Refused(format!("damping {kd_nm_s_per_rad}")));
                }
                *command
            }
        };
        self.stats.writes += 1;
        if let Err(e) = self.inner.write(&limited) {
            if !matches!(e, IoError::Unstable { .. }) {
                self.latch(Fault::Backend);
                let _ = self.inner.write(&self.damping());
            }
            return Err(e);
        }
        Ok(())
    }

    fn now_s(&self) -> f64 {
        self.inner.now_s()
    }
}
