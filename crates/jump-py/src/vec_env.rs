//! `RustJumpVecEnv`: N [`jump_env::JumpEnv`]s stepped in parallel on a rayon pool with the GIL
//! released, with gymnasium's "next-step" autoreset: the step after an episode ends resets that
//! environment (its action is ignored) and returns the first observation of the new episode.
//!
//! It does not wrap [`jump_env::VecJumpEnv`], which can only reset all environments at once,
//! while autoreset needs one environment reset and the others stepped in the same parallel
//! call. Each environment is independent, so the results equal stepping them one by one.

use std::path::PathBuf;
use std::sync::{Mutex, MutexGuard};

use jump_env::{ACTION_DIM, JumpEnv, OBSERVATION_DIM};
use numpy::{PyArray1, PyArray2, PyReadonlyArrayDyn};
use pyo3::prelude::*;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rayon::prelude::*;

use crate::arrays::{array1, array2, check_finite, matrix};
use crate::env::build_env;
use crate::errors::{Error, Result};
use crate::settings::EnvArgs;

/// One environment of the batch and its autoreset state.
struct Slot {
    env: JumpEnv,
    /// Seeds of the autoreset episodes, drawn from the last explicit reset seed.
    seeds: ChaCha8Rng,
    /// The previous step ended the episode: the next step resets.
    needs_reset: bool,
    /// Whether an episode was ever started.
    started: bool,
}

struct Batch {
    slots: Vec<Slot>,
    pool: rayon::ThreadPool,
}

/// What one environment returned from a batched step.
struct Outcome {
    obs: Vec<f64>,
    reward: f64,
    terminated: bool,
    truncated: bool,
    report: Option<String>,
}

/// The observations, rewards, terminated and truncated flags, and the JSON episode reports
/// (for the environments whose episode ended in this step) of a batched step.
type BatchStep<'py> = (
    Bound<'py, PyArray2<f64>>,
    Bound<'py, PyArray1<f64>>,
    Bound<'py, PyArray1<bool>>,
    Bound<'py, PyArray1<bool>>,
    Vec<Option<String>>,
);

/// N jump environments stepped in Rust threads (the engine under `a1jump.JumpVecEnv`).
#[pyclass(frozen, name = "RustJumpVecEnv", module = "a1jump._a1jump")]
pub(crate) struct PyJumpVecEnv {
    batch: Mutex<Batch>,
    num_envs: usize,
}

impl PyJumpVecEnv {
    fn batch(&self) -> Result<MutexGuard<'_, Batch>> {
        self.batch.lock().map_err(|_| Error::Poisoned)
    }
}

fn autoreset_rng(seed: u64) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    // A stream of its own, so the autoreset seeds are not the numbers the episode itself draws
    // from the same seed.
    rng.set_stream(1);
    rng
}

#[pymethods]
impl PyJumpVecEnv {
    /// See `a1jump.JumpVecEnv` for the arguments.
    #[new]
    #[pyo3(signature = (num_envs, *, threads=None, settings_json=None, noise=None,
        limit_mode=None, plant_limits=None, hold_seconds=1.0, trajectories=None,
        max_violation=jump_env::MAX_ACCEPTED_VIOLATION,
        reference_index=None, robot=None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        num_envs: usize,
        threads: Option<usize>,
        settings_json: Option<&str>,
        noise: Option<&str>,
        limit_mode: Option<&str>,
        plant_limits: Option<&str>,
        hold_seconds: f64,
        trajectories: Option<Vec<PathBuf>>,
        max_violation: f64,
        reference_index: Option<usize>,
        robot: Option<PathBuf>,
    ) -> PyResult<Self> {
        if !(1..=1024).contains(&num_envs) {
            return Err(Error::Argument {
                name: "num_envs",
                reason: format!("{num_envs} is not in [1, 1024]"),
            }
            .into());
        }
        let cores = std::thread::available_parallelism().map_or(1, usize::from);
        let threads = threads.unwrap_or_else(|| num_envs.min(cores));
        if !(1..=256).contains(&threads) {
            return Err(Error::Argument {
                name: "threads",
                reason: format!("{threads} is not in [1, 256]"),
            }
            .into());
        }
        let args = EnvArgs {
            robot: robot.as_deref(),
            settings_json,
            noise,
            limit_mode,
            plant_limits,
        };
        let slots = (0..num_envs)
            .map(|_| {
                Ok(Slot {
                    env: build_env(
                        &args,
                        hold_seconds,
                        trajectories.as_deref().map(|p| (p, max_violation)),
                        reference_index,
                    )?,
                    seeds: autoreset_rng(0),
                    needs_reset: false,
                    started: false,
                })
            })
            .collect::<Result<Vec<_>>>()?;
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .map_err(|e| Error::Argument {
                name: "threads",
                reason: e.to_string(),
            })?;
        Ok(Self {
            batch: Mutex::new(Batch { slots, pool }),
            num_envs,
        })
    }

    /// Number of environments.
    #[getter]
    fn num_envs(&self) -> usize {
        self.num_envs
    }

    /// Number of threads of the pool.
    #[getter]
    fn threads(&self) -> PyResult<usize> {
        Ok(self.batch()?.pool.current_num_threads())
    }

    /// Resets environment `i` with `seeds[i]`; returns the observations, shape (N, 780).
    fn reset<'py>(&self, py: Python<'py>, seeds: Vec<u64>) -> PyResult<Bound<'py, PyArray2<f64>>> {
        if seeds.len() != self.num_envs {
            return Err(Error::Shape {
                what: "seeds",
                expected: format!("({},)", self.num_envs),
                got: vec![seeds.len()],
            }
            .into());
        }
        let obs = py.detach(|| -> Result<Vec<f64>> {
            let mut guard = self.batch()?;
            let batch = &mut *guard;
            let slots = &mut batch.slots;
            let per_env = batch.pool.install(|| {
                slots
                    .par_iter_mut()
                    .zip(&seeds)
                    .map(|(slot, &seed)| {
                        let obs = slot.env.reset_episode(seed)?;
                        slot.seeds = autoreset_rng(seed);
                        slot.needs_reset = false;
                        slot.started = true;
                        Ok(obs)
                    })
                    .collect::<Result<Vec<_>>>()
            })?;
            Ok(per_env.concat())
        })?;
        Ok(array2(py, self.num_envs, obs)?)
    }

    /// Steps every environment (autoresetting those whose episode ended in the previous step);
    /// `actions` has shape (N, 12). Returns `(obs (N, 780), rewards (N,), terminated (N,),
    /// truncated (N,), reports)` with `reports[i]` the JSON episode report when environment i's
    /// episode ended in this step.
    fn step<'py>(
        &self,
        py: Python<'py>,
        actions: PyReadonlyArrayDyn<'py, f64>,
    ) -> PyResult<BatchStep<'py>> {
        let n = self.num_envs;
        let actions = matrix("actions", &actions, n, ACTION_DIM)?;
        // Checked before anything moves, so bad input never leaves the batch half-stepped.
        check_finite("actions", &actions)?;
        let outcomes = py.detach(|| -> Result<Vec<Outcome>> {
            let mut guard = self.batch()?;
            let batch = &mut *guard;
            if let Some(i) = batch.slots.iter().position(|s| !s.started) {
                return Err(jump_env::Error::InvalidAction {
                    reason: format!("environment {i} was never reset (call reset first)"),
                }
                .into());
            }
            let slots = &mut batch.slots;
            batch.pool.install(|| {
                slots
                    .par_iter_mut()
                    .zip(actions.par_chunks(ACTION_DIM))
                    .map(|(slot, action)| step_slot(slot, action))
                    .collect()
            })
        })?;
        let mut obs = Vec::with_capacity(n * OBSERVATION_DIM);
        let mut rewards = Vec::with_capacity(n);
        let mut terminated = Vec::with_capacity(n);
        let mut truncated = Vec::with_capacity(n);
        let mut reports = Vec::with_capacity(n);
        for o in outcomes {
            obs.extend_from_slice(&o.obs);
            rewards.push(o.reward);
            terminated.push(o.terminated);
            truncated.push(o.truncated);
            reports.push(o.report);
        }
        Ok((
            array2(py, n, obs)?,
            array1(py, rewards),
            array1(py, terminated),
            array1(py, truncated),
            reports,
        ))
    }
}

fn step_slot(slot: &mut Slot, action: &[f64]) -> Result<Outcome> {
    if slot.needs_reset {
        let seed = slot.seeds.random::<u64>();
        let obs = slot.env.reset_episode(seed)?;
        slot.needs_reset = false;
        return Ok(Outcome {
            obs,
            reward: 0.0,
            terminated: false,
            truncated: false,
            report: None,
        });
    }
    let step = slot.env.step_episode(action)?;
    let done = step.terminated || step.truncated;
    slot.needs_reset = done;
    let report = if done {
        slot.env
            .last_report()
            .and_then(|r| serde_json::to_string(r).ok())
    } else {
        None
    };
    Ok(Outcome {
        obs: step.obs,
        reward: step.reward,
        terminated: step.terminated,
        truncated: step.truncated,
        report,
    })
}
