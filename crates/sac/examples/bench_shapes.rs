//! Exploration of the update's matrix products (issue 5): faer f32 product rates for
//! alternative formulations, warm and after a cache flush, single thread.
//!
//! `cargo run --release -p sac --example bench_shapes [-- MODE] [--flush-mb 96]`, modes: (none)
//! merged batches (2 x 64 rows vs 128), merged networks (two 512-wide products vs one 1024-wide),
//! the feature-major formulation `W^T X^T`, weight gradients from a transposed copy of `X`, input
//! gradients; `--igrad` the input gradient `dZ W^T` (K-chunked, padded leading dimension, a
//! transposed copy of `W`, `W dZ^T`, a sequential read of `W` first); `--adam` the Adam + Polyak
//! step per parameter; `--transpose` the cost of keeping a transposed copy of a 512x512 weight
//! matrix. "Cold" runs write a `--flush-mb` buffer before every timed call (96 MB: operands come
//! from DRAM; 4 MB: from L3). Numbers: docs/decisions/sac-update-speed.md.
#![allow(clippy::print_stdout, missing_docs)]

use std::time::Instant;

use faer::linalg::matmul::matmul;
use faer::{Accum, Mat, MatRef, Par};
use sac::Rng;

fn rand(rng: &mut Rng, r: usize, c: usize) -> Mat<f32> {
    Mat::<f32>::from_fn(r, c, |_, _| rng.uniform_in(-1.0, 1.0) as f32)
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// Median seconds of `f`, with `flush` run (untimed) before each call when `cold`.
fn time(mut f: impl FnMut(), flush: &mut [f32], cold: bool) -> f64 {
    let mut v = Vec::new();
    for _ in 0..3 {
        f();
    }
    let start = Instant::now();
    while start.elapsed().as_secs_f64() < 0.6 || v.len() < 9 {
        if cold {
            for x in flush.iter_mut() {
                *x += 1.0;
            }
        }
        let t = Instant::now();
        f();
        v.push(t.elapsed().as_secs_f64());
    }
    median(v)
}

fn main() {
    let mut rng = Rng::new(1);
    let flush_mb: usize = std::env::args()
        .position(|a| a == "--flush-mb")
        .and_then(|i| std::env::args().nth(i + 1))
        .map_or(96, |s| s.parse().unwrap_or(96));
    let mut flush = vec![0.0f32; flush_mb << 18];
    let b = 64;
    let gf = |macs: usize, t: f64| 2.0 * macs as f64 / t / 1e9;
    println!(
        "load average: {:?}",
        std::fs::read_to_string("/proc/loadavg")
    );
    if std::env::args().any(|a| a == "--transpose") {
        let (n_in, n_out) = (512usize, 512usize);
        let w: Vec<f32> = (0..n_in * n_out).map(|i| i as f32).collect();
        let mut wt = vec![0.0f32; (n_in + 16) * n_out];
        for ld in [n_out, n_out + 16] {
            println!("dst column stride {ld}");
            for cold in [false, true] {
                let t = time(
                    || {
                        for j0 in (0..n_out).step_by(128) {
                            transpose_tiled(
                                &w[j0 * n_in..(j0 + 128) * n_in],
                                n_in,
                                128,
                                &mut wt,
                                ld,
                                j0,
                            );
                        }
                    },
                    &mut flush,
                    cold,
                );
                println!(
                    "tiled transpose 512x512 in 128-col blocks ({}): {:.1} us, {:.3} ns/elem",
                    if cold { "cold" } else { "warm" },
                    t * 1e6,
                    t / (n_in * n_out) as f64 * 1e9
                );
                assert_eq!(wt[3 + 5 * ld], w[5 + 3 * n_in]);
                if ld != n_out {
                    continue;
                }
                let wm = MatRef::from_column_major_slice(&w, n_in, n_out);
                let t = time(
                    || {
                        let mut d = faer::MatMut::from_column_major_slice_mut(
                            &mut wt[..n_in * n_out],
                            n_out,
                            n_in,
                        );
                        d.copy_from(wm.transpose());
                    },
                    &mut flush,
                    cold,
                );
                println!(
                    "faer copy_from transpose ({}): {:.1} us, {:.3} ns/elem",
                    if cold { "cold" } else { "warm" },
                    t * 1e6,
                    t / (n_in * n_out) as f64 * 1e9
                );
            }
        }
        return;
    }
    if std::env::args().any(|a| a == "--adam") {
        for n in [16384usize, 65536, 627_000] {
            println!(
                "adam+polyak n={n}: warm {:.3} ns/param, cold {:.3} ns/param",
                adam_rate(n, false, &mut flush),
                adam_rate(n, true, &mut flush)
            );
        }
        return;
    }
    if std::env::args().any(|a| a == "--igrad") {
        for cold in [false, true] {
            for (n_in, n_out) in [(512usize, 512usize), (700, 512), (512, 24)] {
                let lda = n_in + 16;
                let wp = rand(&mut rng, lda, n_out);
                let w = wp.as_ref().subrows(0, n_in).to_owned();
                let wpad = wp.as_ref().subrows(0, n_in);
                let dz = rand(&mut rng, b, n_out);
                let mut dx = Mat::<f32>::zeros(b, n_in);
                let one = |dx: &mut Mat<f32>, wv: MatRef<'_, f32>, chunk: usize| {
                    let mut k0 = 0;
                    while k0 < n_out {
                        let c = chunk.min(n_out - k0);
                        matmul(
                            dx.as_mut(),
                            if k0 == 0 { Accum::Replace } else { Accum::Add },
                            dz.as_ref().subcols(k0, c),
                            wv.subcols(k0, c).transpose(),
                            1.0,
                            Par::Seq,
                        );
                        k0 += c;
                    }
                };
                let mut line = format!(
                    "{} igrad {b}x{n_out}x{n_in}:",
                    if cold { "cold" } else { "warm" }
                );
                for chunk in [n_out, 256, 128, 64] {
                    let t = time(|| one(&mut dx, w.as_ref(), chunk), &mut flush, cold);
                    line += &format!(" k-chunk {chunk}: {:.1}", gf(b * n_in * n_out, t));
                }
                let t = time(|| one(&mut dx, wpad, n_out), &mut flush, cold);
                line += &format!("; padded lda {lda}: {:.1}", gf(b * n_in * n_out, t));
                let wt = w.transpose().to_owned();
                let t = time(
                    || {
                        matmul(
                            dx.as_mut(),
                            Accum::Replace,
                            dz.as_ref(),
                            wt.as_ref(),
                            1.0,
                            Par::Seq,
                        )
                    },
                    &mut flush,
                    cold,
                );
                line += &format!("; dZ Wt (copy): {:.1}", gf(b * n_in * n_out, t));
                let t = time(
                    || {
                        touch(w.as_ref());
                        one(&mut dx, w.as_ref(), n_out)
                    },
                    &mut flush,
                    cold,
                );
                line += &format!("; touch+igrad: {:.1}", gf(b * n_in * n_out, t));
                let x = rand(&mut rng, b, n_out);
                let mut z = Mat::<f32>::zeros(b, n_in);
                let wtt = w.transpose().to_owned();
                let t = time(
                    || {
                        matmul(
                            z.as_mut(),
                            Accum::Replace,
                            x.as_ref(),
                            wtt.as_ref(),
                            1.0,
                            Par::Seq,
                        )
                    },
                    &mut flush,
                    cold,
                );
                line += &format!("; fwd {b}x{n_out}x{n_in}: {:.1}", gf(b * n_in * n_out, t));
                let t = time(
                    || {
                        touch(wtt.as_ref());
                        matmul(
                            z.as_mut(),
                            Accum::Replace,
                            x.as_ref(),
                            wtt.as_ref(),
                            1.0,
                            Par::Seq,
                        )
                    },
                    &mut flush,
                    cold,
                );
                line += &format!("; touch+fwd: {:.1}", gf(b * n_in * n_out, t));
                if n_in == n_out {
                    let t = time(
                        || {
                            matmul(
                                dx.as_mut(),
                                Accum::Replace,
                                dz.as_ref(),
                                w.as_ref(),
                                1.0,
                                Par::Seq,
                            )
                        },
                        &mut flush,
                        cold,
                    );
                    line += &format!("; fwd-like dZ W: {:.1}", gf(b * n_in * n_out, t));
                }
                // transposed: dX^T = W dZ^T
                let mut dxt = Mat::<f32>::zeros(n_in, b);
                let t = time(
                    || {
                        matmul(
                            dxt.as_mut(),
                            Accum::Replace,
                            w.as_ref(),
                            dz.as_ref().transpose(),
                            1.0,
                            Par::Seq,
                        )
                    },
                    &mut flush,
                    cold,
                );
                line += &format!("; W dZ^T: {:.1}", gf(b * n_in * n_out, t));
                let t = time(
                    || {
                        matmul(
                            dxt.as_mut(),
                            Accum::Replace,
                            wpad,
                            dz.as_ref().transpose(),
                            1.0,
                            Par::Seq,
                        )
                    },
                    &mut flush,
                    cold,
                );
                line += &format!("; padded W dZ^T: {:.1}", gf(b * n_in * n_out, t));
                println!("{line}");
            }
        }
        return;
    }
    for cold in [false, true] {
        println!(
            "--- {} ---",
            if cold { "cold (96 MB flushed)" } else { "warm" }
        );
        // Batch-major (current): Z (b x n) = X (b x k) W (k x n).
        for (k, n) in [(700usize, 512usize), (512, 512), (712, 512)] {
            let x = rand(&mut rng, b, k);
            let w = rand(&mut rng, k, n);
            let mut z = Mat::<f32>::zeros(b, n);
            let t = time(
                || {
                    matmul(
                        z.as_mut(),
                        Accum::Replace,
                        x.as_ref(),
                        w.as_ref(),
                        1.0,
                        Par::Seq,
                    )
                },
                &mut flush,
                cold,
            );
            println!(
                "X W {b}x{k} @ {k}x{n}: {:.1} us {:.1} GF/s",
                t * 1e6,
                gf(b * k * n, t)
            );
            // Same weights, two batches back to back vs one 2b batch.
            let x2 = rand(&mut rng, 2 * b, k);
            let mut z2 = Mat::<f32>::zeros(2 * b, n);
            let t2 = time(
                || {
                    matmul(
                        z2.as_mut().subrows_mut(0, b),
                        Accum::Replace,
                        x2.as_ref().subrows(0, b),
                        w.as_ref(),
                        1.0,
                        Par::Seq,
                    );
                    matmul(
                        z2.as_mut().subrows_mut(b, b),
                        Accum::Replace,
                        x2.as_ref().subrows(b, b),
                        w.as_ref(),
                        1.0,
                        Par::Seq,
                    );
                },
                &mut flush,
                cold,
            );
            let t1 = time(
                || {
                    matmul(
                        z2.as_mut(),
                        Accum::Replace,
                        x2.as_ref(),
                        w.as_ref(),
                        1.0,
                        Par::Seq,
                    )
                },
                &mut flush,
                cold,
            );
            println!(
                "  2 x {b} rows same W: {:.1} GF/s; one {} rows: {:.1} GF/s",
                gf(2 * b * k * n, t2),
                2 * b,
                gf(2 * b * k * n, t1)
            );
            // Two networks on the same input: two products vs one of width 2n.
            let w2 = rand(&mut rng, k, 2 * n);
            let mut zz = Mat::<f32>::zeros(b, 2 * n);
            let tw = time(
                || {
                    matmul(
                        zz.as_mut().subcols_mut(0, n),
                        Accum::Replace,
                        x.as_ref(),
                        w2.as_ref().subcols(0, n),
                        1.0,
                        Par::Seq,
                    );
                    matmul(
                        zz.as_mut().subcols_mut(n, n),
                        Accum::Replace,
                        x.as_ref(),
                        w2.as_ref().subcols(n, n),
                        1.0,
                        Par::Seq,
                    );
                },
                &mut flush,
                cold,
            );
            let tww = time(
                || {
                    matmul(
                        zz.as_mut(),
                        Accum::Replace,
                        x.as_ref(),
                        w2.as_ref(),
                        1.0,
                        Par::Seq,
                    )
                },
                &mut flush,
                cold,
            );
            println!(
                "  two nets same X: {:.1} GF/s; one {}-wide: {:.1} GF/s",
                gf(2 * b * k * n, tw),
                2 * n,
                gf(2 * b * k * n, tww)
            );
            // Feature-major: Z^T (n x b) = W^T (n x k) X^T (k x b), W^T stored column-major.
            let wt = rand(&mut rng, n, k);
            let xt = rand(&mut rng, k, b);
            let mut zt = Mat::<f32>::zeros(n, b);
            let t3 = time(
                || {
                    matmul(
                        zt.as_mut(),
                        Accum::Replace,
                        wt.as_ref(),
                        xt.as_ref(),
                        1.0,
                        Par::Seq,
                    )
                },
                &mut flush,
                cold,
            );
            // ...and with W stored like now (k x n column-major), viewed transposed.
            let t4 = time(
                || {
                    matmul(
                        zt.as_mut(),
                        Accum::Replace,
                        w.as_ref().transpose(),
                        xt.as_ref(),
                        1.0,
                        Par::Seq,
                    )
                },
                &mut flush,
                cold,
            );
            println!(
                "  feature-major W^T X^T: W^T col-major {:.1} GF/s, W^T as view {:.1} GF/s",
                gf(b * k * n, t3),
                gf(b * k * n, t4)
            );
            // Weight gradient: dW (k x n) = X^T (k x b) dZ (b x n): from batch-major X (view)
            // or from a feature-major copy of X; in 128-column blocks as the fused update does.
            let dz = rand(&mut rng, b, n);
            let mut dw = Mat::<f32>::zeros(k, n);
            let blocks = |xv: MatRef<'_, f32>, dw: &mut Mat<f32>| {
                let mut j = 0;
                while j < n {
                    let c = 128.min(n - j);
                    matmul(
                        dw.as_mut().subcols_mut(j, c),
                        Accum::Replace,
                        xv,
                        dz.as_ref().subcols(j, c),
                        1.0,
                        Par::Seq,
                    );
                    j += c;
                }
            };
            let t5 = time(|| blocks(x.as_ref().transpose(), &mut dw), &mut flush, cold);
            let t6 = time(|| blocks(xt.as_ref(), &mut dw), &mut flush, cold);
            let t7 = time(
                || {
                    matmul(
                        dw.as_mut(),
                        Accum::Replace,
                        x.as_ref().transpose(),
                        dz.as_ref(),
                        1.0,
                        Par::Seq,
                    )
                },
                &mut flush,
                cold,
            );
            println!(
                "  dW = X^T dZ in 128-col blocks: X^T view {:.1} GF/s, X^T copy {:.1} GF/s; one call {:.1} GF/s",
                gf(b * k * n, t5),
                gf(b * k * n, t6),
                gf(b * k * n, t7)
            );
            // Input gradient dX (b x k) = dZ (b x n) W^T.
            let mut dx = Mat::<f32>::zeros(b, k);
            let t8 = time(
                || {
                    matmul(
                        dx.as_mut(),
                        Accum::Replace,
                        dz.as_ref(),
                        w.as_ref().transpose(),
                        1.0,
                        Par::Seq,
                    )
                },
                &mut flush,
                cold,
            );
            println!("  dX = dZ W^T: {:.1} GF/s", gf(b * k * n, t8));
        }
    }
}

/// Adam step rate on `n` parameters (ns per parameter), with a Polyak target.
pub fn adam_rate(n: usize, cold: bool, flush: &mut [f32]) -> f64 {
    let mut rng = Rng::new(2);
    let mut p: Vec<f32> = (0..n).map(|_| rng.uniform_in(-1.0, 1.0) as f32).collect();
    let g: Vec<f32> = (0..n).map(|_| rng.uniform_in(-1.0, 1.0) as f32).collect();
    let mut t = p.clone();
    let mut adam = sac::Adam::<f32>::new(sac::AdamConfig::with_learning_rate(3e-4), n);
    let s = time(
        || adam.step_with_polyak(&mut p, &g, &mut t, 0.005),
        flush,
        cold,
    );
    s / n as f64 * 1e9
}

/// Tiled transpose of the column-major `n_in x c` block `src` into rows `j0..j0 + c` of the
/// column-major `n_out x n_in` matrix `dst`.
pub fn transpose_tiled(
    src: &[f32],
    n_in: usize,
    c: usize,
    dst: &mut [f32],
    n_out: usize,
    j0: usize,
) {
    const T: usize = 16;
    let mut i0 = 0;
    while i0 < n_in {
        let i1 = (i0 + T).min(n_in);
        let mut jj = 0;
        while jj < c {
            let j1 = (jj + T).min(c);
            for i in i0..i1 {
                let d = &mut dst[i * n_out + j0 + jj..i * n_out + j0 + j1];
                for (k, x) in d.iter_mut().enumerate() {
                    *x = src[i + (jj + k) * n_in];
                }
            }
            jj = j1;
        }
        i0 = i1;
    }
}

/// Reads one float per cache line of a column-major matrix (brings it into the caches).
pub fn touch(m: MatRef<'_, f32>) {
    let mut s = 0.0f32;
    for j in 0..m.ncols() {
        let c = m.col(j);
        let mut i = 0;
        while i < m.nrows() {
            s += c[i];
            i += 16;
        }
    }
    std::hint::black_box(s);
}
