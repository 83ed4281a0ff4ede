//! Loading the references a jump episode tracks ([`JumpReference`], jump-control's) from
//! trajectory files, one or a library folder of them.

pub use a1_model::PlanarPose;
use a1_model::Robot;
pub use jump_control::{JumpReference, MAX_ACCEPTED_VIOLATION};

use crate::error::{Error, Result};

/// [`JumpReference::from_trajectory`] with this crate's errors: converts an optimized
/// trajectory file (its 1 ms `fine` samples) into a reference, accepted when the optimizer
/// converged or stopped at a constraint violation (max norm) of at most `max_violation` (e.g.
/// [`MAX_ACCEPTED_VIOLATION`]).
///
/// # Errors
/// [`Error::InvalidSetting`] for a `max_violation` that is NaN or negative;
/// [`Error::InvalidReference`] if the file does not fit `robot` (its `joint_names` are not the
/// robot's joints in order, or a joint angle lies far outside the joint's limits:
/// [`jump_data::JumpTrajectory::check_robot`]), or if the trajectory is infeasible, is not
/// sampled at 1 ms, or has no flight phase.
pub fn from_trajectory(
    robot: &Robot,
    name: &str,
    t: &jump_data::JumpTrajectory,
    max_violation: f64,
) -> Result<JumpReference> {
    check_max_violation(max_violation)?;
    Ok(JumpReference::from_trajectory(
        robot,
        name,
        t,
        max_violation,
    )?)
}

/// A `max_violation` (constraint violation, max norm) must be a number >= 0; infinity accepts
/// every stopped solve.
fn check_max_violation(max_violation: f64) -> Result<()> {
    if max_violation.is_nan() || max_violation < 0.0 {
        return Err(Error::InvalidSetting {
            field: "max_violation",
            reason: format!("{max_violation} must be a number >= 0"),
        });
    }
    Ok(())
}

/// Loads every `*.json` trajectory file in `dir` (sorted by file name) as references, each
/// accepted as in [`from_trajectory`] with `max_violation`; `dir` may also be one file.
///
/// # Errors
/// [`Error::InvalidSetting`] for a NaN or negative `max_violation`; [`Error::Library`] naming
/// the file for an unreadable or invalid file (unknown schema version, wrong shapes, time not
/// increasing, another robot's or a permuted `joint_names`, joint angles far outside the
/// robot's limits), [`Error::InvalidReference`] for a file that cannot be tracked, and an error
/// if the folder holds no trajectory.
pub fn load_library(
    robot: &Robot,
    dir: &std::path::Path,
    max_violation: f64,
) -> Result<Vec<JumpReference>> {
    load_each(robot, dir, max_violation, false).map(|(refs, _)| refs)
}

/// Like [`load_library`], but a file the optimizer did not solve (an [`Error::InvalidReference`]:
/// infeasible beyond `max_violation`, no flight, wrong sampling) is left out instead of failing
/// the whole library; the names and reasons of the files left out come back beside the
/// references. Unreadable or malformed files are still errors.
///
/// # Errors
/// As [`load_library`], and an error if no file is usable (with each file's reason).
pub fn load_library_skipping(
    robot: &Robot,
    dir: &std::path::Path,
    max_violation: f64,
) -> Result<(Vec<JumpReference>, Vec<String>)> {
    load_each(robot, dir, max_violation, true)
}

fn load_each(
    robot: &Robot,
    dir: &std::path::Path,
    max_violation: f64,
    skip_unsolved: bool,
) -> Result<(Vec<JumpReference>, Vec<String>)> {
    check_max_violation(max_violation)?;
    let library_error = |path: &std::path::Path, reason: String| Error::Library {
        path: path.display().to_string(),
        reason,
    };
    let mut files: Vec<_> = if dir.is_file() {
        vec![dir.to_path_buf()]
    } else {
        std::fs::read_dir(dir)
            .map_err(|e| library_error(dir, e.to_string()))?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|x| x == "json"))
            .collect()
    };
    files.sort();
    let (mut refs, mut skipped) = (Vec::new(), Vec::new());
    for p in &files {
        let t = jump_data::JumpTrajectory::load(p).map_err(|e| library_error(p, e.to_string()))?;
        // A file of another robot (or a permuted joint order, or angles in degrees) is
        // malformed for this one: an error, never left out as unsolved.
        t.check_robot(robot, &p.display().to_string())
            .map_err(|e| library_error(p, e.to_string()))?;
        let name = p
            .file_stem()
            .map_or("trajectory".into(), |s| s.to_string_lossy().into_owned());
        match from_trajectory(robot, &name, &t, max_violation) {
            Ok(r) => refs.push(r),
            Err(e @ Error::InvalidReference { .. }) if skip_unsolved => skipped.push(e.to_string()),
            Err(e) => return Err(e),
        }
    }
    if refs.is_empty() {
        let reason = if skipped.is_empty() {
            "no *.json trajectory file".to_owned()
        } else {
            format!(
                "no usable *.json trajectory file; all {} left out: {}",
                skipped.len(),
                skipped.join("; ")
            )
        };
        return Err(library_error(dir, reason));
    }
    Ok((refs, skipped))
}
