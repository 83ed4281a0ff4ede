//! [`JumpRunner`]: one jump, tick by tick at 1 kHz, against any [`RobotIo`].
//!
//! A run has four stages:
//! 1. **Settle** ([`JumpRunner::settle`]): hold the reference's first sample, the joint gains
//!    ramping up from a fraction of the controller's over the first half of the settle time,
//!    with the sample's feed-forward torque, through the controller's motor limits.
//! 2. **Contact**: the reference's contact samples with the policy's foot offsets. A decision
//!    is due every `physics_steps_per_action` ticks (20 at 1 kHz is the paper's 50 Hz); the
//!    offsets are held over the decision (zero-order hold) or ramped from the previous ones.
//! 3. **Flight**: the remaining samples, no offsets (`tau_opt`). The trajectory's end is where
//!    the paper's reward is taken ([`Event::TrajectoryEnd`]).
//! 4. **Landing**: the landing controller holds the landing pose for `landing_ticks`.
//!
//! Each tick computes the torques from the state the caller passes, through the controller's
//! motor limits, and writes them with [`RobotIo::write`]. Two drivers share this code:
//! [`JumpRunner::run`] reads the state at the start of every tick and asks an [`OffsetPolicy`]
//! for the offsets inside the tick a decision is due (the loop a robot runs), and jump-env's
//! MDP gives the agent's action between [`JumpRunner::tick`] calls. Neither allocates per tick.

use a1_model::{NUM_JOINTS, Robot, RobotState};
use jump_control::{
    ControlOutput, ControllerSettings, FootOffsets, JointState, JumpReference, Phase,
    ReferenceSample, TrackingController,
};

use crate::error::{Error, Result};
use crate::io::{IoError, MotorCommand, RobotIo};
use crate::observation::{OBSERVATION_DIM, Observation};

/// Number of action components: a 3-D offset per foot (a1-model leg order), in `[-1, 1]`,
/// scaled to `±max_offset_m`.
pub const ACTION_DIM: usize = 12;

/// The timing of a run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RunnerSettings {
    /// Ticks per policy decision (20 at 1 kHz: the paper's 50 Hz).
    pub physics_steps_per_action: usize,
    /// `false`: each decision's offsets act unchanged for its ticks (the paper's zero-order
    /// hold); `true`: they ramp linearly from the previous decision's.
    pub ramp_offsets: bool,
    /// Ticks of the landing hold after the trajectory.
    pub landing_ticks: usize,
    /// Ticks of the settle before the trajectory.
    pub settle_ticks: usize,
    /// Joint gains at the start of the settle as a fraction of the controller's (ramping to 1
    /// over the first half of the settle).
    pub settle_gain_start: f64,
}

impl RunnerSettings {
    /// Checks the ranges.
    ///
    /// # Errors
    /// [`Error::InvalidSetting`] naming the field.
    pub fn validate(&self) -> Result<()> {
        if self.physics_steps_per_action == 0 {
            return Err(Error::InvalidSetting {
                field: "physics_steps_per_action",
                reason: "must be at least 1".into(),
            });
        }
        if !(self.settle_gain_start.is_finite() && (0.0..=1.0).contains(&self.settle_gain_start)) {
            return Err(Error::InvalidSetting {
                field: "settle_gain_start",
                reason: format!("{} is not in [0, 1]", self.settle_gain_start),
            });
        }
        Ok(())
    }
}

/// Where a run is.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stage {
    /// The contact phases: the policy's offsets act.
    Contact,
    /// Flight to the trajectory's end: `tau_opt`.
    Flight,
    /// The landing hold.
    Landing,
    /// Finished (or lost to a simulator instability).
    Done,
}

/// What a tick ended with.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Event {
    /// Nothing the caller must act on.
    None,
    /// The next tick needs a new decision ([`JumpRunner::set_action`]).
    DecisionDue,
    /// The trajectory's last sample was just tracked: the paper's reward is taken now.
    TrajectoryEnd,
    /// The landing hold is over; the run is done.
    Done,
    /// The simulator became unstable in this tick; the run is done.
    Unstable,
}

/// One tick's record.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tick {
    /// The controller's output (requested and commanded torques, offsets, limits).
    pub control: ControlOutput,
    /// The joint state it was computed from.
    pub joint_state: JointState,
    /// The stage the tick ran in.
    pub stage: Stage,
    /// What happened.
    pub event: Event,
}

/// The state of one run (see the [module docs](self)).
#[derive(Clone, Debug, PartialEq)]
pub struct Run {
    stage: Stage,
    /// Next reference sample.
    k: usize,
    /// Ticks into the current decision.
    j: usize,
    has_action: bool,
    offsets_m: [f64; ACTION_DIM],
    last_offsets_m: [f64; ACTION_DIM],
    landing_tick: usize,
    hold: ReferenceSample,
    policy_steps: usize,
    unstable_in: Option<Stage>,
}

impl Run {
    /// The current stage.
    pub fn stage(&self) -> Stage {
        self.stage
    }

    /// Whether the next tick needs a decision first.
    pub fn needs_action(&self) -> bool {
        self.stage == Stage::Contact && !self.has_action
    }

    /// Decisions taken ([`JumpRunner::set_action`] calls).
    pub fn policy_steps(&self) -> usize {
        self.policy_steps
    }

    /// The stage in which the simulator became unstable, if it did.
    pub fn unstable_in(&self) -> Option<Stage> {
        self.unstable_in
    }

    /// Ends the run as lost (e.g. the settle became unstable).
    pub fn lose(&mut self) {
        self.unstable_in.get_or_insert(self.stage);
        self.stage = Stage::Done;
    }
}

/// How a [`JumpRunner::run`] ended.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RunOutcome {
    /// Ticks run after the settle.
    pub ticks: usize,
    /// Decisions taken.
    pub policy_steps: usize,
    /// The stage in which the simulator became unstable, if it did.
    pub unstable_in: Option<Stage>,
}

/// The policy that gives the foot offsets at each decision.
pub trait OffsetPolicy {
    /// Writes the action for `obs` ([`OBSERVATION_DIM`] values) into `action` (values in
    /// `[-1, 1]`; larger ones are clipped).
    ///
    /// # Errors
    /// A description of what failed.
    fn act(
        &mut self,
        obs: &[f64],
        action: &mut [f64; ACTION_DIM],
    ) -> std::result::Result<(), String>;
}

/// The feed-forward baseline: zero offsets.
#[derive(Clone, Copy, Debug, Default)]
pub struct ZeroOffsets;

impl OffsetPolicy for ZeroOffsets {
    fn act(
        &mut self,
        _obs: &[f64],
        action: &mut [f64; ACTION_DIM],
    ) -> std::result::Result<(), String> {
        *action = [0.0; ACTION_DIM];
        Ok(())
    }
}

/// A trained [`sac::Policy`] with its inference buffers (allocation-free after the first call).
#[derive(Clone, Debug)]
pub struct SacOffsets {
    policy: sac::Policy,
    scratch: sac::PolicyScratch,
}

impl SacOffsets {
    /// Wraps `policy`.
    pub fn new(policy: sac::Policy) -> Self {
        let scratch = policy.scratch();
        Self { policy, scratch }
    }
}

impl OffsetPolicy for SacOffsets {
    fn act(
        &mut self,
        obs: &[f64],
        action: &mut [f64; ACTION_DIM],
    ) -> std::result::Result<(), String> {
        self.policy
            .act_into(obs, action, &mut self.scratch)
            .map_err(|e| e.to_string())
    }
}

/// The tracking and landing controllers of a run, and its timing. See the [module docs](self).
#[derive(Clone, Debug)]
pub struct JumpRunner {
    robot: Robot,
    controller: TrackingController,
    landing: TrackingController,
    settings: RunnerSettings,
}

impl JumpRunner {
    /// A runner for `robot`: `controller` tracks the trajectory, `landing` holds the landing
    /// pose.
    ///
    /// # Errors
    /// [`Error::InvalidSetting`], [`Error::Control`].
    pub fn new(
        robot: Robot,
        controller: ControllerSettings,
        landing: ControllerSettings,
        settings: RunnerSettings,
    ) -> Result<Self> {
        settings.validate()?;
        let c = TrackingController::new(robot.clone(), controller).map_err(Error::Control)?;
        let l = TrackingController::new(robot.clone(), landing).map_err(Error::Control)?;
        Ok(Self {
            robot,
            controller: c,
            landing: l,
            settings,
        })
    }

    /// The tracking controller.
    pub fn controller(&self) -> &TrackingController {
        &self.controller
    }

    /// The robot.
    pub fn robot(&self) -> &Robot {
        &self.robot
    }

    /// The timing.
    pub fn settings(&self) -> &RunnerSettings {
        &self.settings
    }

    /// Settles the robot on the ground holding `reference`'s first sample (stage 1 of the
    /// [module docs](self)). `state` holds the state read before the first tick and is updated
    /// after every tick. Returns `false` if the simulator became unstable.
    ///
    /// # Errors
    /// [`Error::Control`], [`Error::Limits`], [`Error::Io`].
    pub fn settle<R: RobotIo>(
        &self,
        reference: &JumpReference,
        io: &mut R,
        state: &mut RobotState,
    ) -> Result<bool> {
        let first = reference.samples[0];
        let ticks = self.settings.settle_ticks;
        let ramp_ticks = (ticks / 2).max(1);
        let g0 = self.settings.settle_gain_start;
        let mode = self.controller.settings().limit_mode;
        for t in 0..ticks {
            let out = self
                .controller
                .compute(&first, &joint_state(state), None, Phase::Contact)
                .map_err(Error::Control)?;
            let g = g0 + (1.0 - g0) * (t as f64 / ramp_ticks as f64).min(1.0);
            let mut torque = out.torque_nm;
            if g < 1.0 {
                // The PD part scaled, the plan's feed-forward torque kept.
                torque = std::array::from_fn(|i| {
                    g * (out.requested_torque_nm[i] - first.torque_nm[i]) + first.torque_nm[i]
                });
                self.controller
                    .motors()
                    .apply(mode, &mut torque, &state.qdot)
                    .map_err(Error::Limits)?;
            }
            match io.write(&MotorCommand::Torque(torque)) {
                Ok(()) => io.read_state(state).map_err(Error::Io)?,
                Err(IoError::Unstable { .. }) => return Ok(false),
                Err(other) => return Err(Error::Io(other)),
            }
        }
        Ok(true)
    }

    /// A new run of `reference`, in the contact stage awaiting its first decision (or in
    /// flight if the reference has no contact samples).
    pub fn start(&self, reference: &JumpReference) -> Run {
        Run {
            stage: if reference.flight_start_index > 0 {
                Stage::Contact
            } else {
                Stage::Flight
            },
            k: 0,
            j: 0,
            has_action: false,
            offsets_m: [0.0; ACTION_DIM],
            last_offsets_m: [0.0; ACTION_DIM],
            landing_tick: 0,
            hold: ReferenceSample::hold(&self.robot, reference.landing_q_rad),
            policy_steps: 0,
            unstable_in: None,
        }
    }

    /// Takes a decision: `action` (values in `[-1, 1]`, clipped) scaled to `±max_offset_m`
    /// acts over the next `physics_steps_per_action` contact ticks. Counted even when given
    /// outside the contact stage (where it has no effect).
    ///
    /// # Errors
    /// [`Error::InvalidAction`] for a NaN or infinite component (nothing changes).
    pub fn set_action(&self, run: &mut Run, action: &[f64; ACTION_DIM]) -> Result<()> {
        if let Some(i) = action.iter().position(|a| !a.is_finite()) {
            return Err(Error::InvalidAction {
                reason: format!("component {i} is {}", action[i]),
            });
        }
        let bound = self.controller.settings().max_offset_m;
        run.last_offsets_m = run.offsets_m;
        run.offsets_m = std::array::from_fn(|i| action[i].clamp(-1.0, 1.0) * bound);
        run.j = 0;
        run.has_action = true;
        run.policy_steps += 1;
        Ok(())
    }

    /// One 1 kHz tick at the measured `state`: the torques of the current stage through the
    /// controller's motor limits, written to `io`. A simulator instability ends the run
    /// ([`Event::Unstable`]), it is not an error.
    ///
    /// # Errors
    /// [`Error::NoAction`] in the contact stage before a decision, [`Error::Finished`] after
    /// the run, [`Error::Control`] (e.g. a NaN state), [`Error::Io`] for other back-end
    /// failures.
    pub fn tick<R: RobotIo>(
        &self,
        run: &mut Run,
        reference: &JumpReference,
        io: &mut R,
        state: &RobotState,
    ) -> Result<Tick> {
        let js = joint_state(state);
        let stage = run.stage;
        let out = match stage {
            Stage::Done => return Err(Error::Finished),
            Stage::Contact => {
                if !run.has_action {
                    return Err(Error::NoAction);
                }
                let offsets = if self.settings.ramp_offsets {
                    let f = (run.j + 1) as f64 / self.settings.physics_steps_per_action as f64;
                    FootOffsets::from_action(&std::array::from_fn(|i| {
                        run.last_offsets_m[i] + f * (run.offsets_m[i] - run.last_offsets_m[i])
                    }))
                } else {
                    FootOffsets::from_action(&run.offsets_m)
                };
                let sample = &reference.samples[run.k];
                self.controller
                    .compute(sample, &js, Some(&offsets), Phase::Contact)
            }
            Stage::Flight => {
                self.controller
                    .compute(&reference.samples[run.k], &js, None, Phase::Flight)
            }
            Stage::Landing => self.landing.compute(&run.hold, &js, None, Phase::Flight),
        }
        .map_err(Error::Control)?;
        let event = match io.write(&MotorCommand::Torque(out.torque_nm)) {
            Ok(()) => self.advance(run, reference),
            Err(IoError::Unstable { .. }) => {
                run.unstable_in = Some(stage);
                run.stage = Stage::Done;
                Event::Unstable
            }
            Err(other) => return Err(Error::Io(other)),
        };
        Ok(Tick {
            control: out,
            joint_state: js,
            stage,
            event,
        })
    }

    /// Moves `run` past a tick that was written.
    fn advance(&self, run: &mut Run, reference: &JumpReference) -> Event {
        match run.stage {
            Stage::Contact | Stage::Flight => {
                run.k += 1;
                run.j += 1;
                if run.k >= reference.samples.len() {
                    run.stage = Stage::Landing;
                    if self.settings.landing_ticks == 0 {
                        run.stage = Stage::Done;
                    }
                    return Event::TrajectoryEnd;
                }
                if run.k >= reference.flight_start_index {
                    run.stage = Stage::Flight;
                } else if run.j >= self.settings.physics_steps_per_action {
                    run.has_action = false;
                    return Event::DecisionDue;
                }
                Event::None
            }
            Stage::Landing => {
                run.landing_tick += 1;
                if run.landing_tick >= self.settings.landing_ticks {
                    run.stage = Stage::Done;
                    return Event::Done;
                }
                Event::None
            }
            Stage::Done => Event::Done,
        }
    }

    /// The loop a robot runs for one jump after [`JumpRunner::settle`]: every tick reads the
    /// state, and in the tick a decision is due, appends it to `obs`'s history, asks `policy`
    /// and takes the decision, then computes and writes the torques. `obs_buf` holds
    /// [`OBSERVATION_DIM`] values. At the end `state` holds the state after the last tick (the
    /// last state read, if the simulator became unstable). Allocation-free.
    ///
    /// # Errors
    /// As [`JumpRunner::tick`]; [`Error::InvalidAction`] if the policy fails.
    pub fn run<R: RobotIo, P: OffsetPolicy>(
        &self,
        reference: &JumpReference,
        io: &mut R,
        state: &mut RobotState,
        obs: &mut Observation,
        obs_buf: &mut [f64; OBSERVATION_DIM],
        policy: &mut P,
    ) -> Result<RunOutcome> {
        let mut run = self.start(reference);
        let mut action = [0.0; ACTION_DIM];
        let mut ticks = 0;
        let mut first = true;
        while run.stage() != Stage::Done {
            io.read_state(state).map_err(Error::Io)?;
            if run.needs_action() || (first && run.stage() == Stage::Flight) {
                if !first {
                    obs.push(state);
                }
                obs.write(obs_buf);
                policy
                    .act(obs_buf, &mut action)
                    .map_err(|reason| Error::InvalidAction { reason })?;
                self.set_action(&mut run, &action)?;
            }
            first = false;
            self.tick(&mut run, reference, io, state)?;
            ticks += 1;
        }
        if run.unstable_in().is_none() {
            io.read_state(state).map_err(Error::Io)?;
        }
        Ok(RunOutcome {
            ticks,
            policy_steps: run.policy_steps(),
            unstable_in: run.unstable_in(),
        })
    }
}

/// The controller's view of a state.
pub fn joint_state(s: &RobotState) -> JointState {
    JointState {
        q_rad: s.q,
        qdot_rad_s: s.qdot,
    }
}

const _: () = assert!(ACTION_DIM == NUM_JOINTS);
