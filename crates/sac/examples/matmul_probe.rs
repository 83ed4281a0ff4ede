//! Probe faer's f32 matmul rate at the SAC shapes, in both memory layouts.
#![allow(clippy::print_stdout, missing_docs)]
use faer::{Accum, Mat, Par};
use std::time::Instant;

fn rate(m: usize, k: usize, n: usize, ta: bool, tb: bool, par: Par) -> f64 {
    let a: Mat<f32> = if ta {
        Mat::from_fn(k, m, |i, j| ((i * 7 + j * 3) % 11) as f32 * 0.01)
    } else {
        Mat::from_fn(m, k, |i, j| ((i * 7 + j * 3) % 11) as f32 * 0.01)
    };
    let b: Mat<f32> = if tb {
        Mat::from_fn(n, k, |i, j| ((i * 5 + j) % 13) as f32 * 0.01)
    } else {
        Mat::from_fn(k, n, |i, j| ((i * 5 + j) % 13) as f32 * 0.01)
    };
    let mut c = Mat::<f32>::zeros(m, n);
    let reps = (2e9 / (2.0 * (m * n * k) as f64)).max(5.0) as usize;
    let mut best = f64::INFINITY;
    for _ in 0..5 {
        let t = Instant::now();
        for _ in 0..reps {
            let av = if ta { a.transpose() } else { a.as_ref() };
            let bv = if tb { b.transpose() } else { b.as_ref() };
            faer::linalg::matmul::matmul(c.as_mut(), Accum::Replace, av, bv, 1.0, par);
        }
        best = best.min(t.elapsed().as_secs_f64() / reps as f64);
    }
    2.0 * (m * n * k) as f64 / best / 1e9
}

fn main() {
    for par in [Par::Seq, Par::rayon(2)] {
        println!("par {par:?}");
        for &(m, k, n) in &[
            (64, 700, 512),
            (64, 512, 512),
            (700, 64, 512),
            (512, 64, 512),
            (64, 512, 700),
            (512, 700, 64),
            (512, 512, 64),
            (64, 512, 24),
        ] {
            let mut s = format!("{m}x{k}@{k}x{n}:");
            for (ta, tb) in [(false, false), (true, false), (false, true), (true, true)] {
                s += &format!(
                    " ta{} tb{} {:6.1}",
                    ta as u8,
                    tb as u8,
                    rate(m, k, n, ta, tb, par)
                );
            }
            println!("{s}");
        }
    }
}
