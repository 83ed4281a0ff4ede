//! The training loop: environment interaction, updates, CSV logs, periodic deterministic
//! evaluation, checkpoints and resume.
//!
//! A run folder holds `checkpoint.sac` (full state, kind `trainer`), `policy.sacp` (policy-only
//! export written with every checkpoint), `episodes.csv`
//! (`env_steps,episode,return,length,terminated,failed`), `losses.csv`
//! (`env_steps,updates,critic_loss,actor_loss,alpha,alpha_loss,entropy,mean_q`, means over
//! `log_losses_every_updates` updates) and `eval.csv`
//! (`env_steps,episodes,mean_return,std_return,min_return,max_return`).
//!
//! Checkpoints are taken at the first episode end after each `checkpoint_every_steps` steps, so
//! that [`Trainer::resume`] restarts at an episode boundary and, with the replay buffer saved,
//! continues exactly as the uninterrupted run would have (same thread count). Log rows written
//! after the checkpoint by a killed run are dropped on resume, and the policy export is rewritten
//! from the checkpoint (a run killed between the two files left it one checkpoint behind).
//!
//! With `num_envs` > 1 ([`TrainSettings::num_envs`]) the loop runs in rounds: every environment
//! runs one whole episode on a thread of its own, acting with the exploring policy as it was at
//! the round's start, while the calling thread stores the previous round's transitions and does
//! their updates. The updates are the same in number and order as one environment's would be
//! (every `train_freq` stored steps); what differs is that a round's actions come from a policy
//! one round old. A run is reproducible for a given `num_envs`, and its evaluations and
//! checkpoints fall between rounds, with nothing in flight, so a resume continues exactly.
//!
//! A trainer holds the run folder's lock (`atomic-file`'s [`DirLock`]) while it lives, so a
//! second trainer on the same folder is refused instead of fusing its logs into the first's.
//! Taking the lock also removes the temporary files of writers killed half-way. A fresh run
//! removes the checkpoint and policy of a run that was there before, so a later resume cannot
//! continue another run's weights under this run's logs.

use std::fs::{File, OpenOptions};
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::time::Instant;

use atomic_file::DirLock;
use serde::{Deserialize, Serialize};

use crate::agent::AgentMeta;
use crate::checkpoint::{self, ArrayRef};
use crate::{
    Agent, Env, Error, ReplayBuffer, Result, Rng, SacSettings, Step, TrainSettings, UpdateStats,
};

/// File name of the full checkpoint inside a run folder.
pub const CHECKPOINT_FILE: &str = "checkpoint.sac";
/// File name of the policy export inside a run folder.
pub const POLICY_FILE: &str = "policy.sacp";

/// One finished training episode.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EpisodeRecord {
    /// Environment steps so far (including this episode).
    pub env_steps: u64,
    /// Episode index (0-based).
    pub episode: u64,
    /// Undiscounted return.
    pub ret: f64,
    /// Steps in the episode.
    pub length: u64,
    /// Ended by termination (not truncation).
    pub terminated: bool,
    /// Ended because the environment failed (see [`Step::failed`]).
    pub failed: bool,
}

/// Result of a deterministic evaluation.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EvalRecord {
    /// Environment training steps when it ran.
    pub env_steps: u64,
    /// Episodes evaluated.
    pub episodes: usize,
    /// Mean return.
    pub mean_return: f64,
    /// Standard deviation of the returns.
    pub std_return: f64,
    /// Lowest return.
    pub min_return: f64,
    /// Highest return.
    pub max_return: f64,
}

/// A progress report.
#[derive(Clone, Debug, PartialEq)]
pub struct Progress {
    /// Environment steps so far.
    pub env_steps: u64,
    /// Steps the run will take in total.
    pub total_steps: u64,
    /// Finished episodes.
    pub episodes: u64,
    /// Gradient updates so far.
    pub updates: u64,
    /// Mean return of the last `mean_return_window` episodes.
    pub mean_return: Option<f64>,
    /// Gradient updates per second since the previous report.
    pub updates_per_s: f64,
    /// Environment steps per second since the previous report.
    pub steps_per_s: f64,
    /// Diagnostics of the latest update.
    pub last_update: Option<UpdateStats>,
    /// The latest evaluation.
    pub last_eval: Option<EvalRecord>,
}

/// Receives training events (e.g. to drive a progress bar). All methods default to no-ops.
pub trait Observer {
    /// Every `progress_every_steps` environment steps.
    fn on_progress(&mut self, _progress: &Progress) {}
    /// After every training episode.
    fn on_episode(&mut self, _episode: &EpisodeRecord) {}
    /// After every evaluation.
    fn on_eval(&mut self, _eval: &EvalRecord) {}
    /// After a checkpoint was written.
    fn on_checkpoint(&mut self, _env_steps: u64, _path: &Path) {}
}

impl Observer for () {}

/// What a finished [`Trainer::run`] reports.
#[derive(Clone, Debug, PartialEq)]
pub struct TrainSummary {
    /// Environment steps done in total.
    pub env_steps: u64,
    /// Episodes finished in total.
    pub episodes: u64,
    /// Gradient updates in total.
    pub updates: u64,
    /// Training episodes that ended because the environment failed ([`Step::failed`]), in
    /// total.
    pub failed_episodes: u64,
    /// Final deterministic evaluation (if `eval_episodes > 0`).
    pub final_eval: Option<EvalRecord>,
    /// Wall time of this `run` call in seconds.
    pub wall_s: f64,
}

#[derive(Clone, Debug, Default, Serialize, Deserialize)]
struct LossWindow {
    n: u64,
    sum: UpdateStats,
}

#[derive(Clone, Debug, Serialize, Deserialize)]
struct LoopState {
    env_steps: u64,
    episodes: u64,
    #[serde(default)]
    failed_episodes: u64,
    next_eval_step: u64,
    next_checkpoint_step: u64,
    recent_returns: Vec<f64>,
    last_eval: Option<EvalRecord>,
    losses: LossWindow,
}

#[derive(Clone, Debug, Serialize, Deserialize)]
struct ReplayMeta {
    capacity: usize,
    next: usize,
    len: usize,
}

#[derive(Serialize, Deserialize)]
struct TrainerMeta {
    /// [`Env::id`] of the run's environments (empty: not recorded).
    #[serde(default, skip_serializing_if = "String::is_empty")]
    env_id: String,
    agent: AgentMeta,
    train: TrainSettings,
    seed: u64,
    state: LoopState,
    replay: Option<ReplayMeta>,
}

struct Episode {
    /// Index of the episode (its seed is `episode_seed(run_seed, index)`).
    index: u64,
    obs: Vec<f64>,
    ret: f64,
    len: u64,
}

struct Logs {
    episodes: BufWriter<File>,
    losses: BufWriter<File>,
    eval: BufWriter<File>,
}

const EPISODES_HEADER: &str = "env_steps,episode,return,length,terminated,failed";
/// The header of `episodes.csv` before the `failed` column; a resumed run's file is migrated.
const EPISODES_HEADER_WITHOUT_FAILED: &str = "env_steps,episode,return,length,terminated";
/// The fixed temporary name older checkpoint writers used; removed with the other leftovers.
const LEGACY_CHECKPOINT_TEMPORARY: &str = "checkpoint.sac.tmp";
const LOSSES_HEADER: &str =
    "env_steps,updates,critic_loss,actor_loss,alpha,alpha_loss,entropy,mean_q";
const EVAL_HEADER: &str = "env_steps,episodes,mean_return,std_return,min_return,max_return";

fn open_log(path: &Path, header: &str, fresh: bool) -> Result<BufWriter<File>> {
    let io = |e| Error::io(path, e);
    let mut f = if fresh {
        File::create(path).map_err(io)?
    } else {
        OpenOptions::new()
            .append(true)
            .create(true)
            .open(path)
            .map_err(io)?
    };
    if fresh || f.metadata().map_err(io)?.len() == 0 {
        writeln!(f, "{header}").map_err(io)?;
    }
    Ok(BufWriter::new(f))
}

/// Keeps the header and the rows whose first field is `<= max_step`.
fn truncate_log(path: &Path, max_step: u64) -> Result<()> {
    let Ok(text) = std::fs::read_to_string(path) else {
        return Ok(());
    };
    let migrate = text.lines().next() == Some(EPISODES_HEADER_WITHOUT_FAILED);
    let mut out = String::with_capacity(text.len());
    for (i, line) in text.lines().enumerate() {
        let keep = i == 0
            || line
                .split(',')
                .next()
                .and_then(|s| s.parse::<u64>().ok())
                .is_some_and(|s| s <= max_step);
        if keep {
            match (migrate, i) {
                (true, 0) => out.push_str(EPISODES_HEADER),
                (true, _) => {
                    out.push_str(line);
                    out.push_str(",0");
                }
                (false, _) => out.push_str(line),
            }
            out.push('\n');
        }
    }
    atomic_file::write_atomic(path, out.as_bytes()).map_err(|e| Error::io(path, e))
}

/// Takes the run folder's lock and removes what writers killed half-way left in it.
fn lock_run_folder(run_dir: &Path) -> Result<DirLock> {
    let lock = DirLock::try_acquire(run_dir)?;
    atomic_file::remove_stale_temporaries(run_dir, &[LEGACY_CHECKPOINT_TEMPORARY])
        .map_err(|e| Error::io(run_dir, e))?;
    Ok(lock)
}

/// Refuses a replay capacity whose buffer, once full, would not fit in the machine's memory
/// (`MemTotal` of `/proc/meminfo`; not checked where that is not readable).
fn check_replay_fits(capacity: usize, obs_dim: usize, act_dim: usize) -> Result<()> {
    let per = obs_dim
        .saturating_mul(2)
        .saturating_add(act_dim)
        .saturating_add(2)
        .saturating_mul(std::mem::size_of::<f32>());
    let need = capacity.saturating_mul(per) as f64;
    let Some(have) = total_memory_bytes() else {
        return Ok(());
    };
    if need > have as f64 {
        let gib = |b: f64| b / f64::from(1u32 << 30);
        return Err(Error::ReplayTooLarge {
            capacity,
            bytes_per_transition: per,
            need_gib: gib(need),
            have_gib: gib(have as f64),
        });
    }
    Ok(())
}

fn total_memory_bytes() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemTotal:"))?;
    let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    kib.checked_mul(1024)
}

fn finite(v: &[f64]) -> bool {
    v.iter().all(|x| x.is_finite())
}

/// Seed of training episode `k` of a run.
pub fn episode_seed(run_seed: u64, k: u64) -> u64 {
    Rng::derived(run_seed ^ 0x5EED_0000_0000_0001, k).next_u64()
}

/// Seed of evaluation episode `i` of a run (the same set at every evaluation).
pub fn eval_seed(run_seed: u64, i: u64) -> u64 {
    Rng::derived(run_seed ^ 0xE7A1_0000_0000_0002, i).next_u64()
}

/// Runs SAC on one environment or several stepped in parallel
/// ([`TrainSettings::num_envs`]), with logs and checkpoints in a run folder.
pub struct Trainer<E: Env> {
    _lock: DirLock,
    envs: Vec<E>,
    agent: Agent,
    buffer: ReplayBuffer,
    settings: TrainSettings,
    seed: u64,
    run_dir: PathBuf,
    state: LoopState,
    /// The episode in progress (one environment; several run whole episodes per round).
    episode: Option<Episode>,
    /// Episodes started so far (the next one's index).
    started: u64,
    /// The round collected and not yet stored (several environments).
    pending: Option<Collected>,
    logs: Logs,
    last_update: Option<UpdateStats>,
}

impl<E: Env> std::fmt::Debug for Trainer<E> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Trainer")
            .field("run_dir", &self.run_dir)
            .field("env_steps", &self.state.env_steps)
            .field("episodes", &self.state.episodes)
            .field("num_envs", &self.envs.len())
            .finish_non_exhaustive()
    }
}

/// Checks that a trainer got as many environments as its settings ask for.
fn check_env_count(train: &TrainSettings, got: usize) -> Result<()> {
    if got == train.num_envs {
        return Ok(());
    }
    Err(Error::InvalidSetting {
        name: "num_envs",
        reason: format!(
            "{} environments are asked for, but the trainer was given {got}",
            train.num_envs
        ),
    })
}

/// The observation and action widths the environments share.
fn env_dims<E: Env>(envs: &[E]) -> Result<(usize, usize)> {
    let Some(first) = envs.first() else {
        return Err(Error::InvalidSetting {
            name: "num_envs",
            reason: "the trainer was given no environment".into(),
        });
    };
    let dims = (first.observation_dim(), first.action_dim());
    for (i, e) in envs.iter().enumerate().skip(1) {
        if e.id() != first.id() {
            return Err(Error::InvalidSetting {
                name: "envs",
                reason: format!(
                    "environment {i} is `{}`, environment 0 `{}`: a run trains on one kind",
                    e.id(),
                    first.id()
                ),
            });
        }
        if (e.observation_dim(), e.action_dim()) != dims {
            return Err(Error::ShapeMismatch {
                what: "environment dimensions",
                found: format!(
                    "environment {i}: observation {}, action {}",
                    e.observation_dim(),
                    e.action_dim()
                ),
                expected: format!(
                    "those of environment 0: observation {}, action {}",
                    dims.0, dims.1
                ),
            });
        }
    }
    Ok(dims)
}

/// Runs `job` on every environment that has one, in parallel: the first on the calling thread,
/// each other one on a thread of its own. Returns the results in environment order.
fn par_envs<E, J, T, F>(envs: &mut [E], jobs: Vec<Option<J>>, f: F) -> Vec<Option<T>>
where
    E: Send,
    J: Send,
    T: Send,
    F: Fn(&mut E, J) -> T + Sync,
{
    let mut out: Vec<Option<T>> = Vec::with_capacity(envs.len());
    out.resize_with(envs.len(), || None);
    std::thread::scope(|scope| {
        let f = &f;
        let mut local = None;
        let mut handles = Vec::new();
        for (i, (env, job)) in envs.iter_mut().zip(jobs).enumerate() {
            let Some(job) = job else { continue };
            if local.is_none() {
                local = Some((i, env, job));
            } else {
                handles.push((i, scope.spawn(move || f(env, job))));
            }
        }
        if let Some((i, env, job)) = local {
            out[i] = Some(f(env, job));
        }
        for (i, h) in handles {
            match h.join() {
                Ok(t) => out[i] = Some(t),
                Err(panic) => std::panic::resume_unwind(panic),
            }
        }
    });
    out
}

impl<E: Env> Trainer<E> {
    /// A fresh run in `run_dir` (created; the logs, checkpoint and policy of a run that was
    /// there are replaced). Every setting is checked before anything is written.
    ///
    /// # Errors
    /// Invalid settings, [`Error::ReplayTooLarge`], [`Error::RunFolderLock`] if another process
    /// trains in `run_dir`, I/O errors.
    pub fn new(
        sac: &SacSettings,
        train: &TrainSettings,
        env: E,
        seed: u64,
        run_dir: impl Into<PathBuf>,
    ) -> Result<Self> {
        Self::with_envs(sac, train, vec![env], seed, run_dir)
    }

    /// A fresh run on `train.num_envs` environments stepped in parallel (as [`Trainer::new`]).
    ///
    /// # Errors
    /// As [`Trainer::new`], and [`Error::InvalidSetting`] if `envs` does not hold
    /// `train.num_envs` environments, [`Error::ShapeMismatch`] if their dimensions differ.
    pub fn with_envs(
        sac: &SacSettings,
        train: &TrainSettings,
        envs: Vec<E>,
        seed: u64,
        run_dir: impl Into<PathBuf>,
    ) -> Result<Self> {
        train.validate()?;
        check_env_count(train, envs.len())?;
        let run_dir = run_dir.into();
        let (od, ad) = env_dims(&envs)?;
        check_replay_fits(sac.buffer_size, od, ad)?;
        let agent = Agent::new(sac, od, ad, seed)?;
        std::fs::create_dir_all(&run_dir).map_err(|e| Error::io(&run_dir, e))?;
        let lock = lock_run_folder(&run_dir)?;
        for name in [CHECKPOINT_FILE, POLICY_FILE] {
            let p = run_dir.join(name);
            match std::fs::remove_file(&p) {
                Err(e) if e.kind() != std::io::ErrorKind::NotFound => return Err(Error::io(&p, e)),
                _ => {}
            }
        }
        let logs = Logs {
            episodes: open_log(&run_dir.join("episodes.csv"), EPISODES_HEADER, true)?,
            losses: open_log(&run_dir.join("losses.csv"), LOSSES_HEADER, true)?,
            eval: open_log(&run_dir.join("eval.csv"), EVAL_HEADER, true)?,
        };
        Ok(Self {
            _lock: lock,
            envs,
            buffer: ReplayBuffer::new(od, ad, sac.buffer_size),
            agent,
            settings: train.clone(),
            seed,
            state: LoopState {
                env_steps: 0,
                episodes: 0,
                failed_episodes: 0,
                next_eval_step: train.eval_every_steps,
                next_checkpoint_step: train.checkpoint_every_steps,
                recent_returns: Vec::new(),
                last_eval: None,
                losses: LossWindow::default(),
            },
            run_dir,
            episode: None,
            started: 0,
            pending: None,
            logs,
            last_update: None,
        })
    }

    /// Continues the run in `run_dir` from its checkpoint. `train` overrides the saved loop
    /// settings (e.g. a larger `total_steps`); the agent settings always come from the
    /// checkpoint. The policy export is rewritten from the checkpoint.
    ///
    /// # Errors
    /// [`Error::RunFolderLock`] if another process trains in `run_dir`,
    /// [`Error::NoCheckpoint`], the checkpoint errors of [`Agent::load`], and
    /// [`Error::ShapeMismatch`] if `env` has other dimensions than the checkpointed run.
    pub fn resume(
        run_dir: impl Into<PathBuf>,
        env: E,
        train: Option<&TrainSettings>,
    ) -> Result<Self> {
        Self::resume_with_envs(run_dir, vec![env], train)
    }

    /// Continues the run in `run_dir` on several environments (as [`Trainer::resume`]). The run
    /// continues exactly as the uninterrupted one would have when the environment count is the
    /// one it was checkpointed with.
    ///
    /// # Errors
    /// As [`Trainer::resume`], and [`Error::InvalidSetting`] if `envs` does not hold as many
    /// environments as the (saved or given) settings' `num_envs`.
    pub fn resume_with_envs(
        run_dir: impl Into<PathBuf>,
        envs: Vec<E>,
        train: Option<&TrainSettings>,
    ) -> Result<Self> {
        let (env_od, env_ad) = env_dims(&envs)?;
        let run_dir = run_dir.into();
        let path = run_dir.join(CHECKPOINT_FILE);
        if !path.exists() {
            return Err(Error::NoCheckpoint { dir: run_dir });
        }
        let lock = lock_run_folder(&run_dir)?;
        let (meta, mut r) = checkpoint::open::<TrainerMeta>(&path, "trainer")?;
        let env_id = envs[0].id();
        if !meta.env_id.is_empty() && !env_id.is_empty() && meta.env_id != env_id {
            return Err(Error::OtherEnvironment {
                path,
                recorded: meta.env_id,
                found: env_id,
            });
        }
        let agent = Agent::from_parts(meta.agent, &mut r)?;
        agent.check_dims(env_od, env_ad)?;
        let (od, ad) = (agent.obs_dim(), agent.act_dim());
        let buffer = match &meta.replay {
            Some(rm) => {
                let n = rm.len;
                let too_large = || Error::ShapeMismatch {
                    what: "replay buffer length",
                    found: n.to_string(),
                    expected: "a length whose arrays fit in memory".into(),
                };
                let (n_obs, n_act) = (
                    n.checked_mul(od).ok_or_else(too_large)?,
                    n.checked_mul(ad).ok_or_else(too_large)?,
                );
                let obs = r.f32("replay_obs", n_obs)?;
                let next_obs = r.f32("replay_next_obs", n_obs)?;
                let action = r.f32("replay_action", n_act)?;
                let reward = r.f32("replay_reward", n)?;
                let term = r.f32("replay_terminated", n)?;
                ReplayBuffer::from_parts(
                    od,
                    ad,
                    rm.capacity,
                    rm.next,
                    obs,
                    next_obs,
                    action,
                    reward,
                    term,
                )?
            }
            None => ReplayBuffer::new(od, ad, agent.settings().buffer_size),
        };
        r.finish()?;
        check_replay_fits(agent.settings().buffer_size, od, ad)?;
        let settings = train.cloned().unwrap_or(meta.train);
        settings.validate()?;
        check_env_count(&settings, envs.len())?;
        agent
            .policy()
            .with_env_id(env_id)
            .save(&run_dir.join(POLICY_FILE))?;
        let step = meta.state.env_steps;
        for name in ["episodes.csv", "losses.csv", "eval.csv"] {
            truncate_log(&run_dir.join(name), step)?;
        }
        let logs = Logs {
            episodes: open_log(&run_dir.join("episodes.csv"), EPISODES_HEADER, false)?,
            losses: open_log(&run_dir.join("losses.csv"), LOSSES_HEADER, false)?,
            eval: open_log(&run_dir.join("eval.csv"), EVAL_HEADER, false)?,
        };
        Ok(Self {
            _lock: lock,
            envs,
            agent,
            buffer,
            settings,
            seed: meta.seed,
            run_dir,
            started: meta.state.episodes,
            state: meta.state,
            episode: None,
            pending: None,
            logs,
            last_update: None,
        })
    }

    /// The agent.
    pub fn agent(&self) -> &Agent {
        &self.agent
    }

    /// The replay buffer.
    pub fn buffer(&self) -> &ReplayBuffer {
        &self.buffer
    }

    /// The (first) environment.
    pub fn env(&self) -> &E {
        &self.envs[0]
    }

    /// The environments, in the order each round steps them.
    pub fn envs(&self) -> &[E] {
        &self.envs
    }

    /// Environment steps so far.
    pub fn env_steps(&self) -> u64 {
        self.state.env_steps
    }

    /// Finished training episodes so far.
    pub fn episodes(&self) -> u64 {
        self.state.episodes
    }

    /// The run folder.
    pub fn run_dir(&self) -> &Path {
        &self.run_dir
    }

    fn log_io(&self, name: &str) -> impl Fn(std::io::Error) -> Error + '_ {
        let p = self.run_dir.join(name);
        move |e| Error::io(&p, e)
    }

    /// Whether an evaluation or a checkpoint is due (they run once every environment has
    /// finished its episode; no new episode starts meanwhile).
    fn bookkeeping_due(&self) -> bool {
        let t = self.state.env_steps;
        let (e, c) = (
            self.settings.eval_every_steps,
            self.settings.checkpoint_every_steps,
        );
        (e > 0 && t >= self.state.next_eval_step) || (c > 0 && t >= self.state.next_checkpoint_step)
    }

    /// Adds one update's diagnostics to the loss window, writing a `losses.csv` row when it is
    /// full.
    fn log_update(&mut self, st: UpdateStats) -> Result<()> {
        self.last_update = Some(st);
        let t = self.state.env_steps;
        let w = &mut self.state.losses;
        w.n += 1;
        w.sum.critic_loss += st.critic_loss;
        w.sum.actor_loss += st.actor_loss;
        w.sum.alpha += st.alpha;
        w.sum.alpha_loss += st.alpha_loss;
        w.sum.entropy += st.entropy;
        w.sum.mean_q += st.mean_q;
        if w.n >= self.settings.log_losses_every_updates {
            let n = w.n as f64;
            let m = w.sum;
            writeln!(
                self.logs.losses,
                "{t},{},{},{},{},{},{},{}",
                self.agent.updates(),
                m.critic_loss / n,
                m.actor_loss / n,
                m.alpha / n,
                m.alpha_loss / n,
                m.entropy / n,
                m.mean_q / n
            )
            .map_err(self.log_io("losses.csv"))?;
            self.state.losses = LossWindow::default();
        }
        Ok(())
    }

    /// Logs a finished training episode.
    fn finish_episode(&mut self, rec: &EpisodeRecord, observer: &mut dyn Observer) -> Result<()> {
        writeln!(
            self.logs.episodes,
            "{},{},{},{},{},{}",
            rec.env_steps,
            rec.episode,
            rec.ret,
            rec.length,
            u8::from(rec.terminated),
            u8::from(rec.failed)
        )
        .map_err(self.log_io("episodes.csv"))?;
        self.state.episodes += 1;
        self.state.failed_episodes += u64::from(rec.failed);
        self.state.recent_returns.push(rec.ret);
        let w = self.settings.mean_return_window;
        if self.state.recent_returns.len() > w {
            let extra = self.state.recent_returns.len() - w;
            self.state.recent_returns.drain(..extra);
        }
        observer.on_episode(rec);
        Ok(())
    }

    /// Writes `checkpoint.sac` and `policy.sacp` into the run folder (atomically) after flushing
    /// the logs. Returns the checkpoint path. (With several environments, a round collected and
    /// not yet stored is not in it; [`Trainer::run`] checkpoints when none is.)
    ///
    /// # Errors
    /// I/O errors.
    pub fn save_checkpoint(&mut self) -> Result<PathBuf> {
        self.logs
            .episodes
            .flush()
            .map_err(self.log_io("episodes.csv"))?;
        self.logs
            .losses
            .flush()
            .map_err(self.log_io("losses.csv"))?;
        self.logs.eval.flush().map_err(self.log_io("eval.csv"))?;
        let with_replay = self.settings.save_replay_buffer;
        let meta = TrainerMeta {
            env_id: self.envs[0].id(),
            agent: self.agent.meta(),
            train: self.settings.clone(),
            seed: self.seed,
            state: self.state.clone(),
            replay: with_replay.then(|| ReplayMeta {
                capacity: self.buffer.capacity(),
                next: self.buffer.write_position(),
                len: self.buffer.len(),
            }),
        };
        let mut arrays = self.agent.arrays();
        if with_replay {
            let b = &self.buffer;
            arrays.push(("replay_obs", ArrayRef::F32(&b.obs)));
            arrays.push(("replay_next_obs", ArrayRef::F32(&b.next_obs)));
            arrays.push(("replay_action", ArrayRef::F32(&b.action)));
            arrays.push(("replay_reward", ArrayRef::F32(&b.reward)));
            arrays.push(("replay_terminated", ArrayRef::F32(&b.terminated)));
        }
        let path = self.run_dir.join(CHECKPOINT_FILE);
        checkpoint::write(&path, "trainer", &meta, &arrays)?;
        self.agent
            .policy()
            .with_env_id(self.envs[0].id())
            .save(&self.run_dir.join(POLICY_FILE))?;
        Ok(path)
    }
}

impl<E: Env + Send> Trainer<E> {
    /// Runs `episodes` deterministic episodes on the evaluation seeds, spread over the
    /// environments (episode `i` on environment `i % num_envs`; the result does not depend on
    /// the count). Training episodes in progress are abandoned. Needs an environment that ends
    /// its episodes.
    ///
    /// # Errors
    /// Environment errors, non-finite observations.
    pub fn evaluate(&mut self, episodes: usize) -> Result<EvalRecord> {
        self.abandon_episodes();
        let policy = self.agent.policy();
        let (od, steps, seed) = (self.agent.obs_dim(), self.state.env_steps, self.seed);
        let n = self.envs.len();
        let jobs = (0..n)
            .map(|k| Some((k..episodes).step_by(n).collect::<Vec<_>>()))
            .collect();
        let per_env = par_envs(&mut self.envs, jobs, |env, ids: Vec<usize>| {
            ids.into_iter()
                .map(|i| {
                    Ok((
                        i,
                        eval_episode(env, &policy, eval_seed(seed, i as u64), od, steps)?,
                    ))
                })
                .collect::<Result<Vec<_>>>()
        });
        let mut rets = vec![0.0; episodes];
        for r in per_env.into_iter().flatten() {
            for (i, ret) in r? {
                rets[i] = ret;
            }
        }
        let n = rets.len().max(1) as f64;
        let mean = rets.iter().sum::<f64>() / n;
        let std = (rets.iter().map(|r| (r - mean).powi(2)).sum::<f64>() / n).sqrt();
        Ok(EvalRecord {
            env_steps: self.state.env_steps,
            episodes,
            mean_return: mean,
            std_return: std,
            min_return: rets.iter().copied().fold(f64::INFINITY, f64::min),
            max_return: rets.iter().copied().fold(f64::NEG_INFINITY, f64::max),
        })
    }

    /// Drops the training episodes in progress (and a collected round not yet stored); the
    /// next ones reuse their seeds.
    fn abandon_episodes(&mut self) {
        self.episode = None;
        self.pending = None;
        self.started = self.state.episodes;
    }

    fn record_eval(&mut self, observer: &mut dyn Observer) -> Result<EvalRecord> {
        let ev = self.evaluate(self.settings.eval_episodes)?;
        writeln!(
            self.logs.eval,
            "{},{},{},{},{},{}",
            ev.env_steps, ev.episodes, ev.mean_return, ev.std_return, ev.min_return, ev.max_return
        )
        .map_err(self.log_io("eval.csv"))?;
        self.logs.eval.flush().map_err(self.log_io("eval.csv"))?;
        self.state.last_eval = Some(ev.clone());
        observer.on_eval(&ev);
        Ok(ev)
    }

    /// With one environment: one environment step (starting an episode first if none runs), the
    /// gradient updates due after it, and the episode-end bookkeeping (logs, evaluation,
    /// checkpoint). With several: one round of whole episodes, one in every environment, while
    /// the previous round's transitions are stored and learned from (see
    /// [`TrainSettings::num_envs`]); [`Trainer::run`] stores the last round at its end.
    ///
    /// # Errors
    /// Environment errors, non-finite observations or rewards, I/O errors.
    pub fn step(&mut self, observer: &mut dyn Observer) -> Result<()> {
        if self.envs.len() == 1 {
            self.one_step(observer)
        } else {
            self.episode_round(observer)
        }
    }

    /// A round of the several-environment schedule. The environments each run a whole episode,
    /// in parallel, acting with the exploring policy as it is when the round begins and with
    /// noise from their episode's own random stream (so nothing depends on the threads' timing).
    /// Meanwhile the calling thread stores the previous round's transitions, in environment
    /// order, each followed by the updates due after it (as one environment would have had
    /// them). When an evaluation or a checkpoint is due after that, the round just collected is
    /// stored too and they run with no round in flight, which is where a resume starts again.
    fn episode_round(&mut self, observer: &mut dyn Observer) -> Result<()> {
        let sac = self.agent.settings();
        let random = self.state.env_steps < sac.learning_starts && sac.random_initial_actions;
        let explorer = self.agent.explorer();
        let first = self.started;
        let n = self.envs.len();
        let jobs = (first..).take(n).map(Some).collect();
        self.started += n as u64;
        let seed = self.seed;
        let mut envs = std::mem::take(&mut self.envs);
        let previous = self.pending.take();
        let (collected, stored) = std::thread::scope(|scope| {
            let collect = scope.spawn(|| {
                par_envs(&mut envs, jobs, |env, index: u64| {
                    explore_episode(env, &explorer, seed, index, random)
                })
            });
            let stored = match previous {
                Some(round) => self.store_round(round, observer),
                None => Ok(()),
            };
            (collect.join(), stored)
        });
        self.envs = envs;
        let collected = collected.unwrap_or_else(|panic| std::panic::resume_unwind(panic));
        stored?;
        self.pending = Some(Collected {
            first,
            episodes: collected,
        });
        if self.bookkeeping_due() {
            self.finish_rounds(observer)?;
            self.run_due_bookkeeping(observer)?;
        }
        Ok(())
    }

    /// Stores the round in flight (the several-environment schedule), if any.
    fn finish_rounds(&mut self, observer: &mut dyn Observer) -> Result<()> {
        if let Some(round) = self.pending.take() {
            self.store_round(round, observer)?;
        }
        // Episodes cut off by the step budget are not counted; their seeds are used again.
        self.started = self.state.episodes;
        Ok(())
    }

    /// Stores a collected round's transitions in environment order, each followed by the
    /// updates due after it; transitions beyond `total_steps` are dropped with their episodes.
    fn store_round(&mut self, round: Collected, observer: &mut dyn Observer) -> Result<()> {
        let sac = self.agent.settings().clone();
        let od = self.agent.obs_dim();
        for (index, ep) in (round.first..).zip(round.episodes.into_iter().flatten()) {
            let ep = ep?;
            check_obs(&ep.first_obs, 0.0, od, self.state.env_steps)?;
            self.agent.observe(&ep.first_obs);
            let mut obs = &ep.first_obs;
            let (mut ret, mut len) = (0.0, 0);
            for (i, (action, s)) in ep.steps.iter().enumerate() {
                if self.state.env_steps >= self.settings.total_steps {
                    return Ok(());
                }
                check_step(s, od, self.state.env_steps)?;
                self.store_step(obs, action, s, &sac)?;
                obs = &s.obs;
                ret += s.reward;
                len += 1;
                if i + 1 == ep.steps.len() && (s.terminated || s.truncated) {
                    self.end_episode(index, ret, len, s, observer)?;
                }
            }
        }
        Ok(())
    }

    /// One step of the one environment (a new episode first if none runs), its updates and the
    /// episode-end bookkeeping.
    fn one_step(&mut self, observer: &mut dyn Observer) -> Result<()> {
        let od = self.agent.obs_dim();
        if self.episode.is_none() {
            let index = self.started;
            self.started += 1;
            let obs = self.envs[0]
                .reset(episode_seed(self.seed, index))
                .map_err(env_err::<E>)?;
            self.agent.begin_episode();
            check_obs(&obs, 0.0, od, self.state.env_steps)?;
            self.agent.observe(&obs);
            self.episode = Some(Episode {
                index,
                obs,
                ret: 0.0,
                len: 0,
            });
        }
        let sac = self.agent.settings().clone();
        let Some(ep) = self.episode.as_mut() else {
            return Ok(());
        };
        let action = if self.state.env_steps < sac.learning_starts && sac.random_initial_actions {
            self.agent.random_action()
        } else {
            self.agent.act(&ep.obs, false)?
        };
        let s = self.envs[0].step(&action).map_err(env_err::<E>)?;
        check_step(&s, od, self.state.env_steps)?;
        let Some(mut ep) = self.episode.take() else {
            return Ok(());
        };
        self.store_step(&ep.obs, &action, &s, &sac)?;
        ep.ret += s.reward;
        ep.len += 1;
        ep.obs.clone_from(&s.obs);
        if s.terminated || s.truncated {
            self.end_episode(ep.index, ep.ret, ep.len, &s, observer)?;
            self.run_due_bookkeeping(observer)?;
        } else {
            self.episode = Some(ep);
        }
        Ok(())
    }

    /// Stores the transition from `obs` by `action` to `s`, counts the step and runs the
    /// gradient updates due after it.
    fn store_step(
        &mut self,
        obs: &[f64],
        action: &[f64],
        s: &Step,
        sac: &SacSettings,
    ) -> Result<()> {
        self.buffer
            .push(obs, action, s.reward, &s.obs, s.terminated)?;
        self.agent.observe(&s.obs);
        self.state.env_steps += 1;
        let t = self.state.env_steps;
        if t > sac.learning_starts && t.is_multiple_of(sac.train_freq) {
            for _ in 0..sac.gradient_steps {
                let st = self.agent.update(&self.buffer)?;
                self.log_update(st)?;
            }
        }
        Ok(())
    }

    /// Logs episode `index`, which ended with the step `last` (return `ret` over `len` steps).
    fn end_episode(
        &mut self,
        index: u64,
        ret: f64,
        len: u64,
        last: &Step,
        observer: &mut dyn Observer,
    ) -> Result<()> {
        let rec = EpisodeRecord {
            env_steps: self.state.env_steps,
            episode: index,
            ret,
            length: len,
            terminated: last.terminated,
            failed: last.failed,
        };
        self.finish_episode(&rec, observer)
    }

    /// The evaluation and the checkpoint whose step has come (every environment is idle).
    fn run_due_bookkeeping(&mut self, observer: &mut dyn Observer) -> Result<()> {
        let t = self.state.env_steps;
        let every = self.settings.eval_every_steps;
        if every > 0 && t >= self.state.next_eval_step {
            while self.state.next_eval_step <= t {
                self.state.next_eval_step += every;
            }
            self.record_eval(observer)?;
        }
        let every = self.settings.checkpoint_every_steps;
        if every > 0 && t >= self.state.next_checkpoint_step {
            while self.state.next_checkpoint_step <= t {
                self.state.next_checkpoint_step += every;
            }
            let p = self.save_checkpoint()?;
            observer.on_checkpoint(t, &p);
        }
        Ok(())
    }

    /// Trains until `total_steps` (with several environments, the transitions of the last
    /// rounds beyond it are dropped), then evaluates (if `eval_episodes > 0`) and writes the final checkpoint.
    /// Episodes still running at the end are dropped.
    ///
    /// # Errors
    /// As [`Trainer::step`].
    pub fn run(&mut self, observer: &mut dyn Observer) -> Result<TrainSummary> {
        let start = Instant::now();
        let mut last = (Instant::now(), self.state.env_steps, self.agent.updates());
        let every = self.settings.progress_every_steps;
        let mut next_progress = (self.state.env_steps / every + 1) * every;
        while self.state.env_steps < self.settings.total_steps {
            self.step(observer)?;
            if self.state.env_steps >= self.settings.total_steps {
                self.finish_rounds(observer)?;
            }
            if self.state.env_steps >= next_progress {
                while next_progress <= self.state.env_steps {
                    next_progress += every;
                }
                let dt = last.0.elapsed().as_secs_f64().max(1e-9);
                let rr = &self.state.recent_returns;
                let p = Progress {
                    env_steps: self.state.env_steps,
                    total_steps: self.settings.total_steps,
                    episodes: self.state.episodes,
                    updates: self.agent.updates(),
                    mean_return: (!rr.is_empty()).then(|| rr.iter().sum::<f64>() / rr.len() as f64),
                    updates_per_s: (self.agent.updates() - last.2) as f64 / dt,
                    steps_per_s: (self.state.env_steps - last.1) as f64 / dt,
                    last_update: self.last_update,
                    last_eval: self.state.last_eval.clone(),
                };
                observer.on_progress(&p);
                last = (Instant::now(), self.state.env_steps, self.agent.updates());
            }
        }
        let t = self.state.env_steps;
        let final_eval = match &self.state.last_eval {
            Some(ev) if ev.env_steps == t => Some(ev.clone()),
            _ if self.settings.eval_episodes > 0 => Some(self.record_eval(observer)?),
            _ => None,
        };
        let p = self.save_checkpoint()?;
        observer.on_checkpoint(self.state.env_steps, &p);
        Ok(TrainSummary {
            env_steps: self.state.env_steps,
            episodes: self.state.episodes,
            updates: self.agent.updates(),
            failed_episodes: self.state.failed_episodes,
            final_eval,
            wall_s: start.elapsed().as_secs_f64(),
        })
    }
}

fn env_err<E: Env>(e: E::Error) -> Error {
    Error::Env {
        source: Box::new(e),
    }
}

/// Checks an observation (and reward) from the environment at training step `step`.
fn check_obs(obs: &[f64], reward: f64, obs_dim: usize, step: u64) -> Result<()> {
    if obs.len() != obs_dim {
        return Err(Error::LengthMismatch {
            what: "observation from the environment",
            expected: obs_dim,
            got: obs.len(),
        });
    }
    if !finite(obs) {
        return Err(Error::NonFinite {
            what: "observation",
            step,
        });
    }
    if !reward.is_finite() {
        return Err(Error::NonFinite {
            what: "reward",
            step,
        });
    }
    Ok(())
}

fn check_step(s: &Step, obs_dim: usize, step: u64) -> Result<()> {
    check_obs(&s.obs, s.reward, obs_dim, step)
}

/// A round of the several-environment schedule: one episode per environment, in order.
struct Collected {
    /// Index of the first environment's episode (the others follow).
    first: u64,
    episodes: Vec<Option<Result<Explored>>>,
}

/// One exploring episode, collected by an environment thread.
struct Explored {
    first_obs: Vec<f64>,
    /// Each step's action and what the environment returned.
    steps: Vec<(Vec<f64>, Step)>,
}

/// Seed of the exploration noise of training episode `k` when environments run in parallel.
fn noise_seed(run_seed: u64, k: u64) -> u64 {
    Rng::derived(run_seed ^ 0x0015_E000_0000_0003, k).next_u64()
}

/// Training episode `index` of a run on one environment thread: reset on its seed, then act with
/// `explorer` (or uniformly at random while `random`) until the episode ends.
fn explore_episode<E: Env>(
    env: &mut E,
    explorer: &crate::agent::Explorer,
    run_seed: u64,
    index: u64,
    random: bool,
) -> Result<Explored> {
    let first_obs = env
        .reset(episode_seed(run_seed, index))
        .map_err(env_err::<E>)?;
    let mut rng = Rng::new(noise_seed(run_seed, index));
    let ad = explorer.act_dim();
    let mut eps = vec![0.0f32; ad];
    if explorer.episode_noise() {
        rng.fill_normal(&mut eps);
    }
    let mut cache = crate::mlp::MlpCache::new();
    let mut steps: Vec<(Vec<f64>, Step)> = Vec::new();
    loop {
        let obs = steps.last().map_or(&first_obs, |(_, s)| &s.obs);
        let action = if random {
            (0..ad).map(|_| rng.uniform_in(-1.0, 1.0)).collect()
        } else {
            if !explorer.episode_noise() {
                rng.fill_normal(&mut eps);
            }
            explorer.act(obs, &eps, &mut cache)
        };
        if !finite(obs) {
            // The merge reports it, at its exact step.
            break;
        }
        let s = env.step(&action).map_err(env_err::<E>)?;
        let end = s.terminated || s.truncated;
        steps.push((action, s));
        if end {
            break;
        }
    }
    Ok(Explored { first_obs, steps })
}

/// One deterministic episode of `policy` from `seed`; its return.
fn eval_episode<E: Env>(
    env: &mut E,
    policy: &crate::Policy,
    seed: u64,
    obs_dim: usize,
    step: u64,
) -> Result<f64> {
    let mut obs = env.reset(seed).map_err(env_err::<E>)?;
    let mut ret = 0.0;
    loop {
        let a = policy.act(&obs)?;
        let s = env.step(&a).map_err(env_err::<E>)?;
        check_step(&s, obs_dim, step)?;
        ret += s.reward;
        obs = s.obs;
        if s.terminated || s.truncated {
            return Ok(ret);
        }
    }
}
