//! Evaluating a controller over many seeded episodes, in parallel, with a summary table: the
//! feed-forward baseline (zero offsets) or any policy. The summary is jump-data's
//! [`jump_data::EvalSummary`].

use rayon::prelude::*;

use jump_data::EpisodeReport;
use jump_runner::ACTION_DIM;

use crate::env::JumpEnv;
use crate::error::{Error, Result};
use crate::reference::JumpReference;
use crate::settings::EnvSettings;

/// Maps an observation to an action in `[-1, 1]^12`. `Sync` so episodes can run on threads.
pub trait ActionSource: Sync {
    /// The action for `obs`.
    ///
    /// # Errors
    /// A description of what failed (e.g. a policy of the wrong input size).
    fn action(&self, obs: &[f64]) -> std::result::Result<Vec<f64>, String>;
}

/// The paper's feed-forward baseline: the tracking controller with no offsets.
#[derive(Clone, Copy, Debug, Default)]
pub struct FeedForward;

impl ActionSource for FeedForward {
    fn action(&self, _obs: &[f64]) -> std::result::Result<Vec<f64>, String> {
        Ok(vec![0.0; ACTION_DIM])
    }
}

impl ActionSource for sac::Policy {
    fn action(&self, obs: &[f64]) -> std::result::Result<Vec<f64>, String> {
        self.act(obs).map_err(|e| e.to_string())
    }
}

/// Runs one episode with `source` and returns its report.
///
/// # Errors
/// Environment errors, or [`Error::InvalidAction`] carrying the source's message.
pub fn run_episode(
    env: &mut JumpEnv,
    source: &dyn ActionSource,
    seed: u64,
) -> Result<EpisodeReport> {
    let mut obs = env.reset_episode(seed)?;
    loop {
        let action = source
            .action(&obs)
            .map_err(|reason| Error::InvalidAction { reason })?;
        let step = env.step_episode(&action)?;
        if step.terminated || step.truncated {
            break;
        }
        obs = step.obs;
    }
    env.last_report().cloned().ok_or(Error::NoEpisode)
}

/// Evaluates `source` on `robot` on `episodes` episodes with seeds `seed, seed + 1, ...`, on `threads`
/// threads (each with its own env); `progress` is called after each episode with the number
/// done. The reports come back in seed order, identical for any thread count.
///
/// # Errors
/// The first environment error.
#[allow(clippy::too_many_arguments)] // the evaluation's inputs, each its own
pub fn evaluate(
    robot: &a1_model::RobotFolder,
    settings: &EnvSettings,
    references: &[JumpReference],
    source: &dyn ActionSource,
    episodes: usize,
    seed: u64,
    threads: usize,
    progress: &(dyn Fn(usize) + Sync),
) -> Result<Vec<EpisodeReport>> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads.max(1))
        .build()
        .map_err(|e| Error::InvalidSetting {
            field: "threads",
            reason: e.to_string(),
        })?;
    let done = std::sync::atomic::AtomicUsize::new(0);
    pool.install(|| {
        (0..episodes)
            .into_par_iter()
            .map_init(
                || JumpEnv::with_robot(robot, settings.clone(), references.to_vec()),
                |env, i| {
                    let env = env.as_mut().map_err(|e| Error::InvalidSetting {
                        field: "env",
                        reason: e.to_string(),
                    })?;
                    let r = run_episode(env, source, seed + i as u64);
                    progress(done.fetch_add(1, std::sync::atomic::Ordering::Relaxed) + 1);
                    r
                },
            )
            .collect()
    })
}
