//! ns per `MotorModel::apply` call for 12 motors, per mode, with limits inactive and active.
//! Run: `cargo bench -p motor-limits --bench apply`.
#![allow(missing_docs, clippy::unwrap_used)]

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use motor_limits::{LimitMode, MotorModel, MotorParams};

fn bench_apply(c: &mut Criterion) {
    let motors = MotorModel::new(MotorParams::a1()).unwrap();
    // Standing-like: small torques, slow joints; nothing is limited.
    let calm_t: [f64; 12] = std::array::from_fn(|i| 2.0 + 0.5 * i as f64);
    let calm_w: [f64; 12] = std::array::from_fn(|i| 0.1 * i as f64 - 0.5);
    // Take-off-like: big torques at speed; voltage, clip and power stages all act.
    let hard_t: [f64; 12] = std::array::from_fn(|i| if i % 2 == 0 { 45.0 } else { -38.0 });
    let hard_w: [f64; 12] = std::array::from_fn(|i| if i % 3 == 0 { 15.0 } else { -9.0 });
    let mut group = c.benchmark_group("apply_12_motors");
    for mode in LimitMode::ALL {
        for (case, t, w) in [("inactive", &calm_t, &calm_w), ("active", &hard_t, &hard_w)] {
            group.bench_function(format!("{mode}/{case}"), |b| {
                b.iter(|| {
                    let mut tau = *black_box(t);
                    let r = motors.apply(mode, &mut tau, black_box(w)).unwrap();
                    black_box((tau, r))
                })
            });
        }
    }
    group.finish();
}

criterion_group!(benches, bench_apply);
criterion_main!(benches);
