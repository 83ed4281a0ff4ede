//! The extension module `a1jump._a1jump`: classes, functions and constants.

use jump_env::{ACTION_DIM, HISTORY_LEN, NoisePreset, OBSERVATION_DIM, STATE_DIM, STATE_FIELDS};
use motor_limits::LimitMode;
use pyo3::prelude::*;

use crate::env::PyJumpEnv;
use crate::errors::SimulationError;
use crate::gap::{analyze_gap_json, record_gap_log};
use crate::limits::apply_limits;
use crate::trajopt::solve_jump_json;
use crate::vec_env::PyJumpVecEnv;

/// The observation layout of one state: `(name, length, scale)` per field, in order.
#[pyfunction]
fn state_fields() -> Vec<(&'static str, usize, f64)> {
    STATE_FIELDS
        .iter()
        .map(|f| (f.name, f.len, f.scale))
        .collect()
}

/// The Rust engine of the `a1jump` package.
#[pymodule]
fn _a1jump(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<PyJumpEnv>()?;
    m.add_class::<PyJumpVecEnv>()?;
    m.add_function(wrap_pyfunction!(apply_limits, m)?)?;
    m.add_function(wrap_pyfunction!(state_fields, m)?)?;
    m.add_function(wrap_pyfunction!(solve_jump_json, m)?)?;
    m.add_function(wrap_pyfunction!(record_gap_log, m)?)?;
    m.add_function(wrap_pyfunction!(analyze_gap_json, m)?)?;
    m.add("SimulationError", m.py().get_type::<SimulationError>())?;
    m.add("OBSERVATION_DIM", OBSERVATION_DIM)?;
    m.add("ACTION_DIM", ACTION_DIM)?;
    m.add("STATE_DIM", STATE_DIM)?;
    m.add("HISTORY_LEN", HISTORY_LEN)?;
    m.add(
        "NOISE_PRESETS",
        NoisePreset::ALL.map(NoisePreset::name).to_vec(),
    )?;
    m.add("LIMIT_MODES", LimitMode::ALL.map(LimitMode::name).to_vec())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
