//! Replay of the optimized torques through the planar dynamics (RK4, 1 ms and 0.25 ms).
//! Slow (one full solve, about 1-2 min in release): run with
//! `cargo test --release -p jump-trajopt --test replay -- --ignored`.
#![allow(
    clippy::needless_range_loop,
    clippy::unwrap_used,
    clippy::expect_used,
    clippy::print_stdout
)]

use jump_trajopt::{JumpGoal, PlanarModel, TrajoptSettings, replay, solve};

#[test]
#[ignore = "slow: cargo test --release -p jump-trajopt --test replay -- --ignored"]
fn replayed_torques_land_within_2_cm() {
    let m = PlanarModel::a1();
    let sol = solve(
        &m,
        &TrajoptSettings::default(),
        JumpGoal { x_m: 0.6, z_m: 0.0 },
        None,
    )
    .unwrap();
    assert!(
        sol.stats.violation_inf < 1e-5,
        "{:?} {}",
        sol.status,
        sol.stats.violation_inf
    );
    for dt in [0.001, 0.00025] {
        let r = replay(&m, &sol, dt);
        println!("dt {dt}: {r:?}");
        assert!(r.landing_error_m < 0.02, "dt {dt}: {r:?}");
    }
}
