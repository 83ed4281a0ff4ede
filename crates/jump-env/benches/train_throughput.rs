//! Training throughput on the jump env with one environment and with two stepped in parallel
//! (`TrainSettings::num_envs`): environment steps per second of wall time of a whole `Trainer`
//! run (resets, the controller, MuJoCo, the policy, the replay buffer and the updates), under
//! 0-10 cm blocks with low gains and the network and update rate of
//! `configs/blocks-10cm-low-fast.toml` (2 x 256, one update per 4 steps).
//!
//! The two configurations alternate, `--repeats` times each; the report gives each one's median
//! steps/s and the median of the per-repeat ratios, so a slow drift of the host cancels. The
//! runs write to a temporary folder with no checkpoints and no evaluations.
//!
//! `cargo bench -p jump-env --bench train_throughput [-- --steps 9000 --repeats 3]` (needs
//! libmujoco on LD_LIBRARY_PATH). Two cores are what the second environment needs; on a busy
//! host the ratio shrinks toward 1.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::print_stdout)]

use std::time::Instant;

use jump_control::ControllerSettings;
use jump_env::NoisePreset;
use sac::{SacSettings, TrainSettings, Trainer};
#[path = "../tests/common/mod.rs"]
mod common;

fn arg(name: &str, default: u64) -> u64 {
    let args: Vec<String> = std::env::args().collect();
    args.iter()
        .position(|a| a == name)
        .and_then(|i| args.get(i + 1))
        .map_or(default, |v| v.parse().expect("a whole number"))
}

/// Seconds of one training run of `steps` steps on `num_envs` environments.
fn run(steps: u64, num_envs: usize, seed: u64) -> f64 {
    let sac = SacSettings {
        hidden_sizes: vec![256, 256],
        train_freq: 4,
        ..SacSettings::default()
    };
    let train = TrainSettings {
        total_steps: steps,
        eval_every_steps: 0,
        eval_episodes: 1,
        checkpoint_every_steps: 0,
        save_replay_buffer: false,
        num_envs,
        ..TrainSettings::default()
    };
    let envs = (0..num_envs)
        .map(|_| common::env(NoisePreset::Blocks10cm, ControllerSettings::low_gains()))
        .collect();
    let dir = tempfile::tempdir().unwrap();
    let mut t = Trainer::with_envs(&sac, &train, envs, seed, dir.path()).unwrap();
    let t0 = Instant::now();
    let s = t.run(&mut ()).unwrap();
    assert_eq!(s.env_steps, steps);
    t0.elapsed().as_secs_f64()
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let steps = arg("--steps", 9000);
    let repeats = arg("--repeats", 3).max(1);
    let (mut one, mut two, mut ratio) = (Vec::new(), Vec::new(), Vec::new());
    for r in 0..repeats {
        let a = run(steps, 1, r);
        let b = run(steps, 2, r);
        println!(
            "repeat {r}: 1 env {:.0} steps/s, 2 envs {:.0} steps/s",
            steps as f64 / a,
            steps as f64 / b
        );
        one.push(steps as f64 / a);
        two.push(steps as f64 / b);
        ratio.push(a / b);
    }
    println!(
        "{steps} steps, {repeats} repeats, medians: 1 env {:.0} steps/s, 2 envs {:.0} steps/s, \
         ratio {:.2}x",
        median(one),
        median(two),
        median(ratio)
    );
}
