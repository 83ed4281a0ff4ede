//! Training on several environments stepped in parallel (`TrainSettings::num_envs`): the same
//! seed gives the same run, a resume continues exactly, the evaluation does not depend on the
//! count, every episode seed is used once, and a wrong count is refused by name.
#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

use std::path::Path;

use sac::{
    CHECKPOINT_FILE, Env, Error, Observer, Pendulum, SacSettings, Step, TrainSettings, Trainer,
};

/// Pendulum whose episodes end after a length drawn from the reset seed (20-119 steps), so
/// parallel environments finish their episodes in different rounds.
struct Ragged {
    inner: Pendulum,
    len: u64,
    t: u64,
}

impl Ragged {
    fn new() -> Self {
        Self {
            inner: Pendulum::new(),
            len: 0,
            t: 0,
        }
    }
}

impl Env for Ragged {
    type Error = std::convert::Infallible;
    fn observation_dim(&self) -> usize {
        self.inner.observation_dim()
    }
    fn action_dim(&self) -> usize {
        self.inner.action_dim()
    }
    fn reset(&mut self, seed: u64) -> Result<Vec<f64>, Self::Error> {
        self.len = 20 + seed % 100;
        self.t = 0;
        self.inner.reset(seed)
    }
    fn step(&mut self, action: &[f64]) -> Result<Step, Self::Error> {
        let mut s = self.inner.step(action)?;
        self.t += 1;
        s.truncated |= self.t >= self.len;
        Ok(s)
    }
}

fn sac() -> SacSettings {
    SacSettings {
        hidden_sizes: vec![16, 16],
        learning_starts: 60,
        batch_size: 16,
        normalize_observations: true,
        episode_noise: true,
        ..SacSettings::default()
    }
}

fn train(total: u64, num_envs: usize) -> TrainSettings {
    TrainSettings {
        total_steps: total,
        eval_every_steps: 250,
        eval_episodes: 3,
        checkpoint_every_steps: 300,
        save_replay_buffer: true,
        progress_every_steps: 100,
        log_losses_every_updates: 50,
        mean_return_window: 5,
        num_envs,
    }
}

fn envs(n: usize) -> Vec<Ragged> {
    (0..n).map(|_| Ragged::new()).collect()
}

fn read(dir: &Path, name: &str) -> Vec<u8> {
    std::fs::read(dir.join(name)).unwrap()
}

/// Copies each periodic checkpoint aside.
struct KeepCheckpoints(Vec<(u64, std::path::PathBuf)>);

impl Observer for KeepCheckpoints {
    fn on_checkpoint(&mut self, step: u64, path: &Path) {
        let copy = path.with_extension(format!("sac.{step}"));
        std::fs::copy(path, &copy).unwrap();
        self.0.push((step, copy));
    }
}

#[test]
fn three_envs_same_seed_same_run_and_exact_total() {
    let tmp = tempfile::tempdir().unwrap();
    let (a, b) = (tmp.path().join("a"), tmp.path().join("b"));
    for dir in [&a, &b] {
        let mut t = Trainer::with_envs(&sac(), &train(1001, 3), envs(3), 5, dir).unwrap();
        let s = t.run(&mut ()).unwrap();
        // The last round steps only the environments the budget has room for.
        assert_eq!(s.env_steps, 1001);
        assert!(s.episodes >= 10, "{} episodes", s.episodes);
    }
    for name in [CHECKPOINT_FILE, "episodes.csv", "losses.csv", "eval.csv"] {
        assert!(read(&a, name) == read(&b, name), "{name} differs");
    }
    // One environment gives another run (its updates fall inside the episodes).
    let c = tmp.path().join("c");
    Trainer::with_envs(&sac(), &train(1001, 1), envs(1), 5, &c)
        .unwrap()
        .run(&mut ())
        .unwrap();
    assert!(read(&a, "episodes.csv") != read(&c, "episodes.csv"));
}

#[test]
fn every_episode_index_once_and_steps_in_order() {
    let tmp = tempfile::tempdir().unwrap();
    let mut t = Trainer::with_envs(&sac(), &train(2000, 3), envs(3), 9, tmp.path()).unwrap();
    let s = t.run(&mut ()).unwrap();
    let text = String::from_utf8(read(tmp.path(), "episodes.csv")).unwrap();
    let rows: Vec<Vec<u64>> = text
        .lines()
        .skip(1)
        .map(|l| {
            l.split(',')
                .map(|v| v.parse::<f64>().unwrap() as u64)
                .collect()
        })
        .collect();
    assert_eq!(rows.len() as u64, s.episodes);
    let steps: Vec<u64> = rows.iter().map(|r| r[0]).collect();
    assert!(
        steps.windows(2).all(|w| w[0] <= w[1]),
        "env_steps not in order"
    );
    // Rounds log their episodes in environment order: the indices are 0, 1, 2, ...
    let idx: Vec<u64> = rows.iter().map(|r| r[1]).collect();
    assert_eq!(idx, (0..s.episodes).collect::<Vec<_>>());
    // The step counts of the finished episodes add up to the steps done, minus those of the
    // episodes the end of the run cut off (at most 3 x 119).
    let done: u64 = rows.iter().map(|r| r[3]).sum();
    assert!(done <= 2000 && 2000 - done <= 3 * 119, "{done}");
    // Each episode's length is the one its seed asked for (20-119 steps): none was cut short
    // or run past its end by the round structure.
    assert!(rows.iter().all(|r| (20..120).contains(&r[3])));
}

#[test]
fn resume_after_kill_continues_exactly_with_two_envs() {
    let tmp = tempfile::tempdir().unwrap();
    let (dir_a, dir_b) = (tmp.path().join("a"), tmp.path().join("b"));
    let mut a = Trainer::with_envs(&sac(), &train(1200, 2), envs(2), 11, &dir_a).unwrap();
    let sa = a.run(&mut ()).unwrap();
    drop(a);
    let mut keep = KeepCheckpoints(Vec::new());
    let mut b = Trainer::with_envs(&sac(), &train(800, 2), envs(2), 11, &dir_b).unwrap();
    b.run(&mut keep).unwrap();
    drop(b);
    // The first periodic checkpoint falls at the end of the round that crosses 300.
    let (step, path) = keep.0[0].clone();
    assert!((300..300 + 2 * 119).contains(&step), "checkpoint at {step}");
    std::fs::copy(&path, dir_b.join(CHECKPOINT_FILE)).unwrap();
    let mut b = Trainer::resume_with_envs(&dir_b, envs(2), Some(&train(1200, 2))).unwrap();
    assert_eq!(b.env_steps(), step);
    let sb = b.run(&mut ()).unwrap();
    drop(b);
    assert_eq!((sa.env_steps, sa.updates), (sb.env_steps, sb.updates));
    for name in [CHECKPOINT_FILE, "episodes.csv", "losses.csv", "eval.csv"] {
        assert!(read(&dir_a, name) == read(&dir_b, name), "{name} differs");
    }
}

#[test]
fn evaluation_does_not_depend_on_the_env_count() {
    let tmp = tempfile::tempdir().unwrap();
    let mut records = Vec::new();
    for n in [1, 2, 4] {
        let dir = tmp.path().join(n.to_string());
        let mut t = Trainer::with_envs(&sac(), &train(300, n), envs(n), 3, &dir).unwrap();
        records.push(t.evaluate(7).unwrap());
    }
    assert!(records[0].mean_return < 0.0);
    assert_eq!(records[0], records[1]);
    assert_eq!(records[0], records[2]);
}

#[test]
fn wrong_env_count_and_absurd_counts_are_refused_by_name() {
    let tmp = tempfile::tempdir().unwrap();
    let e = Trainer::with_envs(&sac(), &train(100, 2), envs(3), 1, tmp.path()).unwrap_err();
    assert!(
        matches!(&e, Error::InvalidSetting { name: "num_envs", reason } if reason.contains('3')),
        "{e}"
    );
    let e = Trainer::new(&sac(), &train(100, 2), Ragged::new(), 1, tmp.path()).unwrap_err();
    assert!(
        matches!(
            e,
            Error::InvalidSetting {
                name: "num_envs",
                ..
            }
        ),
        "{e}"
    );
    for n in [0, sac::MAX_ENVS + 1] {
        let e = train(100, n).validate().unwrap_err();
        assert!(
            matches!(
                e,
                Error::InvalidSetting {
                    name: "num_envs",
                    ..
                }
            ),
            "{n}: {e}"
        );
    }
    let e = TrainSettings::from_toml_str("num_envs = 100000").unwrap_err();
    assert!(e.to_string().contains("num_envs"), "{e}");
    // A resume with another count than the settings' is refused too.
    let dir = tmp.path().join("r");
    Trainer::with_envs(&sac(), &train(100, 2), envs(2), 1, &dir)
        .unwrap()
        .run(&mut ())
        .unwrap();
    let e = Trainer::resume_with_envs(&dir, envs(1), None).unwrap_err();
    assert!(
        matches!(
            e,
            Error::InvalidSetting {
                name: "num_envs",
                ..
            }
        ),
        "{e}"
    );
}
