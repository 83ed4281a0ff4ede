//! Print (JSON, stdout) what the IPOPT reference (`scripts/ipopt-reference/reference.py`) needs
//! to rebuild the jump NLP without re-typing a number: the planar model, the default settings, the
//! motor constants of the voltage rows, the 13 library goals, the crouch and landing heights, and
//! model values at a few fixed states for its `--check` mode.
//!
//! `cargo run --release -p jump-trajopt --example export_problem [-- --solve 0.6:0.0 ...] > problem.json`
//!
//! With `--solve x:z` (repeatable) it also solves that goal with this crate (default settings
//! less the battery-power row, as the reference) and adds the [`jump_trajopt::Solution`] under
//! `rust_solutions`, so the reference can evaluate its own NLP at our optimum.
//!
//! Public API only. The cold initial guess (`Transcription::cold_guess`), the goal's boundary
//! poses and the platform edge are crate-private; the reference computes them the same way from
//! the numbers below (see its README).
#![allow(clippy::print_stdout)]

use jump_trajopt::{FOOT_FRONT, FOOT_REAR, JumpGoal, NQ, NU, PlanarModel, TrajoptSettings, solve};
use serde_json::{Value, json};

/// A state of the model check: q, qd, qdd, tau and the two feet's (x, z) forces.
type CheckState = ([f64; NQ], [f64; NQ], [f64; NQ], [f64; NU], [[f64; 2]; 2]);

/// A deterministic state for the model check, spread over the joint ranges (a fixed linear
/// congruential sequence, so the file is the same on every run).
fn check_state(seed: u64) -> CheckState {
    let mut s = seed.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1);
    let mut next = move || {
        s = s
            .wrapping_mul(6_364_136_223_846_793_005)
            .wrapping_add(1_442_695_040_888_963_407);
        // in [-1, 1)
        ((s >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    };
    let q = [
        0.3 * next(),
        0.25 + 0.1 * next(),
        0.5 * next(),
        0.9 + 0.5 * next(),
        -1.8 + 0.5 * next(),
        0.9 + 0.5 * next(),
        -1.8 + 0.5 * next(),
    ];
    let qd: [f64; NQ] = std::array::from_fn(|_| 3.0 * next());
    let qdd: [f64; NQ] = std::array::from_fn(|_| 20.0 * next());
    let tau: [f64; NU] = std::array::from_fn(|_| 30.0 * next());
    let f = [
        [40.0 * next(), 100.0 + 50.0 * next()],
        [40.0 * next(), 100.0 + 50.0 * next()],
    ];
    (q, qd, qdd, tau, f)
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let model = PlanarModel::a1();
    let settings = TrajoptSettings::default();
    let motor = motor_limits::MotorModel::new(settings.motor)?;
    // gravity from the public model: the bias at rest is the weight, on z
    let rest = model.rigid_body_terms(&[0.0, 0.3, 0.0, 0.9, -1.8, 0.9, -1.8], &[0.0; NQ]);
    let gravity = rest.bias[1] / model.total_mass_kg();
    let [t0, c0] = settings.initial_joints_rad;
    let [t1, c1] = settings.landing_joints_rad;

    let mut checks = Vec::new();
    for seed in 1..=3u64 {
        let (q, qd, qdd, tau, f) = check_state(seed);
        let rb = model.rigid_body_terms(&q, &qd);
        let pts = model.points(&q);
        let residual = |forces: &[Option<[f64; 2]>; 2]| -> Vec<f64> {
            model
                .dynamics_residual(&q, &qd, &qdd, &tau, forces)
                .to_vec()
        };
        checks.push(json!({
            "q": q, "qd": qd, "qdd": qdd, "tau": tau, "forces": f,
            "mass": rb.mass, "bias": rb.bias,
            "foot_position": [model.foot_position(&q, FOOT_FRONT), model.foot_position(&q, FOOT_REAR)],
            "contact_position": [model.contact_position(&q, FOOT_FRONT), model.contact_position(&q, FOOT_REAR)],
            "contact_jacobian": [model.contact_jacobian(&q, FOOT_FRONT), model.contact_jacobian(&q, FOOT_REAR)],
            "hip": pts.hip, "knee": pts.knee, "foot": pts.foot,
            "residual_double": residual(&[Some(f[0]), Some(f[1])]),
            "residual_rear": residual(&[None, Some(f[1])]),
            "residual_flight": residual(&[None, None]),
        }));
    }

    let mut solutions = Vec::new();
    let args: Vec<String> = std::env::args().skip(1).collect();
    for pair in args.windows(2) {
        if pair[0] != "--solve" {
            continue;
        }
        let (x, z) = pair[1].split_once(':').ok_or("--solve takes x:z")?;
        let goal = JumpGoal {
            x_m: x.parse()?,
            z_m: z.parse()?,
        };
        let reference = TrajoptSettings {
            power_limit: false,
            ..settings.clone()
        };
        solutions.push(serde_json::to_value(solve(
            &model, &reference, goal, None,
        )?)?);
    }

    let out: Value = json!({
        "model": model,
        "total_mass_kg": model.total_mass_kg(),
        "gravity_m_s2": gravity,
        "settings": settings,
        "motor": {
            "alpha_v_per_nm": motor.alpha_v_per_nm(),
            "beta_v_s_per_rad": motor.beta_v_s_per_rad(),
            "battery_voltage_v": motor.battery_voltage_v(),
            "battery_power_w": motor.battery_power_w(),
        },
        "goals": jump_trajopt::library_goals(&a1_model::RobotFolder::a1()).iter().map(|g| json!({"x_m": g.x_m, "z_m": g.z_m})).collect::<Vec<_>>(),
        "initial_standing_height_m": model.standing_height_m(t0, c0),
        "landing_standing_height_m": model.standing_height_m(t1, c1),
        "landing_foot_in_hip_m": model.foot_in_hip_m(t1, c1),
        "checks": checks,
        "rust_solutions": solutions,
    });
    println!("{}", serde_json::to_string_pretty(&out)?);
    Ok(())
}
