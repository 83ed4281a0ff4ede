//! The safety layer and the runner on a toy back end (12 independent joints of unit inertia,
//! no simulator): torque clipping, refused commands, the emergency stop from another thread,
//! releasing a stop, settings errors, and the runner's order of calls.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use a1_model::{NUM_JOINTS, Robot, RobotState};
use jump_control::ControllerSettings;
use jump_runner::{
    Error, Event, Fault, IoError, JumpReference, JumpRunner, MotorCommand, RobotIo, RunnerSettings,
    SafetyLayer, SafetySettings, Stage,
};

/// Twelve joints of unit inertia at 1 kHz; remembers the last command that reached it.
#[derive(Debug, Default)]
struct Toy {
    t: f64,
    q: [f64; NUM_JOINTS],
    qdot: [f64; NUM_JOINTS],
    last: Option<MotorCommand>,
    writes: u32,
}

impl RobotIo for Toy {
    fn read_state(&mut self, out: &mut RobotState) -> Result<(), IoError> {
        out.time_s = self.t;
        out.q = self.q;
        out.qdot = self.qdot;
        Ok(())
    }
    fn write(&mut self, command: &MotorCommand) -> Result<(), IoError> {
        let tau: [f64; NUM_JOINTS] = match *command {
            MotorCommand::Torque(t) => t,
            MotorCommand::Damping { kd_nm_s_per_rad } => self.qdot.map(|v| -kd_nm_s_per_rad * v),
        };
        for ((q, v), t) in self.q.iter_mut().zip(&mut self.qdot).zip(tau) {
            *v += t * 1e-3;
            *q += *v * 1e-3;
        }
        self.t += 1e-3;
        self.last = Some(*command);
        self.writes += 1;
        Ok(())
    }
    fn now_s(&self) -> f64 {
        self.t
    }
}

fn layer() -> SafetyLayer<Toy> {
    SafetyLayer::new(Toy::default(), SafetySettings::a1(33.5)).unwrap()
}

fn tick(io: &mut SafetyLayer<Toy>, tau: [f64; NUM_JOINTS]) -> Result<(), IoError> {
    let mut s = RobotState::default();
    io.read_state(&mut s)?;
    io.write(&MotorCommand::Torque(tau))
}

#[test]
fn torques_beyond_the_limit_are_clipped_and_counted() {
    let mut io = layer();
    let mut tau = [1.0; NUM_JOINTS];
    tau[2] = 50.0;
    tau[7] = -80.0;
    tick(&mut io, tau).unwrap();
    let Some(MotorCommand::Torque(sent)) = io.inner().last else {
        panic!("no torque sent")
    };
    assert_eq!(sent[2], 33.5);
    assert_eq!(sent[7], -33.5);
    assert_eq!(sent[0], 1.0);
    assert_eq!(io.stats().clipped, 2);
    assert_eq!(io.fault(), None);
}

#[test]
fn a_nan_torque_is_refused_and_nothing_is_sent() {
    let mut io = layer();
    let mut tau = [0.0; NUM_JOINTS];
    tau[5] = f64::NAN;
    let e = tick(&mut io, tau).unwrap_err();
    assert!(
        matches!(&e, IoError::Refused(m) if m.contains("torque 5")),
        "{e}"
    );
    assert_eq!(io.inner().writes, 0);
}

#[test]
fn an_emergency_stop_from_another_thread_latches_damping_until_cleared() {
    let mut io = layer();
    tick(&mut io, [1.0; NUM_JOINTS]).unwrap();
    let stop = io.estop();
    std::thread::spawn(move || stop.trigger()).join().unwrap();
    let e = tick(&mut io, [1.0; NUM_JOINTS]).unwrap_err();
    assert_eq!(e, IoError::SafetyStop(Fault::EStop));
    let damping = MotorCommand::Damping {
        kd_nm_s_per_rad: SafetySettings::a1(33.5).damping_nm_s_per_rad,
    };
    assert_eq!(io.inner().last, Some(damping));
    // Latched: still damping on the next ticks.
    assert!(tick(&mut io, [5.0; NUM_JOINTS]).is_err());
    assert_eq!(io.inner().last, Some(damping));
    io.clear();
    tick(&mut io, [5.0; NUM_JOINTS]).unwrap();
    assert_eq!(
        io.inner().last,
        Some(MotorCommand::Torque([5.0; NUM_JOINTS]))
    );
}

#[test]
fn bad_safety_settings_name_the_field() {
    let mut s = SafetySettings::a1(33.5);
    s.max_tick_gap_s = 0.0;
    let e = SafetyLayer::new(Toy::default(), s).unwrap_err().to_string();
    assert!(e.contains("safety.max_tick_gap_s"), "{e}");
    let mut s = SafetySettings::a1(33.5);
    s.torque_limit_nm = f64::NAN;
    let e = SafetyLayer::new(Toy::default(), s).unwrap_err().to_string();
    assert!(e.contains("safety.torque_limit_nm"), "{e}");
}

fn runner(steps: usize) -> (JumpRunner, JumpReference) {
    let robot = Robot::a1();
    let mut reference = JumpReference::hold(&robot, robot.home_pose(), 0.05);
    reference.flight_start_index = 30;
    let landing = ControllerSettings::landing();
    let settings = RunnerSettings {
        physics_steps_per_action: steps,
        ramp_offsets: false,
        landing_ticks: 5,
        settle_ticks: 0,
        settle_gain_start: 1.0,
    };
    (
        JumpRunner::new(robot, ControllerSettings::high_gains(), landing, settings).unwrap(),
        reference,
    )
}

#[test]
fn the_runner_asks_for_decisions_at_its_rate_and_ends_after_the_hold() {
    let (runner, reference) = runner(20);
    let mut io = Toy {
        q: Robot::a1().home_pose(),
        ..Toy::default()
    };
    let mut run = runner.start(&reference);
    let state = RobotState {
        q: io.q,
        ..RobotState::default()
    };
    assert!(matches!(
        runner.tick(&mut run, &reference, &mut io, &state),
        Err(Error::NoAction)
    ));
    assert!(matches!(
        runner.set_action(&mut run, &[f64::NAN; 12]),
        Err(Error::InvalidAction { .. })
    ));
    let mut events = Vec::new();
    let mut stages = Vec::new();
    while run.stage() != Stage::Done {
        if run.needs_action() {
            runner.set_action(&mut run, &[0.5; 12]).unwrap();
        }
        let t = runner.tick(&mut run, &reference, &mut io, &state).unwrap();
        events.push(t.event);
        stages.push(t.stage);
    }
    // 30 contact ticks (a decision due after 20; the second decision is cut by the flight),
    // 20 flight ticks, 5 landing ticks.
    assert_eq!(events.len(), 55);
    assert_eq!(events[19], Event::DecisionDue);
    assert_eq!(
        events.iter().filter(|e| **e == Event::DecisionDue).count(),
        1
    );
    assert_eq!(events[49], Event::TrajectoryEnd);
    assert_eq!(events[54], Event::Done);
    assert_eq!(stages[29], Stage::Contact);
    assert_eq!(stages[30], Stage::Flight);
    assert_eq!(stages[50], Stage::Landing);
    assert_eq!(run.policy_steps(), 2);
    assert!(matches!(
        runner.tick(&mut run, &reference, &mut io, &state),
        Err(Error::Finished)
    ));
    let bad = RunnerSettings {
        physics_steps_per_action: 0,
        ..*runner.settings()
    };
    let e = JumpRunner::new(
        Robot::a1(),
        ControllerSettings::high_gains(),
        ControllerSettings::landing(),
        bad,
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("physics_steps_per_action"), "{e}");
}
