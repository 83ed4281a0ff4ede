//! What does exploration alone cost? Episodes whose foot offsets are drawn afresh at every policy
//! step from a zero-mean Gaussian of spread `SIGMA_M` (clipped to the offset bound), as an
//! exploring SAC policy centred on the feed-forward controller would send them, under a chosen
//! joint-offset map. If this noise already wrecks the jumps, the critic never sees a good
//! outcome to learn from.
//!
//! `cargo run --release -p jump-env --example exploration_noise -- DIR NOISE EPISODES SIGMA_M
//! [MAP] [MAX_OFFSET_M]`, e.g. `... -- assets/trajectories ideal 100 0.0045 damped-inverse`.
//! MAP is `transpose` (default), `damped-inverse` or `none`. Deterministic: episode `k` uses seed
//! `k` and its offsets come from a generator seeded with `k`.
#![allow(clippy::print_stdout, clippy::unwrap_used, clippy::expect_used)]

use jump_control::JointOffsetMap;
use jump_env::{ACTION_DIM, EnvSettings, JumpEnv, NoisePreset, load_library};
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use sac::Env;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let robot = a1_model::Robot::a1();
    let refs = load_library(&robot, std::path::Path::new(&args[0]), 1e-6).unwrap();
    let preset: NoisePreset = args[1].parse().unwrap();
    let episodes: u64 = args[2].parse().unwrap();
    let sigma_m: f64 = args[3].parse().unwrap();
    let map: JointOffsetMap = match args.get(4).map(String::as_str) {
        None | Some("transpose") => JointOffsetMap::Transpose,
        Some("damped-inverse") => JointOffsetMap::DampedInverse,
        Some("none") => JointOffsetMap::None,
        Some(other) => panic!("unknown map {other}"),
    };
    let mut settings = EnvSettings::default();
    settings.noise = preset.settings();
    settings.controller.joint_offset_map = map;
    if let Some(b) = args.get(5) {
        settings.controller.max_offset_m = b.parse().unwrap();
    }
    let bound = settings.controller.max_offset_m;
    let mut env = JumpEnv::new(settings, refs).unwrap();
    let (mut sum, mut sum_hold, mut landed, mut flips, mut above50) = (0.0, 0.0, 0, 0, 0);
    for seed in 0..episodes {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        env.reset(seed).unwrap();
        loop {
            let a: Vec<f64> = (0..ACTION_DIM)
                .map(|_| {
                    let (u1, u2): (f64, f64) = (rng.random(), rng.random());
                    let n = (-2.0 * (1.0 - u1).ln()).sqrt() * (std::f64::consts::TAU * u2).cos();
                    (sigma_m * n / bound).clamp(-1.0, 1.0)
                })
                .collect();
            let s = env.step(&a).unwrap();
            if s.terminated || s.truncated {
                break;
            }
        }
        let r = env.last_report().unwrap();
        sum += r.reward;
        sum_hold += r.post_hold_score;
        landed += usize::from(r.landed);
        flips += usize::from(r.flipped);
        above50 += usize::from(r.reward > 50.0);
    }
    let n = episodes as f64;
    println!(
        "{} episodes, noise {}, per-step offsets sigma {sigma_m} m, map {map:?}: reward {:.1}, \
         after the hold {:.1}, landed {landed}, flips {flips}, reward above 50: {above50}",
        episodes,
        preset.name(),
        sum / n,
        sum_hold / n
    );
}
