//! Bad input gives a clear error or status, never a panic or a hang.
#![allow(clippy::needless_range_loop, clippy::unwrap_used, clippy::expect_used)]

use jump_trajopt::{Error, JumpGoal, PlanarModel, SolveStatus, TrajoptSettings, solve};

#[test]
fn phase_duration_off_the_grid_is_an_error() {
    let mut s = TrajoptSettings::default();
    s.phases.flight_s = 0.405;
    let err = solve(
        &PlanarModel::a1(),
        &s,
        JumpGoal { x_m: 0.6, z_m: 0.0 },
        None,
    )
    .unwrap_err();
    assert!(
        matches!(
            err,
            Error::PhaseNotOnGrid {
                phase: "flight",
                ..
            }
        ),
        "{err}"
    );
}

#[test]
fn goal_outside_the_range_is_an_error() {
    let m = PlanarModel::a1();
    let s = TrajoptSettings::default();
    for goal in [
        JumpGoal { x_m: 2.0, z_m: 0.0 },
        JumpGoal { x_m: 0.6, z_m: 1.0 },
        JumpGoal {
            x_m: f64::NAN,
            z_m: 0.0,
        },
        // platform edge behind the front foot: too short for its height
        JumpGoal { x_m: 0.3, z_m: 0.3 },
    ] {
        let err = solve(&m, &s, goal, None).unwrap_err();
        assert!(
            matches!(err, Error::GoalOutOfRange { .. }),
            "{goal:?}: {err}"
        );
    }
}

#[test]
fn iteration_limit_is_a_status_with_the_violation() {
    let mut s = TrajoptSettings::default();
    s.sqp.max_iterations = 2;
    let sol = solve(
        &PlanarModel::a1(),
        &s,
        JumpGoal { x_m: 0.6, z_m: 0.0 },
        None,
    )
    .unwrap();
    assert_eq!(sol.status, SolveStatus::MaxIterations);
    assert_eq!(sol.stats.iterations, 2);
    assert!(sol.stats.violation_inf > 1e-6 && sol.stats.violation_inf.is_finite());
    // Hermite-Simpson: 51 + 31 + 41 grid knots and a midpoint knot in each of the 120 intervals
    assert_eq!(sol.knots.len(), 101 + 61 + 81);
    assert_eq!(sol.knots.iter().filter(|k| k.midpoint).count(), 120);
}

/// A jump far beyond the motors (1.2 m onto 0.6 m in 0.4 s of flight with a 10 N m torque
/// limit, 4 iterations): the elastic QPs keep a slack at the largest penalty, reported as `Infeasible` (or the
/// iteration limit), never a panic.
#[test]
fn unreachable_goal_is_reported_not_a_panic() {
    let mut m = PlanarModel::a1();
    m.joint_torque_limit_nm = 5.0;
    let mut s = TrajoptSettings::default();
    s.sqp.max_iterations = 4;
    let sol = solve(&m, &s, JumpGoal { x_m: 1.2, z_m: 0.6 }, None).unwrap();
    assert_ne!(sol.status, SolveStatus::Converged);
    assert!(
        sol.stats.violation_inf > 1e-3,
        "{}",
        sol.stats.violation_inf
    );
}
