//! The loop a robot runs (`JumpRunner::run`: read the state, infer in the tick a decision is
//! due, control, limit, write) on the MuJoCo back end is the env's episode: the same seed gives
//! the same final state bit for bit, with the trained policy and with the feed-forward
//! baseline, also through the safety layer. After the start, the loop allocates nothing: a
//! counting global allocator sees no allocation in a whole jump (policy inference included).
#![allow(clippy::unwrap_used, clippy::expect_used, unsafe_code)]

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use jump_control::ControllerSettings;
use jump_env::{JumpEnv, NoisePreset, OBSERVATION_DIM, RunnerStart, SimPlant};
use jump_runner::{OffsetPolicy, RunOutcome, SacOffsets, SafetyLayer, SafetySettings, ZeroOffsets};

/// Counts the allocations of the threads that ask for it; forwards everything to `System`.
struct Counting;

thread_local! {
    static COUNTING: Cell<bool> = const { Cell::new(false) };
    static COUNT: Cell<u64> = const { Cell::new(0) };
}

// SAFETY: forwards every call unchanged to the system allocator; the bookkeeping touches only
// const-initialized thread-locals, which never allocate.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        if COUNTING.with(Cell::get) {
            COUNT.with(|c| c.set(c.get() + 1));
        }
        // SAFETY: the caller's contract is passed on unchanged.
        unsafe { System.alloc(layout) }
    }
    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        // SAFETY: as above.
        unsafe { System.dealloc(ptr, layout) }
    }
    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        if COUNTING.with(Cell::get) {
            COUNT.with(|c| c.set(c.get() + 1));
        }
        // SAFETY: as above.
        unsafe { System.realloc(ptr, layout, new_size) }
    }
}

#[global_allocator]
static ALLOC: Counting = Counting;

/// Allocations made by `f` on this thread.
fn allocations<T>(f: impl FnOnce() -> T) -> (T, u64) {
    COUNT.with(|c| c.set(0));
    COUNTING.with(|c| c.set(true));
    let out = f();
    COUNTING.with(|c| c.set(false));
    (out, COUNT.with(Cell::get))
}

mod common;
use common::root;

fn env(gains: ControllerSettings) -> JumpEnv {
    common::env(NoisePreset::Blocks10cm, gains)
}

fn low_policy() -> sac::Policy {
    sac::Policy::load(&root().join("assets/policies/blocks-10cm-low.sacp")).unwrap()
}

/// The env's episode for `seed` with `policy`: its final state and decisions.
fn env_episode(
    env: &mut JumpEnv,
    seed: u64,
    policy: Option<&sac::Policy>,
) -> (a1_model::RobotState, usize) {
    let mut obs = env.reset_episode(seed).unwrap();
    loop {
        let a = policy.map_or_else(|| vec![0.0; 12], |p| p.act(&obs).unwrap());
        let s = env.step_episode(&a).unwrap();
        if s.terminated {
            break;
        }
        obs = s.obs;
    }
    let report = env.last_report().unwrap();
    (env.robot_state().unwrap().clone(), report.policy_steps)
}

/// The robot's loop on the same start: `JumpRunner::run` on the env's settled plant.
fn robot_loop<P: OffsetPolicy>(
    env: &mut JumpEnv,
    seed: u64,
    policy: &mut P,
    safety: bool,
) -> (a1_model::RobotState, RunOutcome) {
    let RunnerStart {
        plant,
        mut state,
        mut observation,
        reference,
    } = env.reset_to_runner(seed).unwrap();
    let runner = env.runner().clone();
    let r = env.references()[reference].clone();
    let mut buf = [0.0; OBSERVATION_DIM];
    let outcome = if safety {
        let limit = runner.controller().motors().torque_limit_nm();
        let mut io = SafetyLayer::new(plant, SafetySettings::a1(limit)).unwrap();
        let o = runner
            .run(&r, &mut io, &mut state, &mut observation, &mut buf, policy)
            .unwrap();
        assert_eq!(io.fault(), None);
        o
    } else {
        let mut io: SimPlant = plant;
        runner
            .run(&r, &mut io, &mut state, &mut observation, &mut buf, policy)
            .unwrap()
    };
    (state, outcome)
}

#[test]
fn the_robot_loop_is_the_env_episode_bit_for_bit() {
    let policy = low_policy();
    let mut e = env(ControllerSettings::low_gains());
    for seed in [3, 8] {
        let (want, steps) = env_episode(&mut e, seed, Some(&policy));
        for safety in [false, true] {
            let (got, outcome) =
                robot_loop(&mut e, seed, &mut SacOffsets::new(policy.clone()), safety);
            assert_eq!(outcome.unstable_in, None);
            assert_eq!(outcome.policy_steps, steps, "seed {seed}");
            // The env reads the state after each tick, the loop before the next: the same.
            assert_eq!(got, want, "seed {seed}, safety layer {safety}");
        }
    }
    let mut e = env(ControllerSettings::high_gains());
    let (want, _) = env_episode(&mut e, 4, None);
    let (got, _) = robot_loop(&mut e, 4, &mut ZeroOffsets, false);
    assert_eq!(got, want);
}

#[test]
fn a_whole_jump_of_the_robot_loop_allocates_nothing() {
    let mut e = env(ControllerSettings::low_gains());
    let RunnerStart {
        plant,
        mut state,
        mut observation,
        reference,
    } = e.reset_to_runner(5).unwrap();
    let runner = e.runner().clone();
    let r = e.references()[reference].clone();
    let limit = runner.controller().motors().torque_limit_nm();
    let mut io = SafetyLayer::new(plant, SafetySettings::a1(limit)).unwrap();
    let mut policy = SacOffsets::new(low_policy());
    let mut buf = [0.0; OBSERVATION_DIM];
    let (outcome, count) = allocations(|| {
        runner
            .run(
                &r,
                &mut io,
                &mut state,
                &mut observation,
                &mut buf,
                &mut policy,
            )
            .unwrap()
    });
    assert!(
        outcome.ticks > 1500 && outcome.policy_steps > 10,
        "{outcome:?}"
    );
    assert_eq!(count, 0, "allocations in {} ticks", outcome.ticks);
    // The counter does count: the env's own API allocates (its observation is a Vec).
    let (_, env_count) = allocations(|| e.reset_episode(5).unwrap());
    assert!(env_count > 0);
}
