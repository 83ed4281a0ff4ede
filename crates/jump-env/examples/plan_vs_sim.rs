//! Plan against MuJoCo, every 20 ms of one feed-forward episode: the trunk (x, z, pitch), the
//! rear-right thigh/calf angle error and torques (plan, commanded, applied), the contacts, the
//! voltage and power demand. The tool behind the baseline diagnosis in
//! `docs/decisions/tracking-fidelity.md`.
//!
//! `cargo run --release -p jump-env --example plan_vs_sim -- assets/trajectories/jump_x0.60_z0.20.json [saturate|voltage|friction=|armature=|impratio=|noslip=|nojointloss|elliptic|pyramidal|landing_kp=|landing_kd=|solref=]`
#![allow(clippy::print_stdout, clippy::unwrap_used, clippy::expect_used)]

use jump_data::JumpTrajectory;
use jump_env::{EnvSettings, FeedForward, JumpEnv, from_trajectory, run_episode};

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let path = &args[0];
    let robot = a1_model::Robot::a1();
    let t = JumpTrajectory::load(path).unwrap();
    let r = from_trajectory(&robot, "x", &t, 1e-3).unwrap();
    let mut s = EnvSettings::default();
    for a in &args[1..] {
        match a.as_str() {
            mode if mode.parse::<motor_limits::LimitMode>().is_ok() => {
                s.controller.limit_mode = mode.parse().unwrap();
            }
            other => {
                if let Some(v) = other.strip_prefix("friction=") {
                    s.scene.foot_friction = v.parse().unwrap();
                } else if let Some(v) = other.strip_prefix("armature=") {
                    s.scene.joint_armature_kg_m2 = v.parse().unwrap();
                } else if let Some(v) = other.strip_prefix("impratio=") {
                    s.scene.impratio = v.parse().unwrap();
                } else if let Some(v) = other.strip_prefix("noslip=") {
                    s.scene.noslip_iterations = v.parse().unwrap();
                } else if other == "nojointloss" {
                    s.scene.joint_friction_nm = Some(0.0);
                    s.scene.joint_damping_nm_s_per_rad = Some(0.0);
                } else if other == "elliptic" {
                    s.scene.friction_cone = sim_mujoco::FrictionCone::Elliptic;
                } else if other == "pyramidal" {
                    s.scene.friction_cone = sim_mujoco::FrictionCone::Pyramidal;
                } else if let Some(v) = other.strip_prefix("landing_kp=") {
                    s.landing.kp_nm_per_rad = v.parse().unwrap();
                } else if let Some(v) = other.strip_prefix("landing_kd=") {
                    s.landing.kd_nm_s_per_rad = v.parse().unwrap();
                } else if let Some(v) = other.strip_prefix("solref=") {
                    s.scene.ground_solref[0] = v.parse().unwrap();
                }
            }
        }
    }
    let mut env = JumpEnv::new(s, vec![r.clone()]).unwrap();
    env.set_record_trace(true);
    let rep = run_episode(&mut env, &FeedForward, 0).unwrap();
    let tr = env.last_trace().unwrap();
    let f = &t.fine;
    println!(
        "reward {:.1} landing err {:.3} m pitch {:.1} deg; phases end {:?}; final rpy {:?}",
        rep.reward,
        rep.landing_error_m,
        rep.final_pitch_deg,
        t.phase_end_s,
        tr.rows.last().unwrap().base_rpy_rad
    );
    println!(
        "  t    ct  | plan x     z     pitch | sim  x     z     pitch | RRthigh dq  RRcalf dq | tau RRt plan/cmd/app | tau RRc plan/cmd/app | V RRt  V RRc |  P   | FR foot dx dz | RR foot dx dz | rolling FR RR | plan vx vz wy | sim vx vz wy | plan FR foot dx dz | GRF FR x z | GRF RR x z | plan RR foot dx dz"
    );
    let foot_world = |row: &jump_env::TraceRow, leg: a1_model::Leg| {
        let [w, x, y, z] = row.base_quat_wxyz;
        let rot = nalgebra::UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(w, x, y, z));
        let p = nalgebra::Vector3::from(row.base_pos_m)
            + rot * robot.foot_position(leg, &leg.of(&row.q_rad));
        [p.x, p.z]
    };
    let f0 = foot_world(&tr.rows[0], a1_model::Leg::FrontRight);
    let r0 = foot_world(&tr.rows[0], a1_model::Leg::RearRight);
    let abs_calf =
        |row: &jump_env::TraceRow, j: usize| row.base_rpy_rad[1] + row.q_rad[j] + row.q_rad[j + 1];
    let (af0, ar0) = (abs_calf(&tr.rows[0], 1), abs_calf(&tr.rows[0], 7));
    let rad = robot.foot_radius_m();
    let plan_leg_foot = |pt: [f64; 6], i: usize, leg: a1_model::Leg| {
        let rot = nalgebra::UnitQuaternion::from_euler_angles(0.0, pt[2], 0.0);
        let p = rot * robot.foot_position(leg, &leg.of(&f.q_rad[i]));
        [pt[0] + p.x, pt[1] + p.z]
    };
    let plan_foot = |pt: [f64; 6], i: usize| plan_leg_foot(pt, i, a1_model::Leg::FrontRight);
    let plan_rear = |pt: [f64; 6], i: usize| plan_leg_foot(pt, i, a1_model::Leg::RearRight);
    let pf0 = plan_foot(f.trunk[0], 0);
    let pr0 = plan_rear(f.trunk[0], 0);
    for (k, row) in tr.rows.iter().enumerate() {
        if (k + 1) % 20 != 0 {
            continue;
        }
        let i = k + 1;
        let (pt, ptr) = if i < f.len() {
            (f.trunk[i], Some(i))
        } else {
            (*f.trunk.last().unwrap(), None)
        };
        let ct: String = row
            .contact
            .iter()
            .map(|&c| if c { '1' } else { '0' })
            .collect();
        let (dqt, dqc, tpt, tpc) = match ptr {
            Some(i) => (
                row.q_rad[7] - f.q_rad[i][7],
                row.q_rad[8] - f.q_rad[i][8],
                f.tau_nm[i][7],
                f.tau_nm[i][8],
            ),
            None => (0.0, 0.0, 0.0, 0.0),
        };
        println!(
            "{:5.3} {ct} | {:6.3} {:6.3} {:6.3} | {:6.3} {:6.3} {:6.3} | {:7.3} {:7.3} | {:6.1} {:6.1} {:6.1} | {:6.1} {:6.1} {:6.1} | {:5.1} {:5.1} | {:5.0} | {:6.3} {:6.3} | {:6.3} {:6.3} | {:6.3} {:6.3} | {:6.2} {:6.2} {:6.2} | {:6.2} {:6.2} {:6.2} | {:6.3} {:6.3} | {:6.1} {:6.1} | {:6.1} {:6.1} | {:6.3} {:6.3}",
            row.t_s,
            pt[0],
            pt[1],
            pt[2],
            row.base_pos_m[0] - r.start.x_m + t.initial_trunk[0],
            row.base_pos_m[2],
            row.base_rpy_rad[1],
            dqt,
            dqc,
            tpt,
            row.tau_commanded_nm[7],
            row.tau_applied_nm[7],
            tpc,
            row.tau_commanded_nm[8],
            row.tau_applied_nm[8],
            row.voltage_v[7],
            row.voltage_v[8],
            row.power_commanded_w,
            foot_world(row, a1_model::Leg::FrontRight)[0] - f0[0],
            foot_world(row, a1_model::Leg::FrontRight)[1] - f0[1],
            foot_world(row, a1_model::Leg::RearRight)[0] - r0[0],
            foot_world(row, a1_model::Leg::RearRight)[1] - r0[1],
            rad * (abs_calf(row, 1) - af0),
            rad * (abs_calf(row, 7) - ar0),
            pt[3],
            pt[4],
            pt[5],
            (row.base_pos_m[0] - tr.rows[k - 2].base_pos_m[0]) / 0.002,
            (row.base_pos_m[2] - tr.rows[k - 2].base_pos_m[2]) / 0.002,
            (row.base_rpy_rad[1] - tr.rows[k - 2].base_rpy_rad[1]) / 0.002,
            plan_foot(pt, ptr.unwrap_or(f.len() - 1))[0] - pf0[0],
            plan_foot(pt, ptr.unwrap_or(f.len() - 1))[1] - pf0[1],
            row.foot_force_n[0][0] + row.foot_force_n[1][0],
            row.foot_force_n[0][2] + row.foot_force_n[1][2],
            row.foot_force_n[2][0] + row.foot_force_n[3][0],
            row.foot_force_n[2][2] + row.foot_force_n[3][2],
            plan_rear(pt, ptr.unwrap_or(f.len() - 1))[0] - pr0[0],
            plan_rear(pt, ptr.unwrap_or(f.len() - 1))[1] - pr0[1],
        );
    }
}
