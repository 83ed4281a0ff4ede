//! SAC update throughput against the machine's f32 matrix-multiply rate, measured in the same
//! run at the same shapes.
//!
//! `cargo run --release -p sac --example bench_updates [-- --seconds 3] [--windows 5]
//! [--only 700]`; `-- --update-only 700 [--threads 1]` runs only updates (for profilers).
//!
//! For each case (obs 700 / act 12 and obs 8 / act 1; paper networks 2 x 512 tanh, batch 64) and
//! thread count (1, 2) it prints the median updates/s over repeated timing windows, the GFLOP/s
//! of one update (2 flops per multiply-add of the matrix products), and the GFLOP/s that faer
//! reaches when it runs exactly the matrix products of one update (same shapes, transposes and
//! thread count) back to back, with nothing else: the ratio of the two is the fraction of the
//! achievable matmul rate the update reaches. It also prints the single-shape rate of
//! 64x700 @ 700x512 and the ratio to the Stable-Baselines3 reference of the issue.
#![allow(clippy::print_stdout, missing_docs)]

use std::time::Instant;

use faer::linalg::matmul::matmul;
use faer::{Accum, MatMut, MatRef, Par};
use sac::{Agent, Batch, Buffer, Rng, SacSettings};

#[derive(Clone, Copy)]
struct Mm {
    m: usize,
    k: usize,
    n: usize,
    ta: bool,
    tb: bool,
}

fn net_products(
    sizes: &[usize],
    b: usize,
    out: &mut Vec<Mm>,
    fwd: bool,
    wgrad: bool,
    igrad: Option<usize>,
) {
    for w in sizes.windows(2).enumerate() {
        let (l, w) = w;
        let (i, o) = (w[0], w[1]);
        if fwd {
            out.push(Mm {
                m: b,
                k: i,
                n: o,
                ta: false,
                tb: false,
            });
        }
        if wgrad {
            out.push(Mm {
                m: i,
                k: b,
                n: o,
                ta: true,
                tb: false,
            });
        }
        if let Some(first_cols) = igrad {
            if l > 0 {
                out.push(Mm {
                    m: b,
                    k: o,
                    n: i,
                    ta: false,
                    tb: true,
                });
            } else if first_cols > 0 {
                out.push(Mm {
                    m: b,
                    k: o,
                    n: first_cols,
                    ta: false,
                    tb: true,
                });
            }
        }
    }
}

/// The matrix products of one SAC update, in order.
fn update_products(od: usize, ad: usize, hidden: &[usize], b: usize) -> Vec<Mm> {
    let mut a = vec![od];
    a.extend_from_slice(hidden);
    a.push(2 * ad);
    let mut q = vec![od + ad];
    q.extend_from_slice(hidden);
    q.push(1);
    let mut v = Vec::new();
    net_products(&a, b, &mut v, true, false, None); // actor at obs
    net_products(&a, b, &mut v, true, false, None); // actor at next obs
    for _ in 0..2 {
        net_products(&q, b, &mut v, true, false, None); // targets
    }
    for _ in 0..2 {
        net_products(&q, b, &mut v, true, false, None); // critics
        net_products(&q, b, &mut v, false, true, Some(0)); // critic backward
    }
    for _ in 0..2 {
        net_products(&q, b, &mut v, true, false, None); // critics at pi
        net_products(&q, b, &mut v, false, false, Some(ad)); // d/da
    }
    net_products(&a, b, &mut v, false, true, Some(0)); // actor backward
    v
}

/// On-CPU time of all threads of this process in seconds (from /proc/self/task/*/schedstat,
/// nanosecond resolution): unlike wall time it does not count the time other processes on the
/// same cores take from us.
fn cpu_s() -> f64 {
    let mut ns = 0u64;
    if let Ok(dir) = std::fs::read_dir("/proc/self/task") {
        for e in dir.flatten() {
            if let Ok(s) = std::fs::read_to_string(e.path().join("schedstat")) {
                ns += s
                    .split_whitespace()
                    .next()
                    .and_then(|x| x.parse::<u64>().ok())
                    .unwrap_or(0);
            }
        }
    }
    ns as f64 * 1e-9
}

#[derive(Clone, Copy)]
struct Clock {
    wall: Instant,
    cpu: f64,
}

impl Clock {
    fn now() -> Self {
        Self {
            wall: Instant::now(),
            cpu: cpu_s(),
        }
    }
    /// (wall seconds, cpu seconds) since `self`.
    fn elapsed(&self) -> (f64, f64) {
        (self.wall.elapsed().as_secs_f64(), cpu_s() - self.cpu)
    }
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

/// Seconds (wall, CPU) of running all `prods` once, medians over windows. The operands live in
/// [`sac::Buffer`]s like the networks' parameters (huge pages where the system grants them), so
/// that the comparison with the update is not one of page sizes.
fn time_products(prods: &[Mm], par: Par, seconds: f64) -> (f64, f64) {
    let mut rng = Rng::new(1);
    let mut fill = |n: usize| {
        let mut b = Buffer::<f32>::zeroed(n);
        for x in b.iter_mut() {
            *x = rng.uniform_in(-1.0, 1.0) as f32;
        }
        b
    };
    let mut mats: Vec<(Buffer<f32>, Buffer<f32>, Buffer<f32>)> = prods
        .iter()
        .map(|p| (fill(p.m * p.k), fill(p.k * p.n), Buffer::zeroed(p.m * p.n)))
        .collect();
    let mut run = || {
        for (p, (a, b, c)) in prods.iter().zip(mats.iter_mut()) {
            let av = if p.ta {
                MatRef::from_column_major_slice(a, p.k, p.m).transpose()
            } else {
                MatRef::from_column_major_slice(a, p.m, p.k)
            };
            let bv = if p.tb {
                MatRef::from_column_major_slice(b, p.n, p.k).transpose()
            } else {
                MatRef::from_column_major_slice(b, p.k, p.n)
            };
            let cv = MatMut::from_column_major_slice_mut(c, p.m, p.n);
            matmul(cv, Accum::Replace, av, bv, 1.0, par);
        }
    };
    for _ in 0..3 {
        run();
    }
    let (mut wall, mut cpu) = (Vec::new(), Vec::new());
    let start = Instant::now();
    while start.elapsed().as_secs_f64() < seconds || wall.len() < 5 {
        let c = Clock::now();
        let mut n = 0u32;
        while c.wall.elapsed().as_secs_f64() < 0.05 || n == 0 {
            run();
            n += 1;
        }
        let (w, u) = c.elapsed();
        wall.push(w / f64::from(n));
        cpu.push(u / f64::from(n));
    }
    (median(wall), median(cpu))
}

/// Runs `f` in a persistent pool of `threads` threads (persistent so that the CPU time of its
/// threads stays in /proc/self/task).
fn in_pool<R: Send>(threads: usize, f: impl FnOnce() -> R + Send) -> R {
    use std::sync::OnceLock;
    static POOL2: OnceLock<Option<rayon::ThreadPool>> = OnceLock::new();
    if threads <= 1 {
        return f();
    }
    let pool = POOL2.get_or_init(|| rayon::ThreadPoolBuilder::new().num_threads(2).build().ok());
    match pool {
        Some(p) => p.install(f),
        None => f(),
    }
}

/// `AnonHugePages` of this process (kB, from /proc/self/smaps_rollup): how much of its memory
/// the kernel backs with transparent huge pages.
fn huge_pages_kb() -> Option<u64> {
    let s = std::fs::read_to_string("/proc/self/smaps_rollup").ok()?;
    let line = s.lines().find(|l| l.starts_with("AnonHugePages:"))?;
    line.split_whitespace().nth(1)?.parse().ok()
}

fn loadavg() -> String {
    std::fs::read_to_string("/proc/loadavg")
        .unwrap_or_default()
        .trim()
        .to_owned()
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let seconds: f64 = args
        .iter()
        .position(|a| a == "--seconds")
        .and_then(|i| args.get(i + 1))
        .map_or(Ok(3.0), |s| s.parse())?;
    let opt = |name: &str| {
        args.iter()
            .position(|a| a == name)
            .and_then(|i| args.get(i + 1))
    };
    let windows: usize = opt("--windows").map_or(Ok(5), |s| s.parse())?.max(1);
    let only: Option<usize> = opt("--only").map(|s| s.parse()).transpose()?;
    println!("load average at start: {}", loadavg());
    if args.iter().any(|a| a == "--detail") {
        let prods = update_products(700, 12, &[512, 512], 64);
        for p in &prods {
            let t = time_products(std::slice::from_ref(p), Par::Seq, 0.05).1;
            println!(
                "{}x{}{} @ {}x{}{}: {:.1} us, {:.1} GFLOP/s",
                p.m,
                p.k,
                if p.ta { "(T)" } else { "" },
                p.k,
                p.n,
                if p.tb { "(T)" } else { "" },
                t * 1e6,
                2.0 * (p.m * p.k * p.n) as f64 / t / 1e9
            );
        }
        let t = time_products(&prods, Par::Seq, 1.0).1;
        println!("all (CPU time): {:.1} us", t * 1e6);
        return Ok(());
    }
    if let Some(i) = args.iter().position(|a| a == "--update-only") {
        // Only updates, for profilers: `--update-only OBS_DIM` (act 12 for 700, else 1).
        let od: usize = args.get(i + 1).map_or(Ok(700), |s| s.parse())?;
        let ad = if od == 700 { 12 } else { 1 };
        let threads: usize = args
            .iter()
            .position(|a| a == "--threads")
            .and_then(|i| args.get(i + 1))
            .map_or(Ok(1), |s| s.parse())?;
        let settings = SacSettings {
            threads,
            ..SacSettings::default()
        };
        let b = settings.batch_size;
        let mut agent = Agent::new(&settings, od, ad, 7)?;
        let mut batch = Batch::<f32>::zeros(b, od, ad);
        let mut rng = Rng::new(3);
        rng.fill_normal(&mut batch.critic_in);
        rng.fill_normal(&mut batch.next_in);
        rng.fill_normal(&mut batch.reward);
        batch.not_done.fill(1.0);
        let c = Clock::now();
        let mut n = 0u32;
        while c.wall.elapsed().as_secs_f64() < seconds {
            agent.update_on_batch(&batch)?;
            n += 1;
        }
        let (w, u) = c.elapsed();
        println!(
            "{n} updates: {:.1} updates/s wall, {:.1} updates/s cpu; {} MB on huge pages",
            f64::from(n) / w,
            f64::from(n) / u,
            huge_pages_kb().map_or("?".to_owned(), |kb| format!("{:.0}", kb as f64 / 1024.0))
        );
        return Ok(());
    }
    let reference = |od: usize, threads: usize| match (od, threads) {
        (700, 1) => Some(30.9),
        (8, 1) => Some(49.5),
        (8, 2) => Some(63.4),
        _ => None,
    };
    println!(
        "columns: updates/s; GFLOP/s of the update; GFLOP/s of the update's matrix products run \
         alone (each on its own operands); GFLOP/s of 64x700 @ 700x512 repeated; update time \
         fraction vs its products alone; update GFLOP/s vs the 64x700x512 rate; updates/s vs \
         the SB3 reference. 'wall' uses wall-clock time, 'cpu' the on-CPU time of this process \
         (it leaves out the time other processes take)."
    );
    println!(
        "{:>9} {:>3} {:>5} {:>10} {:>9} {:>10} {:>10} {:>10} {:>10} {:>8}",
        "obs/act",
        "thr",
        "clock",
        "updates/s",
        "GFLOP/s",
        "prods",
        "64x700x512",
        "vs prods",
        "vs 700x512",
        "vs SB3"
    );
    let mut rates = Vec::new();
    for (od, ad) in [(700usize, 12usize), (8, 1)] {
        if only.is_some_and(|o| o != od) {
            continue;
        }
        for threads in [1usize, 2] {
            let settings = SacSettings {
                threads,
                ..SacSettings::default()
            };
            let b = settings.batch_size;
            let mut agent = Agent::new(&settings, od, ad, 7)?;
            let mut batch = Batch::<f32>::zeros(b, od, ad);
            let mut rng = Rng::new(3);
            rng.fill_normal(&mut batch.critic_in);
            rng.fill_normal(&mut batch.next_in);
            rng.fill_normal(&mut batch.reward);
            for a in &mut batch.critic_in[b * od..] {
                *a = a.tanh();
            }
            batch.not_done.fill(1.0);
            let macs = agent.update_macs();
            let prods = update_products(od, ad, &settings.hidden_sizes, b);
            let prod_macs: u64 = prods.iter().map(|p| (p.m * p.k * p.n) as u64).sum();
            assert_eq!(prod_macs, macs, "product list and update_macs disagree");
            let flops = 2.0 * macs as f64;
            if threads == 1 {
                println!(
                    "obs {od} / act {ad}: {:.3} GFLOP per update; {} MB of the process on \
                     transparent huge pages",
                    flops / 1e9,
                    huge_pages_kb()
                        .map_or("?".to_owned(), |kb| format!("{:.0}", kb as f64 / 1024.0))
                );
            }
            for _ in 0..5 {
                agent.update_on_batch(&batch)?;
            }
            // Interleave update windows and matmul windows so that both see the same load;
            // ratios are medians of the per-window ratios.
            let par = if threads == 1 {
                Par::Seq
            } else {
                Par::rayon(threads)
            };
            let single = [Mm {
                m: 64,
                k: 700,
                n: 512,
                ta: false,
                tb: false,
            }];
            let sflop = 2.0 * (64 * 700 * 512) as f64;
            let g = |f: f64, t: f64| f / t / 1e9;
            // Per window: [update wall, update cpu, products wall, products cpu, single wall,
            // single cpu] seconds.
            let mut win: Vec<[f64; 6]> = Vec::new();
            for _ in 0..windows {
                let c = Clock::now();
                let mut n = 0u32;
                while c.wall.elapsed().as_secs_f64() < seconds / windows as f64 || n < 3 {
                    agent.update_on_batch(&batch)?;
                    n += 1;
                }
                let (w, u) = c.elapsed();
                let (mw, mc) = in_pool(threads, || {
                    time_products(&prods, par, seconds / windows as f64)
                });
                let (sw, sc) = in_pool(threads, || {
                    time_products(&single, par, 0.5 * seconds / windows as f64)
                });
                win.push([w / f64::from(n), u / f64::from(n), mw, mc, sw, sc]);
            }
            let col = |i: usize| median(win.iter().map(|r| r[i]).collect());
            let ratio = |f: &dyn Fn(&[f64; 6]) -> f64| median(win.iter().map(f).collect());
            let vs = |t: f64| {
                reference(od, threads).map_or("-".to_owned(), |r| format!("{:.2}x", 1.0 / t / r))
            };
            for (clock, o) in [("wall", 0usize), ("cpu", 1)] {
                let (u, m, sgl) = (col(o), col(2 + o), col(4 + o));
                println!(
                    "{:>9} {:>3} {:>5} {:>10.1} {:>9.1} {:>10.1} {:>10.1} {:>9.1}% {:>9.1}% {:>8}",
                    if o == 0 {
                        format!("{od}/{ad}")
                    } else {
                        String::new()
                    },
                    if o == 0 {
                        threads.to_string()
                    } else {
                        String::new()
                    },
                    clock,
                    1.0 / u,
                    g(flops, u),
                    g(flops, m),
                    g(sflop, sgl),
                    100.0 * ratio(&|r| r[2 + o] / r[o]),
                    100.0 * ratio(&|r| g(flops, r[o]) / g(sflop, r[4 + o])),
                    vs(u)
                );
            }
            rates.push((od, threads, 1.0 / col(0), 1.0 / col(1)));
        }
    }
    for (od, _, w1, c1) in rates.iter().filter(|r| r.1 == 1) {
        if let Some((_, _, w2, c2)) = rates.iter().find(|r| r.0 == *od && r.1 == 2) {
            println!(
                "obs {od}: 2 threads / 1 thread: {:.2}x wall, {:.2}x cpu (updates per on-CPU second)",
                w2 / w1,
                c2 / c1
            );
        }
    }
    println!("load average at end: {}", loadavg());
    Ok(())
}
