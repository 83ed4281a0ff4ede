//! The 13-jump library of the paper (distance 0.5-0.8 m, height 0-0.4 m).

use std::path::{Path, PathBuf};

use crate::error::Result;
use crate::model::PlanarModel;
use crate::settings::TrajoptSettings;
use crate::solution::{Solution, solve_with_progress};
use crate::trajectory::JumpTrajectory;
use crate::transcription::JumpGoal;

/// The 13 goals (x, z) in m: flat 0.5-0.8; onto 0.1 m at 0.5-0.7; 0.2 m at 0.6-0.8; 0.3 m at
/// 0.6-0.7; 0.4 m at 0.7 (higher platforms need longer jumps: the platform edge must stay ahead
/// of the initial front foot). Includes the hardware targets (0.6, 0.2), (0.6, 0), (0.7, 0.1).
pub const LIBRARY_GOALS: [(f64, f64); 13] = [
    (0.5, 0.0),
    (0.6, 0.0),
    (0.7, 0.0),
    (0.8, 0.0),
    (0.5, 0.1),
    (0.6, 0.1),
    (0.7, 0.1),
    (0.6, 0.2),
    (0.7, 0.2),
    (0.8, 0.2),
    (0.6, 0.3),
    (0.7, 0.3),
    (0.7, 0.4),
];

/// [`LIBRARY_GOALS`] as [`JumpGoal`]s.
pub fn library_goals() -> Vec<JumpGoal> {
    LIBRARY_GOALS
        .iter()
        .map(|&(x_m, z_m)| JumpGoal { x_m, z_m })
        .collect()
}

/// Progress of a library solve.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum LibraryProgress {
    /// Jump `index` of `total` is starting.
    Started {
        /// 0-based index.
        index: usize,
        /// Number of jumps.
        total: usize,
        /// Its goal.
        goal: JumpGoal,
    },
    /// One SQP iteration of jump `index` finished.
    Iteration {
        /// 0-based index.
        index: usize,
        /// SQP iteration.
        iteration: usize,
        /// Max-norm violation.
        violation_inf: f64,
    },
    /// Jump `index` finished.
    Finished {
        /// 0-based index.
        index: usize,
        /// Number of jumps.
        total: usize,
    },
}

/// Solve every goal in order. With `warm_start`, each jump starts from the previous solution
/// (shifted to the new goal) when that one is feasible (violation <= 1e-4), else from the cold
/// guess.
///
/// # Errors
/// As [`crate::solve`] (bad settings or goals). Non-converged jumps are returned with their status.
pub fn solve_library(
    model: &PlanarModel,
    settings: &TrajoptSettings,
    goals: &[JumpGoal],
    warm_start: bool,
    progress: &mut dyn FnMut(LibraryProgress),
) -> Result<Vec<Solution>> {
    let mut out: Vec<Solution> = Vec::with_capacity(goals.len());
    let total = goals.len();
    for (index, &goal) in goals.iter().enumerate() {
        progress(LibraryProgress::Started { index, total, goal });
        let ws = if warm_start {
            out.last().filter(|s| s.stats.violation_inf <= 1e-4)
        } else {
            None
        };
        let sol = solve_with_progress(model, settings, goal, ws, &mut |p| {
            progress(LibraryProgress::Iteration {
                index,
                iteration: p.iteration,
                violation_inf: p.violation_inf,
            });
        })?;
        out.push(sol);
        progress(LibraryProgress::Finished { index, total });
    }
    Ok(out)
}

/// File name of a jump in the library directory: `jump_x0.60_z0.20.json`.
pub fn trajectory_file_name(goal: &JumpGoal) -> String {
    format!("jump_x{:.2}_z{:.2}.json", goal.x_m, goal.z_m)
}

/// Write each solution as a [`JumpTrajectory`] (1 ms fine grid) into `dir`; returns the paths.
///
/// # Errors
/// I/O errors.
pub fn save_library(
    robot: &a1_model::Robot,
    dir: &Path,
    solutions: &[Solution],
) -> Result<Vec<PathBuf>> {
    std::fs::create_dir_all(dir).map_err(|source| crate::Error::Io {
        path: dir.to_path_buf(),
        source,
    })?;
    let mut paths = Vec::new();
    for sol in solutions {
        let path = dir.join(trajectory_file_name(&sol.goal));
        JumpTrajectory::from_solution(robot, sol, 0.001)?.save(&path)?;
        paths.push(path);
    }
    Ok(paths)
}
