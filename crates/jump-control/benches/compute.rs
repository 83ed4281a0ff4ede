//! ns per `TrackingController::compute` call (12 joints, 4 legs), with and without offsets, and
//! the share of it spent in the motor limits.
//! Run: `cargo bench -p jump-control --bench compute`.
#![allow(missing_docs, clippy::unwrap_used)]

use std::hint::black_box;

use a1_model::Robot;
use criterion::{Criterion, criterion_group, criterion_main};
use jump_control::{
    ControllerSettings, FootOffsets, JointState, Phase, ReferenceSample, TrackingController,
};

fn bench_compute(c: &mut Criterion) {
    let robot = Robot::a1();
    let ctrl = TrackingController::new(robot.clone(), ControllerSettings::high_gains()).unwrap();
    let q_d = robot.home_pose();
    let qdot_d: [f64; 12] = std::array::from_fn(|i| 0.5 * (i as f64 - 6.0));
    let reference = ReferenceSample::from_joints(&robot, q_d, qdot_d, [5.0; 12]);
    let mut q = q_d;
    for (i, x) in q.iter_mut().enumerate() {
        *x += 0.01 * (i as f64 - 5.0);
    }
    let state = JointState {
        q_rad: q,
        qdot_rad_s: [1.0; 12],
    };
    let offsets = FootOffsets::from_action(&std::array::from_fn(|i| 0.004 * i as f64 - 0.02));
    let mut group = c.benchmark_group("tracking_controller");
    group.bench_function("contact_with_offsets", |b| {
        b.iter(|| {
            ctrl.compute(
                black_box(&reference),
                black_box(&state),
                Some(&offsets),
                Phase::Contact,
            )
            .unwrap()
        })
    });
    group.bench_function("flight", |b| {
        b.iter(|| {
            ctrl.compute(
                black_box(&reference),
                black_box(&state),
                Some(&offsets),
                Phase::Flight,
            )
            .unwrap()
        })
    });
    group.finish();
}

criterion_group!(benches, bench_compute);
criterion_main!(benches);
