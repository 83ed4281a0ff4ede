//! How much can the foot-offset action space recover under blocks, at best? For each episode
//! seed (its jump, blocks and masses fixed by the seed), the cross-entropy method searches the
//! best offsets that are *constant over the episode* (12 numbers, within the env's offset bound),
//! with the episode's own reward as the score: an oracle that knows the outcome of every try, not
//! a policy. If even these reach little, the action space (or its bound) limits the learned
//! policy; if they reach much, the learning does.
//!
//! `cargo run --release -p jump-env --example offset_search -- DIR NOISE EPISODES [MAX_OFFSET_M]
//! [POPULATION] [ITERATIONS] [SEGMENTS SEGMENT_STEPS]`, e.g. `... -- assets/trajectories
//! blocks-10cm 20 0.05 16 4`. With `SEGMENTS` > 1 the offsets are piecewise constant instead:
//! `SEGMENTS` sets of 12, each held for `SEGMENT_STEPS` env steps (20 ms each at the default
//! 50 Hz), the last one to the end of the episode: the oracle of a policy that decides a few
//! times per jump.
//! `--map damped-inverse` (anywhere in the arguments) searches with that joint-offset map
//! instead of the default transpose.
//! Deterministic: the search's random numbers come from a fixed seed per episode.
#![allow(clippy::print_stdout, clippy::unwrap_used, clippy::expect_used)]

use jump_env::{ACTION_DIM, EnvSettings, JumpEnv, NoisePreset, load_library};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use sac::Env;

/// One episode with the offsets `plan`: `ACTION_DIM` numbers per segment of `segment_steps`
/// env steps (the last segment holds to the end); a single segment is constant offsets.
fn episode_reward(env: &mut JumpEnv, seed: u64, plan: &[f64], segment_steps: usize) -> f64 {
    env.reset(seed).unwrap();
    let segments = plan.len() / ACTION_DIM;
    for step in 0.. {
        let k = (step / segment_steps.max(1)).min(segments - 1);
        let s = env
            .step(&plan[k * ACTION_DIM..(k + 1) * ACTION_DIM])
            .unwrap();
        if s.terminated || s.truncated {
            return s.reward;
        }
    }
    unreachable!()
}

fn main() {
    let mut args: Vec<String> = std::env::args().skip(1).collect();
    let mut map = jump_control::JointOffsetMap::Transpose;
    if let Some(i) = args.iter().position(|a| a == "--map") {
        map = match args.get(i + 1).map(String::as_str) {
            Some("transpose") => jump_control::JointOffsetMap::Transpose,
            Some("damped-inverse") => jump_control::JointOffsetMap::DampedInverse,
            Some("none") => jump_control::JointOffsetMap::None,
            other => panic!("--map takes transpose, damped-inverse or none, not {other:?}"),
        };
        args.drain(i..i + 2);
    }
    let robot = a1_model::Robot::a1();
    let refs = load_library(&robot, std::path::Path::new(&args[0]), 1e-6).unwrap();
    let preset: NoisePreset = args[1].parse().unwrap();
    let episodes: u64 = args[2].parse().unwrap();
    let arg = |i: usize, d: f64| args.get(i).and_then(|a| a.parse().ok()).unwrap_or(d);
    let mut settings = EnvSettings::default();
    settings.noise = preset.settings();
    settings.controller.max_offset_m = arg(3, settings.controller.max_offset_m);
    settings.controller.joint_offset_map = map;
    let population = arg(4, 16.0) as usize;
    let iterations = arg(5, 4.0) as usize;
    let elite = (population / 4).max(1);
    let segments = (arg(6, 1.0) as usize).max(1);
    let segment_steps = arg(7, 10.0) as usize;
    let dim = segments * ACTION_DIM;
    let mut env = JumpEnv::new(settings, refs).unwrap();
    let (mut sum0, mut sum_best) = (0.0, 0.0);
    let (mut flips0, mut flips_best, mut good0, mut good_best) = (0, 0, 0, 0);
    println!(
        "seed reference zero_offsets best_found ({segments} segment(s) of {segment_steps} steps)"
    );
    for seed in 0..episodes {
        let zero = episode_reward(&mut env, seed, &[0.0; ACTION_DIM], segment_steps);
        let reference = env
            .last_report()
            .map(|r| r.reference.clone())
            .unwrap_or_default();
        let mut rng = ChaCha8Rng::seed_from_u64(0x5eed ^ seed);
        let mut mean = vec![0.0; dim];
        let mut sd = vec![0.5; dim];
        let mut best = (zero, vec![0.0; dim]);
        for _ in 0..iterations {
            let mut scored: Vec<(f64, Vec<f64>)> = (0..population)
                .map(|_| {
                    let a: Vec<f64> = (0..dim)
                        .map(|i| {
                            // Box-Muller
                            let (u1, u2): (f64, f64) = (rng.random(), rng.random());
                            let n = (-2.0 * (1.0 - u1).ln()).sqrt()
                                * (std::f64::consts::TAU * u2).cos();
                            (mean[i] + sd[i] * n).clamp(-1.0, 1.0)
                        })
                        .collect();
                    (episode_reward(&mut env, seed, &a, segment_steps), a)
                })
                .collect();
            scored.sort_by(|a, b| b.0.total_cmp(&a.0));
            if scored[0].0 > best.0 {
                best = scored[0].clone();
            }
            for i in 0..dim {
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
        "mean: zero offsets {:.1} (below -200: {flips0}, above 50: {good0}), best found {:.1} \
         (below -200: {flips_best}, above 50: {good_best}); {} episodes per seed, {segments} \
         segment(s)",
        sum0 / n,
        sum_best / n,
        1 + population * iterations
    );
}
