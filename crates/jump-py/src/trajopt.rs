//! `solve_jump`: jump-trajopt's three-phase jump optimization for one goal.

use std::path::PathBuf;

use a1_model::RobotFolder;
use jump_trajopt::{JumpGoal, PlanarModel, TrajoptSettings, solve};
use pyo3::prelude::*;

use crate::errors::{Error, Result};
use crate::settings::overlay;

/// Solves the jump to `(x_m, z_m)` for `robot` (a robot folder; default the A1) with the GIL
/// released and returns the `Solution` as JSON; with `save_path`, also writes the 1 ms
/// trajectory file the env loads (`trajectories=`), recording the robot.
#[pyfunction]
#[pyo3(signature = (x_m, z_m, settings_json=None, save_path=None, robot=None))]
pub(crate) fn solve_jump_json(
    py: Python<'_>,
    x_m: f64,
    z_m: f64,
    settings_json: Option<&str>,
    save_path: Option<PathBuf>,
    robot: Option<PathBuf>,
) -> PyResult<String> {
    let folder = match &robot {
        Some(dir) => RobotFolder::load(dir).map_err(Error::from)?,
        None => RobotFolder::a1(),
    };
    let base = TrajoptSettings::for_robot(&folder);
    let settings = match settings_json {
        Some(json) => overlay(&base, json, "trajopt settings")?,
        None => base,
    };
    let json = py.detach(|| -> Result<String> {
        let model = PlanarModel::from_params(&folder.robot().planar_params());
        let solution = solve(&model, &settings, JumpGoal { x_m, z_m }, None)?;
        if let Some(path) = &save_path {
            solution.to_trajectory(folder.robot(), 0.001)?.save(path)?;
        }
        serde_json::to_string(&solution).map_err(|source| Error::Settings {
            what: "solution",
            path: String::new(),
            source,
        })
    })?;
    Ok(json)
}
