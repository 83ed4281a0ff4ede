//! `RustJumpEnv`: one [`jump_env::JumpEnv`] behind a mutex, stepped with the GIL released. The
//! gymnasium class `a1jump.JumpEnv` (Python) wraps it.

use std::path::PathBuf;
use std::sync::{Mutex, MutexGuard};
use std::time::Instant;

use jump_env::{ACTION_DIM, JumpEnv};
use numpy::ndarray::Array3;
use numpy::{IntoPyArray, PyArray1, PyArray3, PyReadonlyArrayDyn};
use pyo3::prelude::*;

use crate::arrays::{array1, vector};
use crate::errors::{Error, Result};
use crate::render::render_env;
use crate::settings::{EnvArgs, hold_references, trajectory_references};

/// One jump environment (the Rust engine under `a1jump.JumpEnv`).
#[pyclass(frozen, name = "RustJumpEnv", module = "a1jump._a1jump")]
pub(crate) struct PyJumpEnv {
    env: Mutex<JumpEnv>,
}

impl PyJumpEnv {
    fn env(&self) -> Result<MutexGuard<'_, JumpEnv>> {
        self.env.lock().map_err(|_| Error::Poisoned)
    }
}

/// Builds an environment from the constructor arguments (`trajectories`: the files and the
/// largest accepted violation of an unconverged one).
pub(crate) fn build_env(
    args: &EnvArgs<'_>,
    hold_seconds: f64,
    trajectories: Option<(&[PathBuf], f64)>,
    reference_index: Option<usize>,
) -> Result<JumpEnv> {
    let folder = args.folder()?;
    let settings = args.settings(&folder)?;
    let references = match trajectories {
        Some((paths, max_violation)) => {
            trajectory_references(folder.robot(), paths, max_violation)?
        }
        None => hold_references(folder.robot(), hold_seconds)?,
    };
    let mut env = JumpEnv::with_robot(&folder, settings, references)?;
    env.set_fixed_reference(reference_index)?;
    Ok(env)
}

#[pymethods]
impl PyJumpEnv {
    /// See `a1jump.JumpEnv` for the arguments.
    #[new]
    #[pyo3(signature = (*, settings_json=None, noise=None, limit_mode=None, plant_limits=None,
        hold_seconds=1.0, trajectories=None, max_violation=jump_env::MAX_ACCEPTED_VIOLATION,
        reference_index=None, robot=None))]
    #[allow(clippy::too_many_arguments)]
    fn new(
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
        let args = EnvArgs {
            robot: robot.as_deref(),
            settings_json,
            noise,
            limit_mode,
            plant_limits,
        };
        let env = build_env(
            &args,
            hold_seconds,
            trajectories.as_deref().map(|p| (p, max_violation)),
            reference_index,
        )?;
        Ok(Self {
            env: Mutex::new(env),
        })
    }

    /// Starts an episode with `seed`; returns the observation (780 float64).
    fn reset<'py>(&self, py: Python<'py>, seed: u64) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let obs = py.detach(|| -> Result<Vec<f64>> { Ok(self.env()?.reset_episode(seed)?) })?;
        Ok(array1(py, obs))
    }

    /// One policy step: `(obs, reward, terminated, truncated)`.
    fn step<'py>(
        &self,
        py: Python<'py>,
        action: PyReadonlyArrayDyn<'py, f64>,
    ) -> PyResult<(Bound<'py, PyArray1<f64>>, f64, bool, bool)> {
        let action = vector("action", &action, ACTION_DIM)?;
        let step = py.detach(|| -> Result<sac::Step> { Ok(self.env()?.step_episode(&action)?) })?;
        Ok((
            array1(py, step.obs),
            step.reward,
            step.terminated,
            step.truncated,
        ))
    }

    /// The current state (between episodes: the last episode's final state) drawn from the
    /// side, as a `(height, width, 3)` uint8 array; `RuntimeError` before the first `reset`.
    #[pyo3(signature = (width=480, height=320))]
    fn render<'py>(
        &self,
        py: Python<'py>,
        width: u32,
        height: u32,
    ) -> PyResult<Bound<'py, PyArray3<u8>>> {
        let img = py.detach(|| -> Result<jump_render::RgbImage> {
            render_env(&*self.env()?, width, height)
        })?;
        let shape = (img.height as usize, img.width as usize, 3);
        let array = Array3::from_shape_vec(shape, img.data).map_err(|e| Error::Argument {
            name: "width/height",
            reason: e.to_string(),
        })?;
        Ok(array.into_pyarray(py))
    }

    /// The last finished episode's report as JSON (None before the first episode ends).
    fn last_report_json(&self) -> PyResult<Option<String>> {
        let env = self.env()?;
        Ok(env
            .last_report()
            .and_then(|r| serde_json::to_string(r).ok()))
    }

    /// The resolved settings as JSON.
    fn settings_json(&self) -> PyResult<String> {
        let env = self.env()?;
        serde_json::to_string(env.settings()).map_err(|source| {
            Error::Settings {
                what: "env settings",
                path: String::new(),
                source,
            }
            .into()
        })
    }

    /// The references' names.
    fn reference_names(&self) -> PyResult<Vec<String>> {
        let env = self.env()?;
        Ok(env.references().iter().map(|r| r.name.clone()).collect())
    }

    /// Benchmark baseline: runs `steps` policy steps of all-zero actions in Rust alone (episodes
    /// reset with seeds `seed`, `seed + 1`, ...; resets included), the same loop a Python caller
    /// would run, and returns `(steps, episodes, seconds)`.
    fn rust_benchmark(
        &self,
        py: Python<'_>,
        steps: usize,
        seed: u64,
    ) -> PyResult<(usize, usize, f64)> {
        let out = py.detach(|| -> Result<(usize, usize, f64)> {
            let mut env = self.env()?;
            let action = [0.0; ACTION_DIM];
            let start = Instant::now();
            let mut episodes = 0;
            env.reset_episode(seed)?;
            for _ in 0..steps {
                let s = env.step_episode(&action)?;
                if s.terminated || s.truncated {
                    episodes += 1;
                    env.reset_episode(seed + episodes as u64)?;
                }
            }
            Ok((steps, episodes, start.elapsed().as_secs_f64()))
        })?;
        Ok(out)
    }
}
