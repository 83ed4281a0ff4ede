//! The 1 kHz tick's latency on this machine: the robot's loop (`JumpRunner::run` through the
//! `SafetyLayer`: state read, the 50 Hz policy's inference in the tick a decision is due, the
//! controller, the motor limits, the safety checks, the torque write) on the MuJoCo back end,
//! over whole jumps under 0-10 cm blocks with the committed low-gain policy.
//!
//! Each tick is split by a timing wrapper just inside the safety layer: the controller side is
//! from the start of the state read to the start of the write (what a robot's computer does
//! each tick); the physics is the write itself (MuJoCo's step, which a robot does not run). The
//! first jump warms up and is not counted. Prints p50 / p99 / max per part and the share of
//! ticks over the 1 ms budget.
//!
//! `cargo bench -p jump-env --bench tick_latency` (needs libmujoco on LD_LIBRARY_PATH).
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::print_stdout)]

use std::time::Instant;

use a1_model::RobotState;
use jump_control::ControllerSettings;
use jump_env::{NoisePreset, OBSERVATION_DIM, SimPlant};
#[path = "../tests/common/mod.rs"]
mod common;

use jump_runner::{IoError, MotorCommand, RobotIo, SacOffsets, SafetyLayer, SafetySettings};

/// Timestamps of every tick (preallocated, so timing does not allocate).
struct Timed {
    plant: SimPlant,
    origin: Instant,
    /// (read start, write start, write end) in ns since `origin`.
    marks: Vec<[u64; 3]>,
    read_start: u64,
}

impl Timed {
    fn ns(&self) -> u64 {
        self.origin.elapsed().as_nanos() as u64
    }
}

impl RobotIo for Timed {
    fn read_state(&mut self, out: &mut RobotState) -> Result<(), IoError> {
        self.read_start = self.ns();
        self.plant.read_state(out)
    }
    fn write(&mut self, command: &MotorCommand) -> Result<(), IoError> {
        let w0 = self.ns();
        let r = self.plant.write(command);
        let w1 = self.ns();
        if self.marks.len() < self.marks.capacity() {
            self.marks.push([self.read_start, w0, w1]);
        }
        r
    }
    fn now_s(&self) -> f64 {
        self.plant.now_s()
    }
}

fn percentiles(mut v: Vec<f64>) -> [f64; 3] {
    v.sort_by(f64::total_cmp);
    let at = |p: f64| v[((v.len() - 1) as f64 * p).round() as usize];
    [at(0.5), at(0.99), *v.last().unwrap()]
}

fn main() {
    let policy =
        sac::Policy::load(&common::root().join("assets/policies/blocks-10cm-low.sacp")).unwrap();
    let mut env = common::env(NoisePreset::Blocks10cm, ControllerSettings::low_gains());
    let runner = env.runner().clone();
    let limit = runner.controller().motors().torque_limit_nm();
    let episodes: u64 = 21;
    let (mut ctl, mut ctl_decision, mut phys, mut total) = (vec![], vec![], vec![], vec![]);
    for seed in 0..episodes {
        let s = env.reset_to_runner(seed).unwrap();
        let r = env.references()[s.reference].clone();
        let timed = Timed {
            plant: s.plant,
            origin: Instant::now(),
            marks: Vec::with_capacity(4000),
            read_start: 0,
        };
        let mut io = SafetyLayer::new(timed, SafetySettings::a1(limit)).unwrap();
        let (mut state, mut obs) = (s.state, s.observation);
        let mut buf = [0.0; OBSERVATION_DIM];
        let mut p = SacOffsets::new(policy.clone());
        runner
            .run(&r, &mut io, &mut state, &mut obs, &mut buf, &mut p)
            .unwrap();
        if seed == 0 {
            continue; // warm-up
        }
        let steps = runner.settings().physics_steps_per_action;
        for (i, m) in io.inner().marks.iter().enumerate() {
            let c = (m[1] - m[0]) as f64 * 1e-3;
            let decision = i < r.flight_start_index && i % steps == 0;
            if decision {
                ctl_decision.push(c);
            }
            ctl.push(c);
            phys.push((m[2] - m[1]) as f64 * 1e-3);
            total.push((m[2] - m[0]) as f64 * 1e-3);
        }
    }
    // The inference alone, for reference (same buffers as in the loop).
    let mut p = SacOffsets::new(policy.clone());
    let obs = vec![0.1; OBSERVATION_DIM];
    let mut a = [0.0; 12];
    let mut inf = Vec::new();
    for _ in 0..2000 {
        let t0 = Instant::now();
        jump_runner::OffsetPolicy::act(&mut p, &obs, &mut a).unwrap();
        inf.push(t0.elapsed().as_nanos() as f64 * 1e-3);
    }
    let over = |v: &[f64]| v.iter().filter(|&&x| x > 1000.0).count();
    println!(
        "tick latency over {} jumps ({} ticks, {} with a decision), microseconds:",
        episodes - 1,
        ctl.len(),
        ctl_decision.len()
    );
    println!(
        "{:<44} {:>8} {:>8} {:>8} {:>10}",
        "part", "p50", "p99", "max", "> 1 ms"
    );
    for (name, v) in [
        ("controller side, every tick", &ctl),
        ("controller side, ticks with a decision", &ctl_decision),
        ("policy inference alone", &inf),
        ("MuJoCo step (not on a robot)", &phys),
        ("whole simulated tick", &total),
    ] {
        let [p50, p99, max] = percentiles(v.clone());
        println!(
            "{name:<44} {p50:>8.1} {p99:>8.1} {max:>8.1} {:>10}",
            over(v)
        );
    }
}
