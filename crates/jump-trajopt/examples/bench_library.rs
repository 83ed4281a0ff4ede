//! Benchmark: solve the 13 library jumps, each from the same cold guess (default) or each
//! warm-started from the previous (neighbouring) solution (`--warm`), and print per jump and the
//! medians, with the machine load before and after. Writes no files.
//!
//! `cargo run --release -p jump-trajopt --example bench_library -- [--warm | --parallel] [--goals 0.6:0.2,0.7:0.3] [--method sqp|interior-point] [--qp interior-point|clarabel]`
//! (`--parallel`: the cold jumps solved several at once on rayon's pool,
//! `jump_trajopt::solve_library_parallel`; the per-jump wall times then overlap, so only the
//! total wall time is a library figure, and the per-jump cpu column is the whole process's)
//! (`SETTINGS='<json>'` sets the settings, e.g. the interior point's knobs
//! `{"interior_point": {"mu_init": 1.0}}`; `--method` selects the NLP algorithm (over
//! `sqp.method`), `--qp clarabel` clarabel as the SQP's QP solver instead of the own
//! interior-point QP method (over `qp.backend`)). "qp_it" is the number of QP interior-point
//! iterations (SQP) or of KKT factorizations (NLP interior point).
#![allow(clippy::print_stdout)]

use jump_trajopt::{JumpGoal, LibraryProgress, PlanarModel, TrajoptSettings, library_goals};

fn load_average() -> String {
    std::fs::read_to_string("/proc/loadavg")
        .map(|s| s.split_whitespace().take(3).collect::<Vec<_>>().join(" "))
        .unwrap_or_else(|_| "?".into())
}

/// CPU time of this (single-threaded) process, s: utime + stime of `/proc/self/stat` at the usual
/// 100 ticks per second (NaN when unreadable).
fn cpu_time_s() -> f64 {
    let Ok(stat) = std::fs::read_to_string("/proc/self/stat") else {
        return f64::NAN;
    };
    // fields after the parenthesized command name; utime and stime are fields 14 and 15
    let rest = stat.rsplit_once(')').map_or("", |(_, r)| r);
    let f: Vec<&str> = rest.split_whitespace().collect();
    match (
        f.get(11).and_then(|v| v.parse::<f64>().ok()),
        f.get(12).and_then(|v| v.parse::<f64>().ok()),
    ) {
        (Some(u), Some(s)) => (u + s) / 100.0,
        _ => f64::NAN,
    }
}

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n == 0 {
        f64::NAN
    } else if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let warm = args.iter().any(|a| a == "--warm");
    let parallel = args.iter().any(|a| a == "--parallel");
    if warm && parallel {
        return Err(
            "--warm and --parallel exclude each other (a warm start waits for its neighbour)"
                .into(),
        );
    }
    let goals: Vec<JumpGoal> = match args
        .iter()
        .position(|a| a == "--goals")
        .and_then(|i| args.get(i + 1))
    {
        Some(list) => list
            .split(',')
            .filter_map(|g| {
                let (x, z) = g.split_once(':')?;
                Some(JumpGoal {
                    x_m: x.parse().ok()?,
                    z_m: z.parse().ok()?,
                })
            })
            .collect(),
        None => library_goals(&a1_model::RobotFolder::a1()),
    };
    let mut settings: TrajoptSettings = match std::env::var("SETTINGS") {
        Ok(js) => serde_json::from_str(&js)?,
        Err(_) => TrajoptSettings::default(),
    };
    let flag = |name: &str| {
        args.iter()
            .position(|a| a == name)
            .and_then(|i| args.get(i + 1))
    };
    if let Some(m) = flag("--method") {
        settings.sqp.method = m.parse()?;
    }
    if let Some(b) = flag("--qp") {
        settings.qp.backend = b.parse()?;
    }
    let (method, backend) = (settings.sqp.method, settings.qp.backend);
    let model = PlanarModel::a1();
    let library = jump_trajopt::LibraryConfig::builtin();
    let load_before = load_average();
    let t0 = std::time::Instant::now();
    let cpu0 = cpu_time_s();
    let mut cpu_start = cpu0;
    let mut cpu = Vec::new();
    let sols = if parallel {
        let sols =
            jump_trajopt::solve_library_parallel(&model, library, &settings, &goals, &|_| {})?;
        cpu = vec![f64::NAN; sols.len()];
        sols
    } else {
        jump_trajopt::solve_library(&model, library, &settings, &goals, warm, &mut |p| match p {
            LibraryProgress::Started { .. } => cpu_start = cpu_time_s(),
            LibraryProgress::Finished { .. } => cpu.push(cpu_time_s() - cpu_start),
            LibraryProgress::Iteration { .. } => {}
        })?
    };
    let total_s = t0.elapsed().as_secs_f64();
    let total_cpu_s = cpu_time_s() - cpu0;
    for (k, sol) in sols.iter().enumerate() {
        let s = &sol.stats;
        let c = cpu.get(k).copied().unwrap_or(f64::NAN);
        println!(
            "{:2} x {:.2} z {:.2} {:?} it {} qp_it {} viol {:.1e} cost {:.4} wall {:.2} s cpu {:.2} s, {:.0} ms/it wall (qp {:.0}, hessian {:.0}), {:.0} ms/it cpu",
            k + 1,
            sol.goal.x_m,
            sol.goal.z_m,
            sol.status,
            s.iterations,
            s.qp_iterations,
            s.violation_inf,
            s.cost,
            s.solve_time_s,
            c,
            1e3 * s.solve_time_s / s.iterations.max(1) as f64,
            1e3 * s.timing.qp_s / s.iterations.max(1) as f64,
            1e3 * s.timing.hessian_s / s.iterations.max(1) as f64,
            1e3 * c / s.iterations.max(1) as f64,
        );
    }
    let mut times: Vec<f64> = sols.iter().map(|s| s.stats.solve_time_s).collect();
    let mut its: Vec<f64> = sols.iter().map(|s| s.stats.iterations as f64).collect();
    let mut cpu_sorted = cpu.clone();
    let mut ms_it_cpu: Vec<f64> = cpu
        .iter()
        .zip(&sols)
        .map(|(c, s)| 1e3 * c / s.stats.iterations.max(1) as f64)
        .collect();
    let mut ms_it: Vec<f64> = sols
        .iter()
        .map(|s| 1e3 * s.stats.solve_time_s / s.stats.iterations.max(1) as f64)
        .collect();
    let qp_per_it: f64 = sols
        .iter()
        .map(|s| s.stats.qp_iterations as f64)
        .sum::<f64>()
        / sols
            .iter()
            .map(|s| s.stats.iterations as f64)
            .sum::<f64>()
            .max(1.0);
    let converged = sols
        .iter()
        .filter(|s| s.status == jump_trajopt::SolveStatus::Converged)
        .count();
    println!(
        "method {method} (QP backend {backend}, SQP only), {}: {converged}/{} converged; median solve {:.2} s wall, {:.2} s cpu (max {:.2} s wall); median {} iterations; median {:.0} ms/iteration wall, {:.0} cpu; {:.1} QP iterations/iteration; all {:.1} s wall, {:.1} s cpu; load {load_before} -> {}",
        if warm {
            "warm (previous solution)"
        } else if parallel {
            "cold, jumps in parallel"
        } else {
            "cold"
        },
        sols.len(),
        median(&mut times),
        median(&mut cpu_sorted),
        times.iter().fold(0.0f64, |m, v| m.max(*v)),
        median(&mut its),
        median(&mut ms_it),
        median(&mut ms_it_cpu),
        qp_per_it,
        total_s,
        total_cpu_s,
        load_average()
    );
    Ok(())
}
