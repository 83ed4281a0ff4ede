//! Drawing and encoding costs. Run: `cargo bench -p jump-render --bench render`.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::hint::black_box;

use a1_model::Robot;
use criterion::{Criterion, criterion_group, criterion_main};
use jump_render::{Frame, Obstacle, View, encode_gif, render_sequence, render_side_view};

fn render(c: &mut Criterion) {
    let robot = Robot::a1();
    let stand = Frame::from_planar(
        0.0,
        robot.nominal_standing_height_m(),
        0.0,
        robot.home_pose(),
    );
    let obstacles = [
        Obstacle::block(0.17, 0.05, 0.05),
        Obstacle::platform(0.4, 1.0, 0.2),
    ];
    let view = View::default(); // 480 x 320
    c.bench_function("render_side_view 480x320", |b| {
        b.iter(|| render_side_view(&robot, black_box(&stand), &obstacles, &view).unwrap());
    });
    let img = render_side_view(&robot, &stand, &obstacles, &view).unwrap();
    c.bench_function("encode_png 480x320", |b| {
        b.iter(|| black_box(&img).encode_png().unwrap());
    });
    // a 1.2 s jump at 25 fps: 31 frames
    let frames: Vec<Frame> = (0..31).map(|k| stand.shifted_x(0.02 * k as f64)).collect();
    let images = render_sequence(&robot, &frames, &obstacles, &view).unwrap();
    let mut group = c.benchmark_group("gif");
    group.sample_size(10);
    group.bench_function("encode_gif 31 frames 480x320", |b| {
        b.iter(|| encode_gif(black_box(&images), 25.0).unwrap());
    });
    group.finish();
}

criterion_group!(benches, render);
criterion_main!(benches);
