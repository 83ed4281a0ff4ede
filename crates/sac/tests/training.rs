//! Determinism, checkpoint/resume and policy-export tests of the public API.
#![allow(clippy::unwrap_used, clippy::expect_used, missing_docs)]

use std::path::{Path, PathBuf};

use sac::{
    Agent, CHECKPOINT_FILE, Env, Error, Observer, POLICY_FILE, Pendulum, Policy, ReplayBuffer, Rng,
    SacSettings, Step, TrainSettings, Trainer,
};

fn small(threads: usize) -> SacSettings {
    SacSettings {
        hidden_sizes: vec![32, 32],
        learning_starts: 100,
        batch_size: 32,
        threads,
        ..SacSettings::default()
    }
}

fn filled_buffer(obs_dim: usize, act_dim: usize, n: usize) -> ReplayBuffer {
    let mut rng = Rng::new(99);
    let mut buf = ReplayBuffer::new(obs_dim, act_dim, 10_000);
    for k in 0..n {
        let mut o = vec![0.0; obs_dim];
        let mut o2 = vec![0.0; obs_dim];
        let mut a = vec![0.0; act_dim];
        rng.fill_normal(&mut o);
        rng.fill_normal(&mut o2);
        rng.fill_normal(&mut a);
        a.iter_mut().for_each(|x: &mut f64| *x = x.tanh());
        buf.push(&o, &a, rng.uniform_in(-1.0, 1.0), &o2, k % 17 == 0)
            .unwrap();
    }
    buf
}

fn all_params(agent: &Agent) -> Vec<u32> {
    let l = agent.learner();
    let mut v: Vec<u32> = Vec::new();
    for p in [
        l.actor.params(),
        l.critics[0].params(),
        l.critics[1].params(),
    ] {
        v.extend(p.iter().map(|x| x.to_bits()));
    }
    for p in [
        l.targets[0].params(),
        l.targets[1].params(),
        &l.log_alpha[..],
    ] {
        v.extend(p.iter().map(|x| x.to_bits()));
    }
    v
}

fn run_updates(settings: &SacSettings, seed: u64, n: usize) -> Vec<u32> {
    let buf = filled_buffer(40, 6, 500);
    let mut agent = Agent::new(settings, 40, 6, seed).unwrap();
    for _ in 0..n {
        agent.update(&buf).unwrap();
    }
    assert_eq!(agent.updates(), n as u64);
    all_params(&agent)
}

#[test]
fn same_seed_and_threads_give_bit_identical_weights() {
    for threads in [1, 2] {
        let s = SacSettings {
            hidden_sizes: vec![256, 256],
            batch_size: 64,
            ..small(threads)
        };
        let a = run_updates(&s, 5, 15);
        let b = run_updates(&s, 5, 15);
        assert!(a == b, "threads {threads}: runs differ");
        let c = run_updates(&s, 6, 15);
        assert!(a != c, "threads {threads}: another seed must differ");
        let fresh = all_params(&Agent::new(&s, 40, 6, 5).unwrap());
        assert!(a != fresh, "the updates must change the weights");
    }
}

/// Copies every checkpoint to `<name>.<step>` so that a test can go back to an earlier one.
struct KeepCheckpoints(Vec<(u64, PathBuf)>);
impl Observer for KeepCheckpoints {
    fn on_checkpoint(&mut self, step: u64, path: &Path) {
        let copy = path.with_extension(format!("sac.{step}"));
        std::fs::copy(path, &copy).unwrap();
        self.0.push((step, copy));
    }
}

fn train_settings(total: u64) -> TrainSettings {
    TrainSettings {
        total_steps: total,
        eval_every_steps: 500,
        eval_episodes: 2,
        checkpoint_every_steps: 400,
        save_replay_buffer: true,
        progress_every_steps: 100,
        log_losses_every_updates: 50,
        mean_return_window: 5,
        num_envs: 1,
    }
}

#[test]
fn resume_after_kill_continues_exactly() {
    let tmp = tempfile::tempdir().unwrap();
    let (dir_a, dir_b) = (tmp.path().join("a"), tmp.path().join("b"));
    let sac = SacSettings {
        normalize_observations: true,
        ..small(1)
    };
    // Run A: uninterrupted, 1000 steps (5 Pendulum episodes).
    let mut a = Trainer::new(&sac, &train_settings(1000), Pendulum::new(), 11, &dir_a).unwrap();
    let sa = a.run(&mut ()).unwrap();
    assert_eq!((sa.env_steps, sa.episodes, sa.updates), (1000, 5, 900));
    // Run B: same seed, "killed" at 700 steps: its last periodic checkpoint is the one at 400.
    let mut keep = KeepCheckpoints(Vec::new());
    let mut b = Trainer::new(&sac, &train_settings(700), Pendulum::new(), 11, &dir_b).unwrap();
    b.run(&mut keep).unwrap();
    let steps: Vec<u64> = keep.0.iter().map(|(s, _)| *s).collect();
    assert_eq!(steps, [400, 700]);
    std::fs::copy(&keep.0[0].1, dir_b.join(CHECKPOINT_FILE)).unwrap();
    drop(b);
    let mut b = Trainer::resume(&dir_b, Pendulum::new(), Some(&train_settings(1000))).unwrap();
    assert_eq!((b.env_steps(), b.episodes()), (400, 2));
    assert_eq!(b.buffer().len(), 400);
    let sb = b.run(&mut ()).unwrap();
    assert_eq!((sb.env_steps, sb.updates), (1000, 900));
    // Same weights, optimizer state, random stream, buffer and normalizer: identical files.
    let ca = std::fs::read(dir_a.join(CHECKPOINT_FILE)).unwrap();
    let cb = std::fs::read(dir_b.join(CHECKPOINT_FILE)).unwrap();
    assert!(
        ca == cb,
        "resumed run's checkpoint differs from the uninterrupted run's"
    );
    for log in ["episodes.csv", "losses.csv", "eval.csv"] {
        let la = std::fs::read_to_string(dir_a.join(log)).unwrap();
        let lb = std::fs::read_to_string(dir_b.join(log)).unwrap();
        assert_eq!(la, lb, "{log} differs");
        assert!(la.lines().count() > 2, "{log} has rows");
    }
    let episodes = std::fs::read_to_string(dir_a.join("episodes.csv")).unwrap();
    assert_eq!(episodes.lines().count(), 1 + 5);
    assert!(episodes.lines().nth(1).unwrap().starts_with("200,0,"));
}

#[test]
fn policy_export_matches_agent_and_round_trips() {
    let tmp = tempfile::tempdir().unwrap();
    let sac = SacSettings {
        normalize_observations: true,
        ..small(1)
    };
    let mut t = Trainer::new(&sac, &train_settings(400), Pendulum::new(), 3, tmp.path()).unwrap();
    t.run(&mut ()).unwrap();
    let policy = Policy::load_for(&tmp.path().join(POLICY_FILE), 3, 1).unwrap();
    assert_eq!(&policy, &t.agent().policy().with_env_id("pendulum"));
    // a policy for one environment is refused for another, naming both
    let err = policy
        .check_env_id("jump/go1", std::path::Path::new("p.sacp"))
        .unwrap_err()
        .to_string();
    assert_eq!(
        err,
        "p.sacp: made for environment `pendulum`, not for `jump/go1`"
    );
    assert!(
        policy
            .check_env_id("pendulum", std::path::Path::new("p.sacp"))
            .is_ok()
    );
    let mut agent = Agent::load(&{
        let p = tmp.path().join("agent.sac");
        t.agent().save(&p).unwrap();
        p
    })
    .unwrap();
    let mut rng = Rng::new(1);
    for _ in 0..20 {
        let mut o = vec![0.0; 3];
        rng.fill_normal(&mut o);
        let pa = policy.act(&o).unwrap();
        assert_eq!(pa, agent.act(&o, true).unwrap());
        assert!(pa[0].abs() <= 1.0);
    }
    assert!(agent.normalizer().is_some_and(|n| n.count > 400));
    // Wrong environment shape for the policy.
    let e = Policy::load_for(&tmp.path().join(POLICY_FILE), 4, 1).unwrap_err();
    assert!(
        matches!(
            e,
            Error::ShapeMismatch {
                what: "observation dimension",
                ..
            }
        ),
        "{e}"
    );
}

/// Pendulum with two extra observation components (another shape than Pendulum's).
struct Wider(Pendulum);
impl Env for Wider {
    type Error = std::convert::Infallible;
    fn observation_dim(&self) -> usize {
        5
    }
    fn action_dim(&self) -> usize {
        1
    }
    fn reset(&mut self, seed: u64) -> Result<Vec<f64>, Self::Error> {
        let mut o = self.0.reset(seed)?;
        o.extend([0.0, 0.0]);
        Ok(o)
    }
    fn step(&mut self, action: &[f64]) -> Result<Step, Self::Error> {
        let mut s = self.0.step(action)?;
        s.obs.extend([0.0, 0.0]);
        Ok(s)
    }
}

#[test]
fn checkpoints_of_other_kind_version_shape_or_corrupt_are_rejected() {
    let tmp = tempfile::tempdir().unwrap();
    let mut settings = train_settings(200);
    settings.eval_episodes = 0;
    settings.eval_every_steps = 0;
    let mut t = Trainer::new(&small(1), &settings, Pendulum::new(), 2, tmp.path()).unwrap();
    t.run(&mut ()).unwrap();
    drop(t); // the run ends: its folder's lock is released
    let ckpt = tmp.path().join(CHECKPOINT_FILE);
    // Another environment shape.
    let e = Trainer::resume(tmp.path(), Wider(Pendulum::new()), None).unwrap_err();
    assert!(
        matches!(
            e,
            Error::ShapeMismatch {
                what: "observation dimension",
                ..
            }
        ),
        "{e}"
    );
    // A full checkpoint is not a policy file, and vice versa.
    assert!(matches!(
        Policy::load(&ckpt),
        Err(Error::WrongCheckpointKind { .. })
    ));
    assert!(matches!(
        Agent::load(&tmp.path().join(POLICY_FILE)),
        Err(Error::WrongCheckpointKind { .. })
    ));
    let good = std::fs::read(&ckpt).unwrap();
    // Another format version.
    let mut other = good.clone();
    other[8..12].copy_from_slice(&2u32.to_le_bytes());
    std::fs::write(&ckpt, &other).unwrap();
    let e = Trainer::resume(tmp.path(), Pendulum::new(), None).unwrap_err();
    assert!(
        matches!(
            e,
            Error::UnsupportedVersion {
                found: 2,
                supported: 1,
                ..
            }
        ),
        "{e}"
    );
    // A flipped byte in the weights.
    let mut flipped = good.clone();
    let k = good.len() / 2;
    flipped[k] ^= 0x10;
    std::fs::write(&ckpt, &flipped).unwrap();
    let e = Trainer::resume(tmp.path(), Pendulum::new(), None).unwrap_err();
    assert!(e.to_string().contains("checksum"), "{e}");
    // Truncated.
    std::fs::write(&ckpt, &good[..good.len() - 100]).unwrap();
    let e = Trainer::resume(tmp.path(), Pendulum::new(), None).unwrap_err();
    assert!(matches!(e, Error::CorruptCheckpoint { .. }), "{e}");
    // The intact file resumes.
    std::fs::write(&ckpt, &good).unwrap();
    let r = Trainer::resume(tmp.path(), Pendulum::new(), None).unwrap();
    assert_eq!(r.env_steps(), 200);
    // No checkpoint at all.
    let empty = tempfile::tempdir().unwrap();
    let e = Trainer::resume(empty.path(), Pendulum::new(), None).unwrap_err();
    assert!(matches!(e, Error::NoCheckpoint { .. }));
}

/// An environment that terminates when the first action component exceeds 0.8.
struct Cliff {
    t: u64,
}
impl Env for Cliff {
    type Error = std::convert::Infallible;
    fn observation_dim(&self) -> usize {
        2
    }
    fn action_dim(&self) -> usize {
        1
    }
    fn reset(&mut self, _seed: u64) -> Result<Vec<f64>, Self::Error> {
        self.t = 0;
        Ok(vec![0.0, 1.0])
    }
    fn step(&mut self, action: &[f64]) -> Result<Step, Self::Error> {
        self.t += 1;
        let fall = action[0] > 0.8;
        Ok(Step {
            obs: vec![self.t as f64 / 10.0, 1.0],
            reward: if fall { -10.0 } else { 1.0 },
            terminated: fall,
            truncated: !fall && self.t >= 10,
            failed: false,
        })
    }
}

#[test]
fn terminated_is_stored_and_truncated_is_not() {
    let tmp = tempfile::tempdir().unwrap();
    let mut settings = train_settings(300);
    settings.eval_episodes = 0;
    settings.eval_every_steps = 0;
    settings.checkpoint_every_steps = 0;
    let sac = SacSettings {
        learning_starts: 300,
        ..small(1)
    };
    let mut t = Trainer::new(&sac, &settings, Cliff { t: 0 }, 1, tmp.path()).unwrap();
    t.run(&mut ()).unwrap();
    let text = std::fs::read_to_string(tmp.path().join("episodes.csv")).unwrap();
    let (mut n_term, mut n_trunc) = (0, 0);
    for line in text.lines().skip(1) {
        let f: Vec<&str> = line.split(',').collect();
        let (ret, len, term): (f64, u64, u8) = (
            f[2].parse().unwrap(),
            f[3].parse().unwrap(),
            f[4].parse().unwrap(),
        );
        if term == 1 {
            n_term += 1;
            assert_eq!(ret, (len - 1) as f64 - 10.0);
        } else {
            n_trunc += 1;
            assert_eq!((ret, len), (10.0, 10));
        }
    }
    assert!(
        n_term > 10 && n_trunc > 0,
        "{n_term} terminated, {n_trunc} truncated"
    );
    // The buffer marks exactly the falls as terminal.
    let b = t.buffer();
    let mut batch = sac::Batch::default();
    let idx: Vec<usize> = (0..b.len()).collect();
    b.gather(&idx, None, &mut batch);
    for i in 0..b.len() {
        let fell = batch.reward[i] < 0.0;
        assert_eq!(batch.not_done[i], if fell { 0.0 } else { 1.0 });
    }
}

/// Standard deviation of the values in `xs`.
fn std_dev(xs: &[f64]) -> f64 {
    let m = xs.iter().sum::<f64>() / xs.len() as f64;
    (xs.iter().map(|x| (x - m).powi(2)).sum::<f64>() / xs.len() as f64).sqrt()
}

#[test]
fn initial_log_std_starts_the_policy_near_zero_with_that_spread() {
    let obs_dim = 20;
    let act_dim = 3;
    let mut rng = Rng::new(7);
    let observations: Vec<Vec<f64>> = (0..200)
        .map(|_| (0..obs_dim).map(|_| rng.uniform_in(-3.0, 3.0)).collect())
        .collect();
    let stats = |settings: &SacSettings| {
        let mut agent = Agent::new(settings, obs_dim, act_dim, 3).unwrap();
        let mut means = Vec::new();
        let mut samples = Vec::new();
        for o in &observations {
            means.extend(agent.act(o, true).unwrap());
            samples.extend(agent.act(o, false).unwrap());
        }
        let largest_mean = means.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        (largest_mean, std_dev(&samples))
    };
    let default = stats(&small(1));
    let log_std = -1.5;
    let near_zero = stats(&SacSettings {
        initial_log_std: Some(log_std),
        ..small(1)
    });
    // PyTorch's initialisation gives observation-dependent means across the range...
    assert!(
        default.0 > 0.3,
        "default init: largest |mean| {}",
        default.0
    );
    // ...the residual initialisation means near zero and a spread of tanh(N(0, e^-1.5)).
    assert!(near_zero.0 < 0.05, "largest |mean| {}", near_zero.0);
    let expected = f64::exp(log_std); // tanh is nearly linear at this spread
    assert!(
        (near_zero.1 - expected).abs() < 0.2 * expected,
        "spread {} vs {expected}",
        near_zero.1
    );
    let bad = SacSettings {
        initial_log_std: Some(5.0),
        ..small(1)
    };
    let err = Agent::new(&bad, obs_dim, act_dim, 3)
        .unwrap_err()
        .to_string();
    assert!(err.contains("initial_log_std"), "{err}");
}

/// Largest change of any parameter between `a` and `b`.
fn largest_step(a: &[f32], b: &[f32]) -> f64 {
    a.iter()
        .zip(b)
        .fold(0.0f64, |m, (x, y)| m.max(f64::from((x - y).abs())))
}

#[test]
fn actor_learning_rate_sets_the_actor_step_only() {
    let buf = filled_buffer(40, 6, 500);
    let step_sizes = |settings: &SacSettings| {
        let mut agent = Agent::new(settings, 40, 6, 5).unwrap();
        let actor = agent.learner().actor.params().to_vec();
        let critic = agent.learner().critics[0].params().to_vec();
        agent.update(&buf).unwrap();
        let l = agent.learner();
        (
            largest_step(&actor, l.actor.params()),
            largest_step(&critic, l.critics[0].params()),
        )
    };
    // Adam's first step moves each parameter by at most (about) the learning rate.
    let shared = step_sizes(&small(1));
    let own = step_sizes(&SacSettings {
        actor_learning_rate: Some(3e-5),
        ..small(1)
    });
    let lr = small(1).learning_rate;
    assert!(shared.0 > 0.5 * lr && shared.0 < 1.1 * lr, "{shared:?}");
    assert!(own.0 > 0.5 * 3e-5 && own.0 < 1.1 * 3e-5, "{own:?}");
    assert!(own.1 > 0.5 * lr && own.1 < 1.1 * lr, "{own:?}");
    let bad = SacSettings {
        actor_learning_rate: Some(-1.0),
        ..small(1)
    };
    let err = Agent::new(&bad, 40, 6, 5).unwrap_err().to_string();
    assert!(err.contains("actor_learning_rate"), "{err}");
}

#[test]
fn episode_noise_holds_one_draw_per_episode_and_keeps_the_marginal_spread() {
    let (obs_dim, act_dim) = (20, 3);
    let log_std = -1.5;
    let settings = |episode_noise: bool| SacSettings {
        initial_log_std: Some(log_std),
        episode_noise,
        ..small(1)
    };
    let obs: Vec<f64> = (0..obs_dim).map(|i| 0.1 * i as f64).collect();
    // per-step noise (the default): two draws at the same state differ
    let mut fresh = Agent::new(&settings(false), obs_dim, act_dim, 3).unwrap();
    fresh.begin_episode();
    let (a, b) = (
        fresh.act(&obs, false).unwrap(),
        fresh.act(&obs, false).unwrap(),
    );
    assert_ne!(a, b);
    // held noise: the same draw through an episode, a new one at the next episode
    let mut held = Agent::new(&settings(true), obs_dim, act_dim, 3).unwrap();
    let mut firsts = Vec::new();
    for _ in 0..300 {
        held.begin_episode();
        let a = held.act(&obs, false).unwrap();
        assert_eq!(a, held.act(&obs, false).unwrap());
        firsts.extend(a);
    }
    assert_ne!(firsts[..act_dim], firsts[act_dim..2 * act_dim]);
    // each action is still a sample of the policy: spread tanh(N(0, e^-1.5)) across episodes
    let expected = f64::exp(log_std);
    let spread = std_dev(&firsts);
    assert!(
        (spread - expected).abs() < 0.2 * expected,
        "spread {spread} vs {expected}"
    );
    // the deterministic action ignores the held noise
    assert_eq!(
        held.act(&obs, true).unwrap(),
        Agent::new(&settings(false), obs_dim, act_dim, 3)
            .unwrap()
            .act(&obs, true)
            .unwrap()
    );
}
