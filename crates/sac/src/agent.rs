//! The SAC agent: networks and optimizers ([`Learner`]) in `f32`, its random stream, the
//! optional observation normalizer and the thread pool.

use std::path::Path;

use faer::Par;
use serde::{Deserialize, Serialize};

use crate::adam::{Adam, AdamConfig};
use crate::checkpoint::{self, ArrayRef, Reader};
use crate::learner::{Batch, Learner, UpdateConfig, UpdateStats};
use crate::mlp::{Mlp, MlpCache};
use crate::normalizer::{NormMeta, ObsNormalizer};
use crate::policy::Policy;
use crate::replay::ReplayBuffer;
use crate::squashed::{self, LogStdBounds};
use crate::{Error, Result, Rng, SacSettings};

/// Soft Actor-Critic agent (Haarnoja et al. 2018, with learned temperature).
pub struct Agent {
    settings: SacSettings,
    learner: Learner<f32>,
    rng: Rng,
    normalizer: Option<ObsNormalizer>,
    batch: Batch<f32>,
    indices: Vec<usize>,
    updates: u64,
    pool: Option<rayon::ThreadPool>,
    act_cache: MlpCache<f32>,
    /// The episode's exploration noise when `settings.episode_noise` (see `begin_episode`).
    held_eps: Option<Vec<f32>>,
}

impl std::fmt::Debug for Agent {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Agent")
            .field("obs_dim", &self.learner.obs_dim())
            .field("act_dim", &self.learner.act_dim())
            .field("updates", &self.updates)
            .finish_non_exhaustive()
    }
}

/// The actor's action for `obs` (normalized first): `tanh(mean)` without `eps`, else the
/// squashed Gaussian's sample for the standard normal noise `eps`.
fn actor_action(
    actor: &Mlp<f32>,
    normalizer: Option<&ObsNormalizer>,
    log_std: LogStdBounds,
    obs: &[f64],
    eps: Option<&[f32]>,
    cache: &mut MlpCache<f32>,
) -> Vec<f64> {
    let mut o = obs.to_vec();
    if let Some(n) = normalizer {
        n.normalize(&mut o);
    }
    let x: Vec<f32> = o.iter().map(|&v| v as f32).collect();
    let ad = actor.n_out() / 2;
    let head = actor.forward(&x, 1, cache, Par::Seq);
    let mut a = vec![0.0f32; ad];
    match eps {
        None => squashed::deterministic(head, 1, &mut a),
        Some(eps) => {
            let mut lp = [0.0f32];
            squashed::sample(head, eps, 1, log_std, &mut a, &mut lp);
        }
    }
    a.iter().map(|&v| f64::from(v)).collect()
}

/// The agent's exploring policy, frozen: what a trainer's environment threads act with during
/// a round (see [`crate::TrainSettings::num_envs`]).
#[derive(Clone, Debug)]
pub(crate) struct Explorer {
    actor: Mlp<f32>,
    normalizer: Option<ObsNormalizer>,
    log_std: LogStdBounds,
    act_dim: usize,
    episode_noise: bool,
}

impl Explorer {
    /// Action width.
    pub(crate) fn act_dim(&self) -> usize {
        self.act_dim
    }

    /// Whether one noise draw is held for a whole episode (`SacSettings::episode_noise`).
    pub(crate) fn episode_noise(&self) -> bool {
        self.episode_noise
    }

    /// The sampled action for `obs` and the standard normal noise `eps` (as [`Agent::act`]).
    pub(crate) fn act(&self, obs: &[f64], eps: &[f32], cache: &mut MlpCache<f32>) -> Vec<f64> {
        actor_action(
            &self.actor,
            self.normalizer.as_ref(),
            self.log_std,
            obs,
            Some(eps),
            cache,
        )
    }
}

/// Scalar agent state stored in checkpoint headers.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub(crate) struct AgentMeta {
    pub(crate) settings: SacSettings,
    pub(crate) obs_dim: usize,
    pub(crate) act_dim: usize,
    pub(crate) updates: u64,
    pub(crate) rng: Rng,
    pub(crate) adam_steps: [u64; 4],
    pub(crate) normalizer: Option<NormMeta>,
}

fn update_config(s: &SacSettings, act_dim: usize) -> UpdateConfig {
    UpdateConfig {
        gamma: s.gamma,
        reward_scale: s.reward_scale,
        mean_penalty: s.mean_penalty,
        tau: s.tau,
        target_entropy: s.target_entropy.unwrap_or(-(act_dim as f64)),
        learn_alpha: s.learn_alpha,
        log_std: LogStdBounds {
            min: s.log_std_min,
            max: s.log_std_max,
        },
    }
}

fn pool(threads: usize) -> Result<Option<rayon::ThreadPool>> {
    if threads <= 1 {
        return Ok(None);
    }
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .thread_name(|i| format!("sac-{i}"))
        .build()
        .map(Some)
        .map_err(|source| Error::ThreadPool { threads, source })
}

impl Agent {
    /// A fresh agent for observations of `obs_dim` and actions of `act_dim` values; `seed`
    /// determines the initial weights and every later random draw.
    ///
    /// # Errors
    /// [`Error::InvalidSetting`] for bad settings or zero dimensions, [`Error::ThreadPool`].
    pub fn new(settings: &SacSettings, obs_dim: usize, act_dim: usize, seed: u64) -> Result<Self> {
        settings.validate()?;
        if obs_dim == 0 || act_dim == 0 {
            return Err(Error::InvalidSetting {
                name: "obs_dim/act_dim",
                reason: "environment dimensions must be >= 1".into(),
            });
        }
        let mut init_rng = Rng::derived(seed, 1);
        let mut learner = Learner::new(
            obs_dim,
            act_dim,
            &settings.hidden_sizes,
            settings.activation,
            AdamConfig::with_learning_rate(settings.learning_rate),
            settings.initial_alpha,
            update_config(settings, act_dim),
            &mut init_rng,
        );
        if let Some(lr) = settings.actor_learning_rate {
            let n = learner.actor.params().len();
            learner.adam_actor = Adam::new(AdamConfig::with_learning_rate(lr), n);
        }
        if let Some(log_std) = settings.initial_log_std {
            learner.init_actor_head(crate::settings::HEAD_INIT_SCALE, log_std);
        }
        Ok(Self {
            settings: settings.clone(),
            learner,
            rng: Rng::derived(seed, 2),
            normalizer: settings
                .normalize_observations
                .then(|| ObsNormalizer::new(obs_dim, settings.obs_clip)),
            batch: Batch::default(),
            indices: Vec::new(),
            updates: 0,
            pool: pool(settings.threads)?,
            act_cache: MlpCache::new(),
            held_eps: None,
        })
    }

    /// Marks the start of an episode: with [`SacSettings::episode_noise`] it draws the episode's
    /// exploration noise from the agent's random stream (used by every non-deterministic
    /// [`Agent::act`] until the next call); otherwise it does nothing.
    pub fn begin_episode(&mut self) {
        self.held_eps = self.settings.episode_noise.then(|| {
            let mut eps = vec![0.0f32; self.act_dim()];
            self.rng.fill_normal(&mut eps);
            eps
        });
    }

    /// Settings the agent was built with.
    pub fn settings(&self) -> &SacSettings {
        &self.settings
    }

    /// Observation width.
    pub fn obs_dim(&self) -> usize {
        self.learner.obs_dim()
    }

    /// Action width.
    pub fn act_dim(&self) -> usize {
        self.learner.act_dim()
    }

    /// Gradient updates done so far.
    pub fn updates(&self) -> u64 {
        self.updates
    }

    /// Current entropy temperature.
    pub fn alpha(&self) -> f64 {
        self.learner.alpha()
    }

    /// Networks and optimizer states (read-only).
    pub fn learner(&self) -> &Learner<f32> {
        &self.learner
    }

    /// The observation normalizer, if enabled.
    pub fn normalizer(&self) -> Option<&ObsNormalizer> {
        self.normalizer.as_ref()
    }

    /// Adds an observation to the normalizer statistics (no-op when normalization is off).
    pub fn observe(&mut self, obs: &[f64]) {
        if let Some(n) = &mut self.normalizer {
            n.update(obs);
        }
    }

    fn check_obs(&self, obs: &[f64]) -> Result<()> {
        if obs.len() == self.obs_dim() {
            Ok(())
        } else {
            Err(Error::LengthMismatch {
                what: "observation",
                expected: self.obs_dim(),
                got: obs.len(),
            })
        }
    }

    /// Action for `obs`: `tanh(mean)` if `deterministic`, else a sample of the squashed Gaussian
    /// (drawing from the agent's random stream, or with the episode's held noise, see
    /// [`Agent::begin_episode`]). Components lie in `[-1, 1]`.
    ///
    /// # Errors
    /// [`Error::LengthMismatch`] for a wrongly sized observation.
    pub fn act(&mut self, obs: &[f64], deterministic: bool) -> Result<Vec<f64>> {
        self.check_obs(obs)?;
        let eps = if deterministic {
            None
        } else {
            Some(match &self.held_eps {
                Some(held) => held.clone(),
                None => {
                    let mut eps = vec![0.0f32; self.act_dim()];
                    self.rng.fill_normal(&mut eps);
                    eps
                }
            })
        };
        Ok(actor_action(
            &self.learner.actor,
            self.normalizer.as_ref(),
            self.learner.config.log_std,
            obs,
            eps.as_deref(),
            &mut self.act_cache,
        ))
    }

    /// A frozen copy of the actor and the normalizer that samples exploring actions as
    /// [`Agent::act`] does, with noise the caller draws (on another thread, from another
    /// stream).
    pub(crate) fn explorer(&self) -> Explorer {
        Explorer {
            actor: self.learner.actor.clone(),
            normalizer: self.normalizer.clone(),
            log_std: self.learner.config.log_std,
            act_dim: self.act_dim(),
            episode_noise: self.settings.episode_noise,
        }
    }

    /// A uniformly random action in `[-1, 1]^act_dim` (the initial exploration), drawn from the
    /// agent's random stream.
    pub fn random_action(&mut self) -> Vec<f64> {
        (0..self.act_dim())
            .map(|_| self.rng.uniform_in(-1.0, 1.0))
            .collect()
    }

    /// One gradient update on a uniformly sampled mini-batch of `buffer`.
    ///
    /// # Errors
    /// [`Error::LengthMismatch`] if the buffer's dimensions differ from the agent's or it is empty.
    pub fn update(&mut self, buffer: &ReplayBuffer) -> Result<UpdateStats> {
        if buffer.obs_dim() != self.obs_dim() || buffer.act_dim() != self.act_dim() {
            return Err(Error::LengthMismatch {
                what: "replay buffer observation width",
                expected: self.obs_dim(),
                got: buffer.obs_dim(),
            });
        }
        if buffer.is_empty() {
            return Err(Error::LengthMismatch {
                what: "replay buffer size",
                expected: 1,
                got: 0,
            });
        }
        let b = self.settings.batch_size;
        self.indices.resize(b, 0);
        buffer.sample_indices(&mut self.rng, &mut self.indices);
        let scale = self.normalizer.as_ref().map(ObsNormalizer::scale);
        let clip = self.settings.obs_clip;
        buffer.gather(
            &self.indices,
            scale
                .as_ref()
                .map(|(m, s)| (m.as_slice(), s.as_slice(), clip)),
            &mut self.batch,
        );
        Ok(self.update_on_batch_prepared())
    }

    /// One gradient update on a caller-provided batch (benchmarks, tests); noise is drawn from
    /// the agent's random stream.
    ///
    /// # Errors
    /// [`Error::LengthMismatch`] if the batch does not match the agent's dimensions.
    pub fn update_on_batch(&mut self, batch: &Batch<f32>) -> Result<UpdateStats> {
        let w = self.obs_dim() + self.act_dim();
        if batch.critic_in.len() != batch.size * w || batch.next_in.len() != batch.size * w {
            return Err(Error::LengthMismatch {
                what: "batch",
                expected: batch.size * w,
                got: batch.critic_in.len(),
            });
        }
        self.batch.clone_from(batch);
        Ok(self.update_on_batch_prepared())
    }

    fn update_on_batch_prepared(&mut self) -> UpdateStats {
        let b = self.batch.size;
        self.learner.prepare_noise(b);
        self.rng.fill_normal(&mut self.learner.eps);
        self.rng.fill_normal(&mut self.learner.eps_next);
        self.updates += 1;
        let update_targets = self
            .updates
            .is_multiple_of(self.settings.target_update_interval);
        let (learner, batch) = (&mut self.learner, &mut self.batch);
        match &self.pool {
            None => learner.update(batch, Par::Seq, update_targets),
            Some(pool) => {
                let par = Par::rayon(self.settings.threads);
                pool.install(|| learner.update(batch, par, update_targets))
            }
        }
    }

    /// Multiply-adds of the matrix products of one update (for GFLOP/s reports).
    pub fn update_macs(&self) -> u64 {
        self.learner.update_macs(self.settings.batch_size)
    }

    /// The deterministic policy (actor and normalizer) for evaluation and export.
    pub fn policy(&self) -> Policy {
        Policy::new(
            self.learner.actor.clone(),
            self.act_dim(),
            self.normalizer.clone(),
        )
    }

    pub(crate) fn meta(&self) -> AgentMeta {
        let l = &self.learner;
        AgentMeta {
            settings: self.settings.clone(),
            obs_dim: self.obs_dim(),
            act_dim: self.act_dim(),
            updates: self.updates,
            rng: self.rng.clone(),
            adam_steps: [
                l.adam_actor.t,
                l.adam_critics[0].t,
                l.adam_critics[1].t,
                l.adam_alpha.t,
            ],
            normalizer: self.normalizer.as_ref().map(|n| NormMeta {
                count: n.count,
                clip: n.clip,
            }),
        }
    }

    pub(crate) fn arrays(&self) -> Vec<(&'static str, ArrayRef<'_>)> {
        let l = &self.learner;
        let mut v = vec![
            ("actor", ArrayRef::F32(l.actor.params())),
            ("critic0", ArrayRef::F32(l.critics[0].params())),
            ("critic1", ArrayRef::F32(l.critics[1].params())),
            ("target0", ArrayRef::F32(l.targets[0].params())),
            ("target1", ArrayRef::F32(l.targets[1].params())),
            ("log_alpha", ArrayRef::F32(&l.log_alpha)),
            ("adam_actor_m", ArrayRef::F32(&l.adam_actor.m)),
            ("adam_actor_v", ArrayRef::F32(&l.adam_actor.v)),
            ("adam_critic0_m", ArrayRef::F32(&l.adam_critics[0].m)),
            ("adam_critic0_v", ArrayRef::F32(&l.adam_critics[0].v)),
            ("adam_critic1_m", ArrayRef::F32(&l.adam_critics[1].m)),
            ("adam_critic1_v", ArrayRef::F32(&l.adam_critics[1].v)),
            ("adam_alpha_m", ArrayRef::F32(&l.adam_alpha.m)),
            ("adam_alpha_v", ArrayRef::F32(&l.adam_alpha.v)),
        ];
        if let Some(n) = &self.normalizer {
            v.push(("norm_mean", ArrayRef::F64(&n.mean)));
            v.push(("norm_m2", ArrayRef::F64(&n.m2)));
        }
        v
    }

    /// Rebuilds an agent from checkpoint state, checking every shape.
    pub(crate) fn from_parts(meta: AgentMeta, r: &mut Reader) -> Result<Self> {
        meta.settings.validate()?;
        // The networks are built from the header's sizes: check that they are the sizes of the
        // arrays the file holds (its table is checked against the file's length) before
        // allocating them.
        let h = &meta.settings.hidden_sizes;
        let sizes = |n_in: usize, n_out: usize| {
            let mut s = vec![n_in];
            s.extend(h);
            s.push(n_out);
            Mlp::<f32>::checked_param_count(&s)
        };
        let expected = [
            (
                "actor",
                meta.act_dim
                    .checked_mul(2)
                    .and_then(|o| sizes(meta.obs_dim, o)),
            ),
            (
                "critic0",
                meta.obs_dim
                    .checked_add(meta.act_dim)
                    .and_then(|i| sizes(i, 1)),
            ),
        ];
        for (name, n) in expected {
            let declared = r.declared_len(name);
            if n.is_none() || n.map(|n| n as u64) != declared {
                return Err(Error::ShapeMismatch {
                    what: "network parameters in the header and the array table",
                    found: format!("{name}: {declared:?} in the table"),
                    expected: format!(
                        "{name}: {n:?} for observation {}, action {}, hidden {h:?}",
                        meta.obs_dim, meta.act_dim
                    ),
                });
            }
        }
        let mut agent = Self::new(&meta.settings, meta.obs_dim, meta.act_dim, 0)?;
        let l = &mut agent.learner;
        let (na, nq) = (l.actor.params().len(), l.critics[0].params().len());
        l.actor.params_mut().copy_from_slice(&r.f32("actor", na)?);
        for k in 0..2 {
            let name = ["critic0", "critic1"][k];
            l.critics[k].params_mut().copy_from_slice(&r.f32(name, nq)?);
        }
        for k in 0..2 {
            let name = ["target0", "target1"][k];
            l.targets[k].params_mut().copy_from_slice(&r.f32(name, nq)?);
        }
        l.log_alpha = r.f32("log_alpha", 1)?;
        l.adam_actor.m = r.f32("adam_actor_m", na)?.into();
        l.adam_actor.v = r.f32("adam_actor_v", na)?.into();
        l.adam_critics[0].m = r.f32("adam_critic0_m", nq)?.into();
        l.adam_critics[0].v = r.f32("adam_critic0_v", nq)?.into();
        l.adam_critics[1].m = r.f32("adam_critic1_m", nq)?.into();
        l.adam_critics[1].v = r.f32("adam_critic1_v", nq)?.into();
        l.adam_alpha.m = r.f32("adam_alpha_m", 1)?.into();
        l.adam_alpha.v = r.f32("adam_alpha_v", 1)?.into();
        [
            l.adam_actor.t,
            l.adam_critics[0].t,
            l.adam_critics[1].t,
            l.adam_alpha.t,
        ] = meta.adam_steps;
        agent.normalizer = match meta.normalizer {
            Some(nm) => Some(ObsNormalizer {
                count: nm.count,
                mean: r.f64("norm_mean", meta.obs_dim)?,
                m2: r.f64("norm_m2", meta.obs_dim)?,
                clip: nm.clip,
            }),
            None => None,
        };
        agent.rng = meta.rng;
        agent.updates = meta.updates;
        Ok(agent)
    }

    /// Writes the full agent state (networks, targets, optimizer moments, temperature, random
    /// stream, update counter, normalizer) to `path` atomically (checkpoint kind `agent`).
    ///
    /// # Errors
    /// [`Error::Io`].
    pub fn save(&self, path: &Path) -> Result<()> {
        checkpoint::write(path, "agent", &self.meta(), &self.arrays())
    }

    /// Loads an agent written by [`Agent::save`].
    ///
    /// # Errors
    /// [`Error::NotACheckpoint`], [`Error::UnsupportedVersion`], [`Error::CorruptCheckpoint`],
    /// [`Error::WrongCheckpointKind`], [`Error::ShapeMismatch`], [`Error::Io`].
    pub fn load(path: &Path) -> Result<Self> {
        let (meta, mut r) = checkpoint::open::<AgentMeta>(path, "agent")?;
        let agent = Self::from_parts(meta, &mut r)?;
        r.finish()?;
        Ok(agent)
    }

    /// Checks that the agent fits an environment's dimensions.
    ///
    /// # Errors
    /// [`Error::ShapeMismatch`].
    pub fn check_dims(&self, obs_dim: usize, act_dim: usize) -> Result<()> {
        for (what, found, expected) in [
            ("observation dimension", self.obs_dim(), obs_dim),
            ("action dimension", self.act_dim(), act_dim),
        ] {
            if found != expected {
                return Err(Error::ShapeMismatch {
                    what,
                    found: found.to_string(),
                    expected: expected.to_string(),
                });
            }
        }
        Ok(())
    }
}
