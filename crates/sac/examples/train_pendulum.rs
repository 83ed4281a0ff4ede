//! Trains SAC on Pendulum-v1 and prints the deterministic evaluation return per seed.
//!
//! `cargo run --release -p sac --example train_pendulum -- [--steps 20000] [--seeds 0,1,2]
//! [--preset paper|sb3] [--threads 1] [--out /tmp/sac-pendulum]`
//!
//! `paper` is the Table II configuration (2 x 512 tanh, batch 64, 1000 random steps); `sb3` is
//! Stable-Baselines3's SAC defaults (2 x 256 ReLU, batch 256, 100 random steps).
#![allow(clippy::print_stdout, missing_docs)]

use sac::{Activation, Observer, Pendulum, Progress, SacSettings, TrainSettings, Trainer};

struct Print;
impl Observer for Print {
    fn on_progress(&mut self, p: &Progress) {
        println!(
            "  step {:>6} episodes {:>4} updates {:>6} mean return {:>9.1} updates/s {:>6.1}",
            p.env_steps,
            p.episodes,
            p.updates,
            p.mean_return.unwrap_or(f64::NAN),
            p.updates_per_s
        );
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let arg = |name: &str| {
        args.iter()
            .position(|a| a == name)
            .and_then(|i| args.get(i + 1))
    };
    let steps: u64 = arg("--steps").map_or(Ok(20_000), |s| s.parse())?;
    let threads: usize = arg("--threads").map_or(Ok(1), |s| s.parse())?;
    let seeds: Vec<u64> = arg("--seeds")
        .map_or("0,1,2", String::as_str)
        .split(',')
        .map(str::parse)
        .collect::<Result<_, _>>()?;
    let preset = arg("--preset").map_or("paper", String::as_str).to_owned();
    let out = arg("--out")
        .map_or("/tmp/sac-pendulum", String::as_str)
        .to_owned();
    let mut sac = SacSettings {
        threads,
        ..SacSettings::default()
    };
    if preset == "sb3" {
        sac.hidden_sizes = vec![256, 256];
        sac.activation = Activation::Relu;
        sac.batch_size = 256;
        sac.learning_starts = 100;
    }
    let train = TrainSettings {
        total_steps: steps,
        eval_every_steps: 5000,
        eval_episodes: 10,
        checkpoint_every_steps: 0,
        save_replay_buffer: false,
        progress_every_steps: 2000,
        log_losses_every_updates: 500,
        mean_return_window: 10,
        num_envs: 1,
    };
    let mut finals = Vec::new();
    for &seed in &seeds {
        println!("seed {seed} preset {preset}");
        let dir = format!("{out}/{preset}-seed{seed}");
        let mut t = Trainer::new(&sac, &train, Pendulum::new(), seed, &dir)?;
        let s = t.run(&mut Print)?;
        let ev = s.final_eval.ok_or("no evaluation")?;
        println!(
            "seed {seed}: deterministic return over {} episodes {:.1} (std {:.1}) after {} steps, {:.0} s",
            ev.episodes, ev.mean_return, ev.std_return, s.env_steps, s.wall_s
        );
        finals.push(ev.mean_return);
    }
    let passed = finals.iter().filter(|&&r| r > -200.0).count();
    println!(
        "RESULT preset {preset}: returns {finals:.1?}; {passed} of {} seeds better than -200",
        finals.len()
    );
    Ok(())
}
