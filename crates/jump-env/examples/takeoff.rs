//! Where a tracked jump departs from its plan: the body (x, z, pitch and their rates) at
//! take-off and at the end of the trajectory in MuJoCo against the optimizer's plan, and the
//! feed-forward reward, for floor stiffnesses (MuJoCo `solref` time constant; 0.02 s is
//! MuJoCo's default, 0.003 s the scene's) with the controller's default `voltage-and-power`
//! limits and with `saturate` (torque clip only).
//!
//! `cargo run --release -p jump-env --example takeoff -- assets/trajectories/*.json`
#![allow(clippy::print_stdout, clippy::unwrap_used, clippy::expect_used)]

use jump_data::JumpTrajectory;
use jump_env::{EnvSettings, FeedForward, JumpEnv, from_trajectory, run_episode};

fn main() {
    for path in std::env::args().skip(1) {
        println!("{path}");
        one(&path);
    }
}

fn one(path: &str) {
    let robot = a1_model::Robot::a1();
    let t = JumpTrajectory::load(path).unwrap();
    let r = from_trajectory(&robot, "x", &t, 1e-3).unwrap();
    let coarse = &t.coarse;
    let at = |ts: f64| {
        let i = coarse
            .t_s
            .iter()
            .position(|&x| (x - ts).abs() < 1e-6)
            .unwrap();
        coarse.trunk[i]
    };
    let t_off = t.phase_end_s[1];
    let t_end = t.phase_end_s[2];
    println!(
        "plan  take-off {:?}",
        at(t_off).map(|v| (v * 1000.0).round() / 1000.0)
    );
    println!(
        "plan  end      {:?}",
        at(t_end).map(|v| (v * 1000.0).round() / 1000.0)
    );
    type Variant = (String, Box<dyn Fn(&mut EnvSettings)>);
    let mut variants: Vec<Variant> = Vec::new();
    for tc in [0.02, 0.01, 0.005, 0.003, 0.002] {
        variants.push((
            format!("solref {tc}"),
            Box::new(move |s: &mut EnvSettings| s.scene.ground_solref = [tc, 1.0]),
        ));
        variants.push((
            format!("solref {tc} saturate"),
            Box::new(move |s: &mut EnvSettings| {
                s.scene.ground_solref = [tc, 1.0];
                s.controller.limit_mode = motor_limits::LimitMode::Saturate;
            }),
        ));
    }
    for (name, f) in variants {
        let mut s = EnvSettings::default();
        f(&mut s);
        let mut env = JumpEnv::new(s, vec![r.clone()]).unwrap();
        env.set_record_trace(true);
        let rep = run_episode(&mut env, &FeedForward, 0).unwrap();
        let tr = env.last_trace().unwrap();
        let row = |ts: f64| {
            let k = ((ts * 1000.0).round() as usize).saturating_sub(1);
            let a = &tr.rows[k];
            let b = &tr.rows[k - 10];
            let dt = a.t_s - b.t_s;
            [
                a.base_pos_m[0] - r.start.x_m,
                a.base_pos_m[2],
                a.base_rpy_rad[1],
                (a.base_pos_m[0] - b.base_pos_m[0]) / dt,
                (a.base_pos_m[2] - b.base_pos_m[2]) / dt,
                (a.base_rpy_rad[1] - b.base_rpy_rad[1]) / dt,
            ]
            .map(|v| (v * 1000.0).round() / 1000.0)
        };
        println!(
            "{name:18} take-off {:?} end {:?} reward {:.1} err {:.3}",
            row(t_off),
            row(t_end),
            rep.reward,
            rep.landing_error_m
        );
    }
}
