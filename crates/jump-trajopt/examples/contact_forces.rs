//! Solve one jump and print, every 20 ms of the contact phases, each planar foot's contact
//! force and its friction use |f_x| / f_z (the cone allows `friction_coefficient`):
//! `cargo run --release -p jump-trajopt --example contact_forces -- 0.6 0.2`
//! (`SETTINGS='<json>'` overrides the default settings).
#![allow(clippy::print_stdout)]

use jump_trajopt::{JumpGoal, PlanarModel, TrajoptSettings, solve};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<f64> = std::env::args()
        .skip(1)
        .filter_map(|a| a.parse().ok())
        .collect();
    let goal = JumpGoal {
        x_m: args.first().copied().unwrap_or(0.6),
        z_m: args.get(1).copied().unwrap_or(0.2),
    };
    let settings: TrajoptSettings = match std::env::var("SETTINGS") {
        Ok(js) => serde_json::from_str(&js)?,
        Err(_) => TrajoptSettings::default(),
    };
    let sol = solve(&PlanarModel::a1(), &settings, goal, None)?;
    println!(
        "{:?} after {} iterations, violation {:.1e}",
        sol.status, sol.stats.iterations, sol.stats.violation_inf
    );
    println!("  t     front fx    fz   |fx|/fz   rear fx    fz   |fx|/fz");
    for k in sol.knots.iter().filter(|k| !k.midpoint) {
        let ms = (k.t_s * 1000.0).round() as i64;
        if ms % 20 != 0 || k.force_n.iter().all(Option::is_none) {
            continue;
        }
        let cell = |f: Option<[f64; 2]>| match f {
            Some([fx, fz]) => format!("{fx:8.1} {fz:7.1} {:6.2}", fx.abs() / fz.max(1e-9)),
            None => format!("{:>23}", "-"),
        };
        println!(
            "{:5.2} {}  {}",
            k.t_s,
            cell(k.force_n[0]),
            cell(k.force_n[1])
        );
    }
    Ok(())
}
