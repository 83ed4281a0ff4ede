//! A robot's jump library: its goals (`robot.toml`'s `[library]`; the A1's are the paper's 13),
//! their per-goal settings, and solving and saving them.

use std::path::{Path, PathBuf};

use crate::error::Result;
use crate::library_config::LibraryConfig;
use crate::model::PlanarModel;
use crate::settings::TrajoptSettings;
use crate::solution::{Solution, solve_with_progress};
use a1_model::RobotFolder;
use jump_data::JumpGoal;

/// The library goals of `robot`: its description's `[library] goals_m` (the A1: the paper's
/// 13 jumps, distance 0.5-0.8 m, height 0-0.4 m).
pub fn library_goals(robot: &RobotFolder) -> Vec<JumpGoal> {
    robot
        .description()
        .library
        .goals_m
        .iter()
        .map(|&[x_m, z_m]| JumpGoal { x_m, z_m })
        .collect()
}

/// The settings one library goal is solved with: `base` with the committed library file's
/// overrides for `goal` ([`LibraryConfig::builtin`], `assets/trajectories/library.toml`; see
/// [`LibraryConfig::settings`]). Four goals have their own. The highest jump, (0.7, 0.4), gets a
/// 0.4 s rear-leg push (0.1 s longer), plans 100 W below the battery's power limit, bounds each
/// motor's torque rate at 2500 N m/s and unloads each foot at 20 kN/s towards its lift-off (the
/// last two only where `base` leaves them unset).
///
/// Why: on the default settings that plan uses the whole 1290 W through the push, so the
/// tracked robot's feedback is cut by the controller's power stage, which scales every torque;
/// its trunk falls behind the plan, and the error, 0.03 rad at take-off, grows to about 0.15 rad
/// by touchdown and flips it over on the platform. With these four changes it lands in MuJoCo
/// with both gain sets (crate and `assets/trajectories/README.md`).
///
/// And (0.7, 0.3) is solved by the NLP interior point
/// ([`crate::NlpMethod::InteriorPoint`]): since the optimizer counts the hip motors' power the
/// SQP stalls on it at a violation of 1.2e-6 (300 iterations, warm) to 8.4e-5 (cold), while the
/// interior point converges cold to 1.1e-8 in 49 iterations, and that plan also lands in MuJoCo
/// with the low gains (the SQP's does not).
///
/// (0.6, 0.3) and (0.8, 0.2) unload each foot at 20 kN/s towards its lift-off (where `base`
/// leaves it unset). The default (0.6, 0.3) plan ends the rear-leg push at about
/// 120 N per A1 foot and cuts it to zero at the flight knot; MuJoCo's compliant foot cannot let
/// go at once (the rear feet stay loaded 3 ms into the planned flight, 110 N falling to 30 N),
/// and that impulse behind the centre of mass pitches the trunk nose-down: started at the plan's
/// own take-off state, it lands 0.08 rad more nose-down than planned on the ground, and within
/// 0.008 rad when lifted 2 m into the air (`jump-env`'s `segment_check`). The default (0.8, 0.2)
/// plan's rear feet chatter (lose and regain contact every few ms) in the last 35 ms of the
/// push. Unloaded, in MuJoCo under ideal conditions with high gains, (0.6, 0.3) lands within
/// 4.2 cm instead of 7.8 cm, and (0.8, 0.2) within 3.2 cm pitched 7.1 instead of 11.3 degrees
/// (with low gains 2.7 cm instead of 20 cm); costs +6 % and +5 %
/// (`assets/trajectories/README.md`).
///
/// When `base` plans with the NLP interior point (`sqp.method`), every jump also gets a small
/// cost on the joint accelerations (1e-7 s^3/rad^2, where `base`'s weight is 0, i.e. off), and
/// (0.8, 0.2) unloads at 10 kN/s (where `base` leaves it unset).
/// Why (docs/decisions/trajopt-solver.md, "NLP interior point"): without the acceleration cost the
/// interior point's flat and 0.1 m plans "ring" at the midpoints and replay open loop 0.25-0.37 rad
/// off in pitch (with it: 0.009-0.023 rad, +0.3-0.9 % cost); with 20 kN/s its (0.8, 0.2) plan lands
/// 16.4 degrees nose-up in MuJoCo (with 10 kN/s: 0.6 degrees).
pub fn library_settings(base: &TrajoptSettings, goal: JumpGoal) -> TrajoptSettings {
    LibraryConfig::builtin().settings(base, goal)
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

/// Solve every goal in order, each with `library.settings(settings, goal)` (the committed
/// library's per-goal settings with [`LibraryConfig::builtin`]). With
/// `warm_start`, each jump starts from the previous solution (shifted to the new goal) when that
/// one is feasible (violation <= 1e-4), on the same time grid and solved by the same method,
/// else from the cold guess.
///
/// # Errors
/// As [`crate::solve`] (bad settings or goals). Non-converged jumps are returned with their status.
pub fn solve_library(
    model: &PlanarModel,
    library: &LibraryConfig,
    settings: &TrajoptSettings,
    goals: &[JumpGoal],
    warm_start: bool,
    progress: &mut dyn FnMut(LibraryProgress),
) -> Result<Vec<Solution>> {
    let mut out: Vec<Solution> = Vec::with_capacity(goals.len());
    let mut previous: Option<TrajoptSettings> = None;
    let total = goals.len();
    for (index, &goal) in goals.iter().enumerate() {
        progress(LibraryProgress::Started { index, total, goal });
        let goal_settings = library.settings(settings, goal);
        let ws = if warm_start {
            usable_warm_start(previous.as_ref(), out.last(), &goal_settings)
        } else {
            None
        };
        let sol = solve_with_progress(model, &goal_settings, goal, ws, &mut |p| {
            progress(LibraryProgress::Iteration {
                index,
                iteration: p.iteration,
                violation_inf: p.violation_inf,
            });
        })?;
        out.push(sol);
        previous = Some(goal_settings);
        progress(LibraryProgress::Finished { index, total });
    }
    Ok(out)
}

/// Solves the jumps of `goals` each from the cold guess, two or more at once: the jumps share
/// rayon's thread pool with their own parallel parts (the knot rows of the Jacobian and Hessian,
/// the dissected KKT factorization), so while one jump is in a serial step another one uses
/// the idle core. Same per-jump settings (`library.settings`) and the same solutions as
/// [`solve_library`] with `warm_start = false` (each solve is independent of the others and of
/// the thread count). `progress` is called from the worker threads (`Iteration` events of
/// different jumps interleave); the solutions come back in the order of `goals`.
///
/// # Errors
/// The first error of any jump's solve (bad settings or goal).
pub fn solve_library_parallel(
    model: &PlanarModel,
    library: &LibraryConfig,
    settings: &TrajoptSettings,
    goals: &[JumpGoal],
    progress: &(dyn Fn(LibraryProgress) + Sync),
) -> Result<Vec<Solution>> {
    let total = goals.len();
    // Longest first (the platform jumps take 2-4x the flat ones' iterations), each worker taking
    // the next jump as it finishes one, so the last jumps do not leave a core idle.
    let mut order: Vec<usize> = (0..total).collect();
    order.sort_by(|&a, &b| {
        (goals[b].z_m, goals[b].x_m)
            .partial_cmp(&(goals[a].z_m, goals[a].x_m))
            .unwrap_or(std::cmp::Ordering::Equal)
    });
    let next = std::sync::atomic::AtomicUsize::new(0);
    let results: Vec<std::sync::OnceLock<Result<Solution>>> =
        (0..total).map(|_| std::sync::OnceLock::new()).collect();
    let solve_one = |index: usize| -> Result<Solution> {
        let goal = goals[index];
        progress(LibraryProgress::Started { index, total, goal });
        let goal_settings = library.settings(settings, goal);
        let sol = solve_with_progress(model, &goal_settings, goal, None, &mut |p| {
            progress(LibraryProgress::Iteration {
                index,
                iteration: p.iteration,
                violation_inf: p.violation_inf,
            });
        })?;
        progress(LibraryProgress::Finished { index, total });
        Ok(sol)
    };
    let workers = rayon::current_num_threads().clamp(1, total.max(1));
    rayon::scope(|scope| {
        for _ in 0..workers {
            scope.spawn(|_| {
                loop {
                    let k = next.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
                    let Some(&index) = order.get(k) else { break };
                    // each index is taken once, so the slot is empty
                    let _ = results[index].set(solve_one(index));
                }
            });
        }
    });
    // every index was taken by a worker (a worker's panic goes on from the scope); a slot left
    // empty would be solved here
    results
        .into_iter()
        .enumerate()
        .map(|(index, slot)| slot.into_inner().unwrap_or_else(|| solve_one(index)))
        .collect()
}

/// The previous solution (solved with `previous`) as the warm start of a jump solved with
/// `next`, if it is feasible (violation <= 1e-4), on the same time grid and for the same method
/// (a jump that changes the method starts cold, so the library does not depend on its order).
fn usable_warm_start<'a>(
    previous: Option<&TrajoptSettings>,
    last: Option<&'a Solution>,
    next: &TrajoptSettings,
) -> Option<&'a Solution> {
    let same_grid = previous.is_some_and(|p| {
        p.phases == next.phases
            && p.dt_s == next.dt_s
            && p.collocation == next.collocation
            && p.sqp.method == next.sqp.method
    });
    last.filter(|s| same_grid && s.stats.violation_inf <= 1e-4)
}

/// File name of a jump in the library directory: `jump_x0.60_z0.20.json`.
pub fn trajectory_file_name(goal: &JumpGoal) -> String {
    format!("jump_x{:.2}_z{:.2}.json", goal.x_m, goal.z_m)
}

/// Write each solution as a [`jump_data::JumpTrajectory`] (1 ms fine grid) into `dir`;
/// returns the paths.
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
        sol.to_trajectory(robot, 0.001)?.save(&path)?;
        paths.push(path);
    }
    Ok(paths)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::settings::NlpMethod;

    #[test]
    fn only_four_jumps_get_their_own_settings() {
        let base = TrajoptSettings::default();
        for goal in library_goals(&a1_model::RobotFolder::a1()) {
            let s = library_settings(&base, goal);
            assert!(s.validate().is_ok());
            if (goal.x_m, goal.z_m) == (0.7, 0.3) {
                let mut want = base.clone();
                want.sqp.method = NlpMethod::InteriorPoint;
                assert_eq!(s, want);
                continue;
            }
            if [(0.6, 0.3), (0.8, 0.2)].contains(&(goal.x_m, goal.z_m)) {
                let mut want = base.clone();
                want.liftoff_unload_n_per_s = Some(20_000.0);
                assert_eq!(s, want, "{goal:?}");
                continue;
            }
            if goal.z_m < 0.35 {
                assert_eq!(s, base, "{goal:?}");
                continue;
            }
            assert_eq!(s.phases.rear_contact_s, 0.4);
            assert_eq!(s.phases.double_contact_s, base.phases.double_contact_s);
            assert_eq!(s.motor.battery_power_w, 1190.0);
            assert_eq!(s.torque_rate_limit_nm_per_s, Some(2500.0));
            assert_eq!(s.liftoff_unload_n_per_s, Some(20_000.0));
            assert_eq!(s.sqp.method, NlpMethod::Sqp);
        }
        // settings the caller chose are kept
        let mine = TrajoptSettings {
            torque_rate_limit_nm_per_s: Some(4000.0),
            ..TrajoptSettings::default()
        };
        let s = library_settings(&mine, JumpGoal { x_m: 0.7, z_m: 0.4 });
        assert_eq!(s.torque_rate_limit_nm_per_s, Some(4000.0));
    }

    #[test]
    fn the_interior_point_library_gets_the_acceleration_cost_and_the_slower_unloading() {
        let base = TrajoptSettings {
            sqp: crate::settings::SqpSettings {
                method: NlpMethod::InteriorPoint,
                ..Default::default()
            },
            ..TrajoptSettings::default()
        };
        for goal in library_goals(&a1_model::RobotFolder::a1()) {
            let s = library_settings(&base, goal);
            assert!(s.validate().is_ok());
            assert_eq!(s.weights.joint_accel_sq, 1e-7, "{goal:?}");
            let unload = match (goal.x_m, goal.z_m) {
                (0.8, 0.2) => Some(10_000.0),
                (0.6, 0.3) | (0.7, 0.4) => Some(20_000.0),
                _ => None,
            };
            assert_eq!(s.liftoff_unload_n_per_s, unload, "{goal:?}");
        }
        // a weight or unloading rate the caller chose is kept
        let mut mine = base.clone();
        mine.weights.joint_accel_sq = 1e-6;
        mine.liftoff_unload_n_per_s = Some(15_000.0);
        let s = library_settings(&mine, JumpGoal { x_m: 0.8, z_m: 0.2 });
        assert_eq!(s.weights.joint_accel_sq, 1e-6);
        assert_eq!(s.liftoff_unload_n_per_s, Some(15_000.0));
        // and the SQP's library is untouched by it
        let s = library_settings(&TrajoptSettings::default(), JumpGoal { x_m: 0.8, z_m: 0.2 });
        assert_eq!(s.weights.joint_accel_sq, 0.0);
    }

    /// A warm start across a change of the time grid does not fit (`WarmStartMismatch`): the
    /// library starts such a jump cold instead.
    #[test]
    fn the_parallel_library_returns_the_serial_solutions_in_goal_order() {
        let mut s = TrajoptSettings::default();
        s.sqp.max_iterations = 2;
        let model = PlanarModel::a1();
        let goals = [
            JumpGoal { x_m: 0.6, z_m: 0.0 },
            JumpGoal { x_m: 0.5, z_m: 0.1 },
            JumpGoal { x_m: 0.7, z_m: 0.0 },
        ];
        let library = LibraryConfig::builtin();
        let serial = solve_library(&model, library, &s, &goals, false, &mut |_| {}).unwrap();
        let finished = std::sync::atomic::AtomicUsize::new(0);
        let parallel = solve_library_parallel(&model, library, &s, &goals, &|p| {
            if let LibraryProgress::Finished { .. } = p {
                finished.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
            }
        })
        .unwrap();
        assert_eq!(finished.into_inner(), 3);
        for (a, b) in serial.iter().zip(&parallel) {
            assert_eq!(a.goal, b.goal);
            assert_eq!(a.stats.iterations, b.stats.iterations);
            assert_eq!(
                a.stats.cost.to_bits(),
                b.stats.cost.to_bits(),
                "{:?}",
                a.goal
            );
        }
    }

    #[test]
    fn a_warm_start_on_another_grid_is_not_used() {
        let mut s = TrajoptSettings::default();
        s.sqp.max_iterations = 1;
        let model = PlanarModel::a1();
        let (g3, g4) = (
            JumpGoal { x_m: 0.7, z_m: 0.3 },
            JumpGoal { x_m: 0.7, z_m: 0.4 },
        );
        let mut sol = crate::solve(&model, &s, g3, None).unwrap();
        sol.stats.violation_inf = 0.0; // as if converged
        let (s3, s4) = (library_settings(&s, g3), library_settings(&s, g4));
        assert!(usable_warm_start(Some(&s3), Some(&sol), &s3).is_some());
        assert!(usable_warm_start(Some(&s3), Some(&sol), &s4).is_none());
        assert!(usable_warm_start(None, Some(&sol), &s3).is_none());
        assert!(matches!(
            crate::solve(&model, &s4, g4, Some(&sol)),
            Err(crate::Error::WarmStartMismatch { .. })
        ));
        // (0.7, 0.3) changes the method: not from its SQP neighbour either
        let s2 = library_settings(&s, JumpGoal { x_m: 0.7, z_m: 0.2 });
        assert!(usable_warm_start(Some(&s2), Some(&sol), &s2).is_some());
        assert!(usable_warm_start(Some(&s2), Some(&sol), &s3).is_none());
        sol.stats.violation_inf = 1e-3;
        assert!(usable_warm_start(Some(&s2), Some(&sol), &s2).is_none());
    }
}
