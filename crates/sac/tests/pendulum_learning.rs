//! Slow learning check on Pendulum-v1 (about 3-6 minutes per seed on a 2-core machine).
//!
//! Run with:
//! `cargo test --release -p sac --test pendulum_learning -- --ignored --nocapture`
#![allow(clippy::unwrap_used, clippy::print_stdout, missing_docs)]

use sac::{Pendulum, SacSettings, TrainSettings, Trainer};

#[test]
#[ignore = "slow: trains 3 x 20,000 steps; see the file header for the command"]
fn learns_pendulum_on_two_of_three_seeds() {
    let train = TrainSettings {
        total_steps: 20_000,
        eval_every_steps: 0,
        eval_episodes: 10,
        checkpoint_every_steps: 0,
        save_replay_buffer: false,
        ..TrainSettings::default()
    };
    let mut returns = Vec::new();
    for seed in 0..3 {
        let dir = tempfile::tempdir().unwrap();
        let mut t = Trainer::new(
            &SacSettings::default(),
            &train,
            Pendulum::new(),
            seed,
            dir.path(),
        )
        .unwrap();
        let s = t.run(&mut ()).unwrap();
        let r = s.final_eval.unwrap().mean_return;
        println!("seed {seed}: mean deterministic return over 10 episodes {r:.1}");
        returns.push(r);
    }
    let passed = returns.iter().filter(|&&r| r > -200.0).count();
    assert!(
        passed >= 2,
        "returns {returns:?}: only {passed} of 3 seeds better than -200"
    );
}
