//! N environments stepped in parallel on a thread pool of a chosen size, each with its own seed;
//! the results equal those of stepping them one after the other.

use rayon::prelude::*;
use sac::Step;

use crate::env::JumpEnv;
use crate::error::{Error, Result};

/// A batch of [`JumpEnv`]s on a dedicated rayon pool.
pub struct VecJumpEnv {
    envs: Vec<JumpEnv>,
    pool: rayon::ThreadPool,
}

impl std::fmt::Debug for VecJumpEnv {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("VecJumpEnv")
            .field("envs", &self.envs.len())
            .finish_non_exhaustive()
    }
}

impl VecJumpEnv {
    /// Wraps `envs` with a pool of `threads` threads.
    ///
    /// # Errors
    /// [`Error::InvalidSetting`] if `envs` is empty, `threads` is 0 or the pool cannot start.
    pub fn new(envs: Vec<JumpEnv>, threads: usize) -> Result<Self> {
        if envs.is_empty() || threads == 0 {
            return Err(Error::InvalidSetting {
                field: "vec_env",
                reason: format!("{} envs on {threads} threads", envs.len()),
            });
        }
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .map_err(|e| Error::InvalidSetting {
                field: "threads",
                reason: e.to_string(),
            })?;
        Ok(Self { envs, pool })
    }

    /// Number of environments.
    pub fn len(&self) -> usize {
        self.envs.len()
    }

    /// Always false (construction refuses an empty batch).
    pub fn is_empty(&self) -> bool {
        self.envs.is_empty()
    }

    /// The environments.
    pub fn envs(&self) -> &[JumpEnv] {
        &self.envs
    }

    /// Resets environment `i` with `seeds[i]`.
    ///
    /// # Errors
    /// The first environment error, or a length mismatch.
    pub fn reset(&mut self, seeds: &[u64]) -> Result<Vec<Vec<f64>>> {
        self.check_len(seeds.len())?;
        let envs = &mut self.envs;
        self.pool.install(|| {
            envs.par_iter_mut()
                .zip(seeds)
                .map(|(env, &s)| env.reset_episode(s))
                .collect()
        })
    }

    /// Steps environment `i` with `actions[i]`.
    ///
    /// # Errors
    /// The first environment error, or a length mismatch.
    pub fn step(&mut self, actions: &[Vec<f64>]) -> Result<Vec<Step>> {
        self.check_len(actions.len())?;
        let envs = &mut self.envs;
        self.pool.install(|| {
            envs.par_iter_mut()
                .zip(actions)
                .map(|(env, a)| env.step_episode(a))
                .collect()
        })
    }

    fn check_len(&self, got: usize) -> Result<()> {
        if got == self.envs.len() {
            Ok(())
        } else {
            Err(Error::InvalidAction {
                reason: format!("{} envs but {got} seeds/actions", self.envs.len()),
            })
        }
    }
}
