//! FK and Jacobian of all four A1 legs. Run: `cargo bench -p a1-model --bench kinematics`.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::hint::black_box;

use a1_model::{Leg, Robot};
use criterion::{Criterion, criterion_group, criterion_main};

fn kinematics(c: &mut Criterion) {
    let robot = Robot::a1();
    let q = robot.home_pose();
    c.bench_function("foot_position x4", |b| {
        b.iter(|| {
            let q = black_box(&q);
            Leg::ALL.map(|leg| robot.foot_position(leg, &leg.of(q)))
        });
    });
    c.bench_function("foot_jacobian x4", |b| {
        b.iter(|| {
            let q = black_box(&q);
            Leg::ALL.map(|leg| robot.foot_jacobian(leg, &leg.of(q)))
        });
    });
    c.bench_function("foot_position_and_jacobian x4", |b| {
        b.iter(|| {
            let q = black_box(&q);
            Leg::ALL.map(|leg| robot.foot_position_and_jacobian(leg, &leg.of(q)))
        });
    });
    let feet = robot.foot_positions(&q);
    c.bench_function("leg_ik x4", |b| {
        b.iter(|| {
            let feet = black_box(&feet);
            Leg::ALL.map(|leg| robot.leg_ik(leg, &feet[leg.index()]).unwrap())
        });
    });
}

criterion_group!(benches, kinematics);
criterion_main!(benches);
