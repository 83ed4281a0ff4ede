//! The safety layer in MuJoCo: in the tick of the jump's largest torque (the push-off), a fault
//! is injected between the runner and the simulated robot: a late tick, a stale state, an
//! emergency stop from another thread, a runaway joint speed. Each must latch a damped stop at
//! once (the stale state after `max_stale_ticks` reads), stop the runner, and bring every joint
//! below 0.5 rad/s within 0.75 s (measured: 0.52-0.53 s from the push-off's peak torque), with no torque above the motors' limit at any tick.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::print_stdout)]

use a1_model::{NUM_JOINTS, RobotState};
use jump_control::ControllerSettings;
use jump_env::{JumpEnv, NoisePreset, OBSERVATION_DIM, RunnerStart, SimPlant};
use jump_runner::{
    EStop, Error, Fault, IoError, MotorCommand, RobotIo, SafetyLayer, SafetySettings, ZeroOffsets,
};

/// The stated stop: every joint below `STOP_SPEED` within `STOP_TIME_S` of the fault.
const STOP_TIME_S: f64 = 0.75;
const STOP_SPEED: f64 = 0.5;

#[derive(Clone, Copy, Debug, PartialEq)]
enum Inject {
    /// From FAULT_TICK on, the clock runs 5 ms ahead (one tick 5 ms late).
    LateTick,
    /// From FAULT_TICK on, reads return the state of that tick.
    StaleState,
    /// At FAULT_TICK, another thread triggers the e-stop.
    EStop,
    /// At FAULT_TICK, one read reports a joint at 40 rad/s.
    OverSpeed,
}

/// The MuJoCo back end with a fault injected, recording what reached the joints.
struct Injector {
    plant: SimPlant,
    /// When the injected fault starts (ticks after the settle).
    fault_tick: u64,
    inject: Inject,
    estop: Option<EStop>,
    writes: u64,
    frozen: Option<RobotState>,
    /// Largest |torque| applied at any tick (N m).
    max_torque_nm: f64,
    /// (time, largest |qdot|) after every write.
    speeds: Vec<(f64, f64)>,
}

impl RobotIo for Injector {
    fn read_state(&mut self, out: &mut RobotState) -> Result<(), IoError> {
        self.plant.read_state(out)?;
        if self.writes >= self.fault_tick {
            match self.inject {
                Inject::StaleState => {
                    let frozen = self.frozen.get_or_insert_with(|| out.clone());
                    *out = frozen.clone();
                }
                Inject::OverSpeed if self.writes == self.fault_tick => out.qdot[4] = 40.0,
                Inject::EStop if self.writes == self.fault_tick => {
                    let stop = self.estop.clone().unwrap();
                    std::thread::spawn(move || stop.trigger()).join().unwrap();
                }
                _ => {}
            }
        }
        Ok(())
    }

    fn write(&mut self, command: &MotorCommand) -> Result<(), IoError> {
        let r = self.plant.write(command);
        self.writes += 1;
        let applied = self.plant.applied_torque_nm();
        self.max_torque_nm = applied
            .iter()
            .fold(self.max_torque_nm, |m, t| m.max(t.abs()));
        let qdot = self.plant.sim().joint_velocities();
        let speed = qdot.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        self.speeds.push((self.plant.now_s(), speed));
        r
    }

    fn now_s(&self) -> f64 {
        let late = self.inject == Inject::LateTick && self.writes >= self.fault_tick;
        self.plant.now_s() + if late { 0.005 } else { 0.0 }
    }
}

mod common;

fn start() -> (JumpEnv, RunnerStart) {
    let mut env = common::env(NoisePreset::Ideal, ControllerSettings::high_gains());
    env.set_fixed_reference(Some(0)).unwrap();
    let s = env.reset_to_runner(0).unwrap();
    (env, s)
}

/// The tick of the largest applied torque in the fault-free jump.
fn peak_torque_tick() -> u64 {
    let (mut env, _) = start();
    env.set_record_trace(true);
    env.reset_episode(0).unwrap();
    while !env.step_episode(&[0.0; 12]).unwrap().terminated {}
    let rows = &env.last_trace().unwrap().rows;
    let peak =
        |r: &jump_env::TraceRow| r.tau_applied_nm.iter().fold(0.0_f64, |m, t| m.max(t.abs()));
    let (i, row) = rows
        .iter()
        .enumerate()
        .max_by(|a, b| peak(a.1).total_cmp(&peak(b.1)))
        .unwrap();
    assert!(
        peak(row) > 25.0,
        "the jump's peak torque is {} N m",
        peak(row)
    );
    i as u64
}

/// Runs the jump with `inject`; returns the fault, when it latched and the injector.
fn run(inject: Inject) -> (Fault, f64, f64, Injector) {
    let fault_tick = peak_torque_tick();
    let (env, s) = start();
    let runner = env.runner().clone();
    let r = env.references()[s.reference].clone();
    let limit = runner.controller().motors().torque_limit_nm();
    let injector = Injector {
        plant: s.plant,
        fault_tick,
        inject,
        estop: None,
        writes: 0,
        frozen: None,
        max_torque_nm: 0.0,
        speeds: Vec::new(),
    };
    let mut io = SafetyLayer::new(injector, SafetySettings::a1(limit)).unwrap();
    io.inner_mut().estop = Some(io.estop());
    let (mut state, mut obs) = (s.state, s.observation);
    let mut buf = [0.0; OBSERVATION_DIM];
    let injected_at_s = {
        // The time of the tick the fault is injected in (ticks are 1 ms from the start).
        state.time_s + fault_tick as f64 * 1e-3
    };
    let err = runner
        .run(
            &r,
            &mut io,
            &mut state,
            &mut obs,
            &mut buf,
            &mut ZeroOffsets,
        )
        .unwrap_err();
    let fault = match err {
        Error::Io(IoError::SafetyStop(f)) => f,
        other => panic!("expected a safety stop, got {other:?}"),
    };
    assert_eq!(io.fault(), Some(fault));
    // The drives keep damping for a second: every write from here on is replaced.
    for _ in 0..1000 {
        let e = io
            .write(&MotorCommand::Torque([30.0; NUM_JOINTS]))
            .unwrap_err();
        assert_eq!(e, IoError::SafetyStop(fault));
    }
    let latched_s = io.stats().fault.unwrap().1;
    (fault, latched_s, injected_at_s, io.into_inner())
}

/// Checks the stop after `run(inject)`: the fault, latched within `max_delay_ticks` of the
/// injection, every torque within the limit, every joint below STOP_SPEED from
/// STOP_TIME_S after the fault on.
fn check(inject: Inject, want: fn(&Fault) -> bool, max_delay_ticks: u64) {
    let (fault, latched_s, injected_at_s, inj) = run(inject);
    assert!(want(&fault), "{inject:?}: {fault:?}");
    // (The late-tick clock runs 5 ms ahead of the simulation's.)
    let sim_latched_s = if inject == Inject::LateTick {
        latched_s - 0.005
    } else {
        latched_s
    };
    let delay = ((sim_latched_s - injected_at_s) * 1e3).round().abs();
    assert!(
        (0.0..=max_delay_ticks as f64).contains(&delay),
        "{inject:?}: latched {delay} ticks after the injection"
    );
    let limit = motor_limits::MotorParams::a1().torque_limit_nm;
    assert!(
        inj.max_torque_nm <= limit + 1e-9,
        "{inject:?}: {} N m applied",
        inj.max_torque_nm
    );
    let slow_from = inj
        .speeds
        .iter()
        .rposition(|&(_, v)| v >= STOP_SPEED)
        .map_or(sim_latched_s, |i| inj.speeds[i].0);
    println!(
        "{inject:?}: {fault}; latched {delay} ticks after injection; all joints below {STOP_SPEED} rad/s {:.3} s after it; max torque {:.1} N m",
        slow_from - sim_latched_s,
        inj.max_torque_nm
    );
    assert!(
        slow_from - sim_latched_s <= STOP_TIME_S,
        "{inject:?}: a joint above {STOP_SPEED} rad/s {:.3} s after the fault",
        slow_from - sim_latched_s
    );
}

#[test]
fn a_late_tick_stops_the_robot_damped() {
    check(
        Inject::LateTick,
        |f| matches!(f, Fault::LateTick { gap_s } if *gap_s > 0.004),
        0,
    );
}

#[test]
fn a_stale_state_stops_the_robot_damped() {
    let max = u64::from(SafetySettings::a1(33.5).max_stale_ticks) + 1;
    check(
        Inject::StaleState,
        |f| matches!(f, Fault::StaleState { .. }),
        max,
    );
}

#[test]
fn an_emergency_stop_from_another_thread_stops_the_robot_damped() {
    check(Inject::EStop, |f| *f == Fault::EStop, 0);
}

#[test]
fn a_runaway_joint_stops_the_robot_damped() {
    check(
        Inject::OverSpeed,
        |f| matches!(f, Fault::OverSpeed { joint, .. } if joint.index() == 4),
        0,
    );
}
