//! Solve the 13-jump library and write it to a directory (default `assets/trajectories`):
//! `cargo run --release -p jump-trajopt --example generate_library -- [dir] [--cold] [--goals 0.6:0.2,0.7:0.2] [--library-config file.toml]`
//! (`SETTINGS='<json>'` overrides the default settings; `--goals` solves and writes only those;
//! `--library-config` reads the per-goal settings from that file instead of the committed
//! `assets/trajectories/library.toml`).
#![allow(clippy::needless_range_loop, clippy::print_stdout)]

use jump_trajopt::{
    LibraryConfig, LibraryProgress, PlanarModel, TrajoptSettings, library_goals, replay,
    save_library, solve_library,
};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let flag = |name: &str| {
        args.iter()
            .position(|a| a == name)
            .and_then(|i| args.get(i + 1).cloned())
    };
    let goals_arg = flag("--goals");
    let library_arg = flag("--library-config");
    let dir = args
        .iter()
        .find(|a| {
            !a.starts_with("--")
                && Some(*a) != goals_arg.as_ref()
                && Some(*a) != library_arg.as_ref()
        })
        .cloned()
        .unwrap_or("assets/trajectories".into());
    let goals = match &goals_arg {
        Some(list) => list
            .split(',')
            .filter_map(|g| {
                let (x, z) = g.split_once(':')?;
                Some(jump_trajopt::JumpGoal {
                    x_m: x.parse().ok()?,
                    z_m: z.parse().ok()?,
                })
            })
            .collect(),
        None => library_goals(&a1_model::RobotFolder::a1()),
    };
    let warm = !args.iter().any(|a| a == "--cold");
    let model = PlanarModel::a1();
    let settings: TrajoptSettings = match std::env::var("SETTINGS") {
        Ok(js) => serde_json::from_str(&js)?,
        Err(_) => TrajoptSettings::default(),
    };
    let library = match &library_arg {
        Some(path) => LibraryConfig::load(std::path::Path::new(path))?,
        None => LibraryConfig::builtin().clone(),
    };
    let t0 = std::time::Instant::now();
    let sols = solve_library(&model, &library, &settings, &goals, warm, &mut |p| {
        if let LibraryProgress::Started { index, total, goal } = p {
            println!(
                "[{}/{}] x = {} m, z = {} m",
                index + 1,
                total,
                goal.x_m,
                goal.z_m
            );
        }
    })?;
    let total_s = t0.elapsed().as_secs_f64();
    println!(
        "goal_x goal_z status iterations qp_iterations violation_inf cost solve_s ms_per_iteration peak_V peak_W replay_landing_err_m replay_pitch_err_rad"
    );
    for s in &sols {
        let r = replay(&model, s, 0.001);
        println!(
            "{:.2} {:.2} {:?} {} {} {:.2e} {:.4} {:.2} {:.0} {:.2} {:.0} {:.4} {:.4}",
            s.goal.x_m,
            s.goal.z_m,
            s.status,
            s.stats.iterations,
            s.stats.qp_iterations,
            s.stats.violation_inf,
            s.stats.cost,
            s.stats.solve_time_s,
            1e3 * s.stats.solve_time_s / s.stats.iterations.max(1) as f64,
            s.peak_voltage_v,
            s.peak_power_w,
            r.landing_error_m,
            r.pitch_error_rad
        );
    }
    println!("total {total_s:.1} s (warm start: {warm})");
    let paths = save_library(&a1_model::Robot::a1(), std::path::Path::new(&dir), &sols)?;
    println!("wrote {} files to {dir}", paths.len());
    Ok(())
}
