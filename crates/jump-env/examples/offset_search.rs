//! How much can the foot-offset action space recover under blocks, at best? For each episode
//! seed (its jump, blocks and masses fixed by the seed), the cross-entropy method searches the
//! best offsets that are *constant over the episode* (12 numbers, within the env's offset bound),
//! with the episode's own reward as the score: an oracle that knows the outcome of every try, not
//! a policy. If even these reach little, the action space (or its bound) limits the learned
//! policy; if they reach much, the learning does.
//!
//! `cargo run --release -p jump-env --example offset_search -- DIR NOISE EPISODES [MAX_OFFSET_M]
//! [POPULATION] [ITERATIONS]`, e.g. `... -- assets/trajectories blocks-10cm 20 0.05 16 4`.
//! Deterministic: the search's random numbers come from a fixed seed per episode.
#![allow(clippy::print_stdout, clippy::unwrap_used, clippy::expect_used)]

use jump_env::{ACTION_DIM, EnvSettings, JumpEnv, NoisePreset, load_library};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use sac::Env;

fn episode_reward(env: &mut JumpEnv, seed: u64, action: &[f64]) -> f64 {
    env.reset(seed).unwrap();
    loop {
        let s = env.step(action).unwrap();
        if s.terminated || s.truncated {
            return s.reward;
        }
    }
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let robot = a1_model::Robot::a1();
    let refs = load_library(&robot, std::path::Path::new(&args[0]), 1e-6).unwrap();
    let preset: NoisePreset = args[1].parse().unwrap();
    let episodes: u64 = args[2].parse().unwrap();
    let arg = |i: usize, d: f64| args.get(i).and_then(|a| a.parse().ok()).unwrap_or(d);
    let mut settings = EnvSettings::default();
    settings.noise = preset.settings();
    settings.controller.max_offset_m = arg(3, settings.controller.max_offset_m);
    let population = arg(4, 16.0) as usize;
    let iterations = arg(5, 4.0) as usize;
    let elite = (population / 4).max(1);
    let mut env = JumpEnv::new(settings, refs).unwrap();
    let (mut sum0, mut sum_best) = (0.0, 0.0);
    let (mut flips0, mut flips_best, mut good0, mut good_best) = (0, 0, 0, 0);
    println!("seed reference zero_offsets best_constant");
    for seed in 0..episodes {
        let zero = episode_reward(&mut env, seed, &[0.0; ACTION_DIM]);
        let reference = env
            .last_report()
            .map(|r| r.reference.clone())
            .unwrap_or_default();
        let mut rng = ChaCha8Rng::seed_from_u64(0x5eed ^ seed);
        let mut mean = [0.0; ACTION_DIM];
        let mut sd = [0.5; ACTION_DIM];
        let mut best = (zero, [0.0; ACTION_DIM]);
        for _ in 0..iterations {
            let mut scored: Vec<(f64, [f64; ACTION_DIM])> = (0..population)
                .map(|_| {
                    let a: [f64; ACTION_DIM] = std::array::from_fn(|i| {
                        // Box-Muller
                        let (u1, u2): (f64, f64) = (rng.random(), rng.random());
                        let n =
                            (-2.0 * (1.0 - u1).ln()).sqrt() * (std::f64::consts::TAU * u2).cos();
                        (mean[i] + sd[i] * n).clamp(-1.0, 1.0)
                    });
                    (episode_reward(&mut env, seed, &a), a)
                })
                .collect();
            scored.sort_by(|a, b| b.0.total_cmp(&a.0));
            if scored[0].0 > best.0 {
                best = scored[0];
            }
            for i in 0..ACTION_DIM {
                let m = scored[..elite].iter().map(|s| s.1[i]).sum::<f64>() / elite as f64;
                let v = scored[..elite]
                    .iter()
                    .map(|s| (s.1[i] - m).powi(2))
                    .sum::<f64>()
                    / elite as f64;
                mean[i] = m;
                sd[i] = v.sqrt().max(0.05);
            }
        }
        println!("{seed} {reference} {zero:.1} {:.1}", best.0);
        sum0 += zero;
        sum_best += best.0;
        flips0 += usize::from(zero < -200.0);
        flips_best += usize::from(best.0 < -200.0);
        good0 += usize::from(zero > 50.0);
        good_best += usize::from(best.0 > 50.0);
    }
    let n = episodes as f64;
    println!(
        "mean: zero offsets {:.1} (below -200: {flips0}, above 50: {good0}), best constant {:.1} \
         (below -200: {flips_best}, above 50: {good_best}); {} episodes per seed",
        sum0 / n,
        sum_best / n,
        1 + population * iterations
    );
}
