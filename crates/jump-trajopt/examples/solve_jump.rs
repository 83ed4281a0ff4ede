//! Solve one jump and print the statistics: `cargo run --release -p jump-trajopt --example solve_jump -- 0.6 0.2 [--method sqp|interior-point] [--qp interior-point|clarabel]`
//! (`SETTINGS='<json>'` sets the settings, e.g. `{"interior_point": {"mu_init": 1.0}}`;
//! `--method` and `--qp` go over `sqp.method` and `qp.backend`; `QUIET=1` prints no iterations).
#![allow(clippy::needless_range_loop, clippy::print_stdout)]

use jump_trajopt::{JumpGoal, PlanarModel, TrajoptSettings, solve_with_progress};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    tracing_subscriber::fmt()
        .with_env_filter(tracing_subscriber::EnvFilter::from_default_env())
        .with_writer(std::io::stderr)
        .init();
    let all: Vec<String> = std::env::args().skip(1).collect();
    let flag = |name: &str| {
        all.iter()
            .position(|a| a == name)
            .and_then(|i| all.get(i + 1))
    };
    let args: Vec<f64> = all.iter().filter_map(|a| a.parse().ok()).collect();
    let goal = JumpGoal {
        x_m: args.first().copied().unwrap_or(0.6),
        z_m: args.get(1).copied().unwrap_or(0.2),
    };
    let mut settings: TrajoptSettings = match std::env::var("SETTINGS") {
        Ok(js) => serde_json::from_str(&js)?,
        Err(_) => TrajoptSettings::default(),
    };
    if let Some(m) = flag("--method") {
        settings.sqp.method = m.parse()?;
    }
    if let Some(b) = flag("--qp") {
        settings.qp.backend = b.parse()?;
    }
    if std::env::var("POWER").is_ok() {
        settings.power_limit = true;
    }
    if std::env::var("NOPITCH").is_ok() {
        settings.pitch_bound_deg = None;
    }
    let sol = solve_with_progress(&PlanarModel::a1(), &settings, goal, None, &mut |p| {
        if std::env::var("QUIET").is_err() {
            println!(
                "it {:3} cost {:12.5} viol {:.3e}",
                p.iteration, p.cost, p.violation_inf
            );
        }
    })?;
    println!(
        "{:?}: {} it, {} QP it, viol {:.2e}, cost {:.4}, {:.3} s, peak {:.2} V, {:.0} W, drift {:.2e} m",
        sol.status,
        sol.stats.iterations,
        sol.stats.qp_iterations,
        sol.stats.violation_inf,
        sol.stats.cost,
        sol.stats.solve_time_s,
        sol.peak_voltage_v,
        sol.peak_power_w,
        sol.max_foot_drift_m
    );
    let t = &sol.stats.timing;
    let it = sol.stats.iterations.max(1) as f64;
    println!(
        "per iteration: total {:.1} ms = jacobian {:.1} + hessian {:.1} + qp {:.1} + line search {:.1} ms; {:.1} QP iterations",
        1e3 * sol.stats.solve_time_s / it,
        1e3 * t.jacobian_s / it,
        1e3 * t.hessian_s / it,
        1e3 * t.qp_s / it,
        1e3 * t.line_search_s / it,
        sol.stats.qp_iterations as f64 / it
    );
    Ok(())
}
