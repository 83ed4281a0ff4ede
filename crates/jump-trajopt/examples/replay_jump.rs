//! Solve one jump and replay it through the planar dynamics (RK4): open loop at 1 ms and
//! 0.25 ms, open loop with a 1e-6 rad initial pitch error (amplification of the unstable
//! open-loop dynamics), and with joint PD feedback (the paper's high gains, doubled for the planar
//! joints). `cargo run --release -p jump-trajopt --example replay_jump -- 0.6 0.0`
#![allow(clippy::print_stdout)]

use jump_trajopt::{
    JumpGoal, PlanarModel, ReplayFeedback, TrajoptSettings, local_defects_rad,
    replay_with_feedback, solve,
};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<f64> = std::env::args()
        .skip(1)
        .filter_map(|a| a.parse().ok())
        .collect();
    let goal = JumpGoal {
        x_m: args.first().copied().unwrap_or(0.6),
        z_m: args.get(1).copied().unwrap_or(0.0),
    };
    let m = PlanarModel::a1();
    let settings: TrajoptSettings = match std::env::var("SETTINGS") {
        Ok(js) => serde_json::from_str(&js)?,
        Err(_) => TrajoptSettings::default(),
    };
    let sol = solve(&m, &settings, goal, None)?;
    println!(
        "{:?} {} it, violation {:.2e}, {:.1} s",
        sol.status, sol.stats.iterations, sol.stats.violation_inf, sol.stats.solve_time_s
    );
    let pd = ReplayFeedback {
        kp_nm_per_rad: 600.0,
        kd_nm_s_per_rad: 6.0,
    };
    for (name, dt, fb, dp) in [
        ("open loop, 1 ms", 1e-3, None, 0.0),
        ("open loop, 0.25 ms", 2.5e-4, None, 0.0),
        ("open loop, 1 ms, pitch +1e-6 rad", 1e-3, None, 1e-6),
        ("joint PD 600/6, 1 ms", 1e-3, Some(pd), 0.0),
    ] {
        let r = replay_with_feedback(&m, &sol, dt, fb, dp);
        println!(
            "{name}: landing error {:.4} m, pitch error {:.4} rad, take-off error {:.4} m, max path error {:.4} m",
            r.landing_error_m, r.pitch_error_rad, r.takeoff_error_m, r.max_path_error_m
        );
    }
    for dt in [1e-3, 2.5e-4] {
        let d = local_defects_rad(&m, &sol, dt);
        println!(
            "local defect per interval (dt {dt}): double {:.2e}, rear {:.2e}, flight {:.2e} rad",
            d[0], d[1], d[2]
        );
    }
    Ok(())
}
