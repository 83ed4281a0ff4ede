//! The NLP interior point (`sqp.method = "interior-point"`, experimental): settings, statuses on
//! bad input, and (slow, ignored) library jumps converging cold:
//! `cargo test --release -p jump-trajopt --test interior_point -- --ignored`.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use jump_trajopt::{Error, JumpGoal, NlpMethod, PlanarModel, SolveStatus, TrajoptSettings, solve};

/// `Converged`, to the violation tolerance (1e-6, max norm).
fn assert_converged(sol: &jump_trajopt::Solution) {
    assert_eq!(sol.status, SolveStatus::Converged);
    assert!(
        sol.stats.violation_inf <= 1e-6,
        "{}",
        sol.stats.violation_inf
    );
}

fn interior_point() -> TrajoptSettings {
    let mut s = TrajoptSettings::default();
    s.sqp.method = NlpMethod::InteriorPoint;
    s
}

#[test]
fn method_is_a_setting_and_checked() {
    let s: TrajoptSettings =
        serde_json::from_str(r#"{"sqp": {"method": "interior-point", "barrier_tol": 1e-7}}"#)
            .unwrap();
    assert_eq!(s.sqp.method, NlpMethod::InteriorPoint);
    assert_eq!(s.sqp.barrier_tol, 1e-7);
    assert_eq!(TrajoptSettings::default().sqp.method, NlpMethod::Sqp);
    assert!(serde_json::from_str::<TrajoptSettings>(r#"{"sqp": {"method": "newton"}}"#).is_err());
    let mut bad = interior_point();
    bad.sqp.barrier_tol = 0.0;
    let err = solve(
        &PlanarModel::a1(),
        &bad,
        JumpGoal { x_m: 0.6, z_m: 0.0 },
        None,
    )
    .unwrap_err();
    assert!(
        matches!(
            err,
            Error::InvalidSetting {
                name: "sqp.barrier_tol",
                ..
            }
        ),
        "{err}"
    );
}

#[test]
fn iteration_limit_is_a_status_with_the_violation() {
    let mut s = interior_point();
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
    // one factorization per iteration at least (inertia corrections add more)
    assert!(sol.stats.qp_iterations >= 2, "{}", sol.stats.qp_iterations);
}

/// `solve_with_progress` runs the solver on rayon's pool but calls back on the caller's thread,
/// once per iteration in order, and returns what a call from inside the pool returns.
#[test]
fn progress_comes_back_on_the_calling_thread_in_order() {
    let mut s = interior_point();
    s.sqp.max_iterations = 3;
    let goal = JumpGoal { x_m: 0.6, z_m: 0.0 };
    let caller = std::thread::current().id();
    let mut seen = Vec::new();
    let sol = jump_trajopt::solve_with_progress(&PlanarModel::a1(), &s, goal, None, &mut |p| {
        assert_eq!(std::thread::current().id(), caller);
        seen.push(p.iteration);
    })
    .unwrap();
    assert_eq!(sol.stats.iterations, 3);
    assert_eq!(seen.len(), 3, "{seen:?}");
    assert!(seen.windows(2).all(|w| w[0] < w[1]), "{seen:?}");
    let mut inside = None;
    rayon::scope(|_| inside = Some(solve(&PlanarModel::a1(), &s, goal, None).unwrap()));
    let inside = inside.unwrap();
    assert_eq!(inside.stats.violation_inf, sol.stats.violation_inf);
    assert_eq!(inside.stats.cost, sol.stats.cost);
}

/// Far beyond the motors (as in `bad_input.rs`): a status, never a panic.
#[test]
fn unreachable_goal_is_reported_not_a_panic() {
    let mut m = PlanarModel::a1();
    m.joint_torque_limit_nm = 5.0;
    let mut s = interior_point();
    s.sqp.max_iterations = 4;
    let sol = solve(&m, &s, JumpGoal { x_m: 1.2, z_m: 0.6 }, None).unwrap();
    assert_ne!(sol.status, SolveStatus::Converged);
    assert!(
        sol.stats.violation_inf > 1e-3,
        "{}",
        sol.stats.violation_inf
    );
}

/// The hardest library jump (the SQP stops at 150 iterations on it): converges cold, to the
/// violation tolerance, in fewer than 100 iterations (59 measured). Model changes since the
/// interior point was written moved the cost from 10.337 to 10.4913 (measured at commit af0310c
/// and after it).
#[test]
#[ignore = "slow in debug: cargo test --release -p jump-trajopt --test interior_point -- --ignored"]
fn platform_jump_converges_cold() {
    let sol = solve(
        &PlanarModel::a1(),
        &interior_point(),
        JumpGoal { x_m: 0.7, z_m: 0.4 },
        None,
    )
    .unwrap();
    assert_converged(&sol);
    assert!(sol.stats.iterations < 100, "{}", sol.stats.iterations);
    assert!(
        (sol.stats.cost - 10.491).abs() < 0.01,
        "cost {}",
        sol.stats.cost
    );
}

/// A jump with lift-off unloading (the SQP library's (0.8, 0.2) settings, 20 kN/s; the interior
/// point's own library settings unload it at 10 kN/s and add the acceleration cost, cost 7.276):
/// each foot's normal force is fixed at zero at lift-off. Left to the barrier with no room inside
/// (`|f_x| <= 0`), the friction-cone rows of those knots sent their multipliers to 1e51 and the
/// solve stopped at 150 iterations (cost 9.20, against the SQP's 7.04); with the force's `f_x`
/// fixed too it converges (90 iterations, cost 6.985 measured).
#[test]
#[ignore = "slow in debug: cargo test --release -p jump-trajopt --test interior_point -- --ignored"]
fn unloaded_liftoff_jump_converges_cold() {
    let goal = JumpGoal { x_m: 0.8, z_m: 0.2 };
    let mut s = interior_point();
    s.liftoff_unload_n_per_s = Some(20_000.0);
    let sol = solve(&PlanarModel::a1(), &s, goal, None).unwrap();
    assert_converged(&sol);
    assert!(sol.stats.cost < 7.04, "cost {}", sol.stats.cost);
}
