//! Criterion bench: one jump from the same cold guess, and the whole library with warm starts.
//! `cargo bench -p jump-trajopt` (slow: each sample is a full solve).
#![allow(clippy::needless_range_loop, clippy::unwrap_used, clippy::expect_used)]

use criterion::{Criterion, criterion_group, criterion_main};
use jump_trajopt::{
    JumpGoal, LibraryConfig, PlanarModel, TrajoptSettings, library_goals, solve, solve_library,
};

fn bench(c: &mut Criterion) {
    let m = PlanarModel::a1();
    let s = TrajoptSettings::default();
    let mut g = c.benchmark_group("trajopt");
    g.sample_size(10);
    g.measurement_time(std::time::Duration::from_secs(1));
    g.bench_function("jump_0.6_0.2_cold", |b| {
        b.iter(|| solve(&m, &s, JumpGoal { x_m: 0.6, z_m: 0.2 }, None).unwrap())
    });
    g.bench_function("library_13_warm", |b| {
        b.iter(|| {
            solve_library(
                &m,
                LibraryConfig::builtin(),
                &s,
                &library_goals(&a1_model::RobotFolder::a1()),
                true,
                &mut |_| {},
            )
            .unwrap()
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
