//! A run folder has one writer: the lock, what a fresh run removes, what a resume repairs, the
//! marking of failed episodes, and the memory check of the replay buffer.
#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

use std::path::Path;

use sac::{
    CHECKPOINT_FILE, Env, Error, POLICY_FILE, Pendulum, Policy, SacSettings, Step, TrainSettings,
    Trainer,
};

fn small() -> SacSettings {
    SacSettings {
        hidden_sizes: vec![16, 16],
        learning_starts: 50,
        batch_size: 16,
        ..SacSettings::default()
    }
}

fn loop_settings(total: u64) -> TrainSettings {
    TrainSettings {
        total_steps: total,
        eval_every_steps: 0,
        eval_episodes: 1,
        checkpoint_every_steps: 200,
        save_replay_buffer: true,
        progress_every_steps: 100,
        log_losses_every_updates: 50,
        mean_return_window: 5,
        num_envs: 1,
    }
}

/// A finished Pendulum run of `steps` steps in `dir` (its trainer dropped, the lock released).
fn finished_run(dir: &Path, seed: u64, steps: u64) {
    let mut t = Trainer::new(&small(), &loop_settings(steps), Pendulum::new(), seed, dir).unwrap();
    t.run(&mut ()).unwrap();
}

fn names(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    v.sort();
    v
}

#[test]
fn a_second_trainer_on_a_folder_in_use_is_refused_and_the_first_run_is_untouched() {
    let tmp = tempfile::tempdir().unwrap();
    let mut first = Trainer::new(
        &small(),
        &loop_settings(400),
        Pendulum::new(),
        1,
        tmp.path(),
    )
    .unwrap();
    first.run(&mut ()).unwrap();
    let episodes = std::fs::read_to_string(tmp.path().join("episodes.csv")).unwrap();
    let checkpoint = std::fs::read(tmp.path().join(CHECKPOINT_FILE)).unwrap();

    let e = Trainer::new(
        &small(),
        &loop_settings(400),
        Pendulum::new(),
        2,
        tmp.path(),
    )
    .unwrap_err();
    assert!(matches!(e, Error::RunFolderLock(_)), "{e}");
    let msg = e.to_string();
    assert!(
        msg.contains("in use by another process")
            && msg.contains(&format!("pid {}", std::process::id())),
        "{msg}"
    );
    let e = Trainer::resume(tmp.path(), Pendulum::new(), None).unwrap_err();
    assert!(matches!(e, Error::RunFolderLock(_)), "{e}");
    // the refused trainers wrote nothing
    assert_eq!(
        std::fs::read_to_string(tmp.path().join("episodes.csv")).unwrap(),
        episodes
    );
    assert_eq!(
        std::fs::read(tmp.path().join(CHECKPOINT_FILE)).unwrap(),
        checkpoint
    );
    drop(first);
    let resumed = Trainer::resume(tmp.path(), Pendulum::new(), None).unwrap();
    assert_eq!(resumed.env_steps(), 400);
}

#[test]
fn a_fresh_run_removes_the_previous_runs_checkpoint_and_policy() {
    let tmp = tempfile::tempdir().unwrap();
    finished_run(tmp.path(), 1, 400);
    assert!(tmp.path().join(CHECKPOINT_FILE).exists());
    let fresh = Trainer::new(
        &small(),
        &loop_settings(400),
        Pendulum::new(),
        2,
        tmp.path(),
    )
    .unwrap();
    assert!(!tmp.path().join(CHECKPOINT_FILE).exists());
    assert!(!tmp.path().join(POLICY_FILE).exists());
    drop(fresh);
    let e = Trainer::resume(tmp.path(), Pendulum::new(), None).unwrap_err();
    assert!(matches!(e, Error::NoCheckpoint { .. }), "{e}");
}

#[test]
fn resuming_removes_leftover_temporaries_and_brings_the_policy_up_to_the_checkpoint() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path();
    // A policy from another agent stands for the export a kill left one checkpoint behind.
    finished_run(dir, 9, 200);
    let stale_policy = std::fs::read(dir.join(POLICY_FILE)).unwrap();
    finished_run(dir, 1, 400);
    std::fs::write(dir.join(POLICY_FILE), &stale_policy).unwrap();
    // what killed writers leave: the per-process temporary and the old fixed name
    std::fs::write(dir.join(".checkpoint.sac.tmp-4000001"), vec![0u8; 4096]).unwrap();
    std::fs::write(dir.join("checkpoint.sac.tmp"), vec![0u8; 4096]).unwrap();

    let resumed = Trainer::resume(dir, Pendulum::new(), None).unwrap();
    assert_eq!(
        names(dir),
        [
            ".lock",
            CHECKPOINT_FILE,
            "episodes.csv",
            "eval.csv",
            "losses.csv",
            POLICY_FILE
        ]
    );
    let policy = Policy::load(&dir.join(POLICY_FILE)).unwrap();
    // the file records the environment it was trained for
    assert_eq!(policy.env_id(), "pendulum");
    assert_eq!(policy, resumed.agent().policy().with_env_id("pendulum"));
    assert_ne!(std::fs::read(dir.join(POLICY_FILE)).unwrap(), stale_policy);
}

/// Pendulum whose simulation "fails" on every third episode's 50th step.
struct Flaky {
    inner: Pendulum,
    episode: u64,
    t: u64,
}
impl Env for Flaky {
    type Error = std::convert::Infallible;
    fn observation_dim(&self) -> usize {
        3
    }
    fn action_dim(&self) -> usize {
        1
    }
    fn reset(&mut self, seed: u64) -> Result<Vec<f64>, Self::Error> {
        self.episode += 1;
        self.t = 0;
        self.inner.reset(seed)
    }
    fn step(&mut self, action: &[f64]) -> Result<Step, Self::Error> {
        let mut s = self.inner.step(action)?;
        self.t += 1;
        if self.episode.is_multiple_of(3) && self.t == 50 {
            s.failed = true;
            s.terminated = true;
        }
        Ok(s)
    }
}

#[test]
fn episodes_the_environment_failed_are_marked_and_counted() {
    let tmp = tempfile::tempdir().unwrap();
    let env = Flaky {
        inner: Pendulum::new(),
        episode: 0,
        t: 0,
    };
    let mut t = Trainer::new(&small(), &loop_settings(1000), env, 1, tmp.path()).unwrap();
    let summary = t.run(&mut ()).unwrap();
    let text = std::fs::read_to_string(tmp.path().join("episodes.csv")).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next(),
        Some("env_steps,episode,return,length,terminated,failed")
    );
    let failed: Vec<(u64, u64)> = lines
        .filter(|l| l.ends_with(",1"))
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            (f[1].parse().unwrap(), f[3].parse().unwrap())
        })
        .collect();
    // episodes 2 and 5 (0-based; the 3rd and 6th resets) fail at their 50th step
    assert_eq!(failed, [(2, 50), (5, 50)]);
    assert_eq!(summary.failed_episodes, 2);
}

#[test]
fn a_resumed_run_adds_the_failed_column_to_an_older_episode_log() {
    let tmp = tempfile::tempdir().unwrap();
    finished_run(tmp.path(), 1, 400);
    let path = tmp.path().join("episodes.csv");
    let text = std::fs::read_to_string(&path).unwrap();
    let older: String = text
        .lines()
        .map(|l| format!("{}\n", l.rsplit_once(',').unwrap().0))
        .collect();
    std::fs::write(&path, &older).unwrap();
    let mut r = Trainer::resume(tmp.path(), Pendulum::new(), Some(&loop_settings(600))).unwrap();
    r.run(&mut ()).unwrap();
    let now = std::fs::read_to_string(&path).unwrap();
    assert!(
        now.starts_with(&text),
        "the migrated rows are the original ones"
    );
    assert_eq!(now.lines().count(), 1 + 3);
    assert!(now.lines().all(|l| l.split(',').count() == 6), "{now}");
}

/// Observations of 1000 values: a buffer of 100 million transitions would need about 750 GiB.
struct Wide;
impl Env for Wide {
    type Error = std::convert::Infallible;
    fn observation_dim(&self) -> usize {
        1000
    }
    fn action_dim(&self) -> usize {
        1
    }
    fn reset(&mut self, _seed: u64) -> Result<Vec<f64>, Self::Error> {
        Ok(vec![0.0; 1000])
    }
    fn step(&mut self, _action: &[f64]) -> Result<Step, Self::Error> {
        Ok(Step {
            obs: vec![0.0; 1000],
            reward: 0.0,
            terminated: true,
            truncated: false,
            failed: false,
        })
    }
}

#[test]
fn a_replay_buffer_larger_than_the_machine_is_refused_before_anything_is_written() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("run");
    let sac = SacSettings {
        buffer_size: sac::MAX_BUFFER_SIZE,
        ..small()
    };
    let e = Trainer::new(&sac, &loop_settings(10), Wide, 1, &dir).unwrap_err();
    assert!(matches!(e, Error::ReplayTooLarge { .. }), "{e}");
    let msg = e.to_string();
    assert!(msg.contains("buffer_size") && msg.contains("GiB"), "{msg}");
    assert!(!dir.exists(), "nothing may be written for a refused run");
}
