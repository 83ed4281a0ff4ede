//! One phase of a plan in MuJoCo, started from the plan's own state: is the mismatch made in
//! this phase, or carried in from the one before? Puts the robot at the plan's state at `t0`
//! (trunk pose and velocity, all 12 joints), tracks the plan with the env's controller (high
//! gains, `voltage-and-power`) until `t1`, and prints the trunk against the plan every 20 ms.
//! With `air`, the robot starts 2 m higher so no foot can touch anything (a flight check).
//! Scene options: `elliptic`, `pyramidal` (MuJoCo's default cone; the scene's is elliptic), `impratio=`, `noslip=`, `solref=`, `friction=`; `saturate` (torque clip only); `every=<ms>`
//! sets the print interval (default 20). The last columns: the rear-right foot-sphere centre
//! (world x), the slip speed of its contact point (centre speed minus r times the foot's
//! angular speed; 0 when rolling) and its ground force ratios f_x / f_z, f_y / f_z.
//!
//! `cargo run --release -p jump-env --example segment_check -- assets/trajectories/jump_x0.70_z0.30.json 0.8 1.2 air`
#![allow(clippy::print_stdout, clippy::unwrap_used, clippy::expect_used)]

use jump_control::{JointState, Phase, TrackingController};
use jump_data::JumpTrajectory;
use jump_env::{EnvSettings, from_trajectory};
use nalgebra::{UnitQuaternion, Vector3};

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let t = JumpTrajectory::load(&args[0]).unwrap();
    let t0: f64 = args[1].parse().unwrap();
    let t1: f64 = args[2].parse().unwrap();
    let air = args.iter().any(|a| a == "air");
    let every: usize = args
        .iter()
        .find_map(|a| a.strip_prefix("every="))
        .map_or(20, |v| v.parse().unwrap());
    let robot = a1_model::Robot::a1();
    let r = from_trajectory(&robot, "x", &t, 1e-3).unwrap();
    let mut s = EnvSettings::default();
    if args.iter().any(|a| a == "saturate") {
        s.controller.limit_mode = motor_limits::LimitMode::Saturate;
    }
    let mut scene_settings = s.scene.clone();
    for a in &args[3..] {
        if a == "elliptic" {
            scene_settings.friction_cone = sim_mujoco::FrictionCone::Elliptic;
        } else if a == "pyramidal" {
            scene_settings.friction_cone = sim_mujoco::FrictionCone::Pyramidal;
        } else if let Some(v) = a.strip_prefix("impratio=") {
            scene_settings.impratio = v.parse().unwrap();
        } else if let Some(v) = a.strip_prefix("noslip=") {
            scene_settings.noslip_iterations = v.parse().unwrap();
        } else if let Some(v) = a.strip_prefix("solref=") {
            scene_settings.ground_solref[0] = v.parse().unwrap();
        } else if let Some(v) = a.strip_prefix("friction=") {
            scene_settings.foot_friction = v.parse().unwrap();
        }
    }
    if t.goal.z_m > 0.0 && !air {
        scene_settings.platform = Some(jump_env::platform_for(&robot, &r));
    }
    let scene = sim_mujoco::Scene::a1(&scene_settings).unwrap();
    let mut sim = scene.sim().unwrap();
    let ctrl = TrackingController::new(robot.clone(), s.controller).unwrap();
    let f = &t.fine;
    let k0 = (t0 / f.dt_s).round() as usize;
    let k1 = ((t1 / f.dt_s).round() as usize).min(f.len() - 1);
    let p = f.trunk[k0];
    let lift = if air { 2.0 } else { 0.0 };
    sim.reset(&sim_mujoco::InitialState {
        base_pos_world: Vector3::new(p[0], 0.0, p[1] + lift),
        base_quat: UnitQuaternion::from_euler_angles(0.0, p[2], 0.0),
        base_lin_vel_world: Vector3::new(p[3], 0.0, p[4]),
        base_ang_vel_body: Vector3::new(0.0, p[5], 0.0),
        q: f.q_rad[k0],
        qdot: f.qd_rad_s[k0],
    })
    .unwrap();
    println!(
        "  t    | plan x     z      pitch   wy    | sim x      z      pitch   wy    | d pitch  d wy | RR centre x, slip vx, fx/fz fy/fz | RR f_z (N), plan RR hip tau (N m) | contacts"
    );
    for k in k0..k1 {
        let st = sim.state();
        if (k - k0).is_multiple_of(every) {
            let (_, pitch, _) = st.base_quat.euler_angles();
            let pl = f.trunk[k];
            let rr = a1_model::Leg::RearRight.index();
            let w_foot = st.base_ang_vel_body.y + st.qdot[7] + st.qdot[8];
            let slip = st.foot_vel_world[rr].x - robot.foot_radius_m() * w_foot;
            let grf = st.foot_force_world[rr];
            println!(
                "{:.3} | {:+.4} {:.4} {:+.4} {:+.3} | {:+.4} {:.4} {:+.4} {:+.3} | {:+.4} {:+.3} | {:+.4} {:+.4} {:+.2} {:+.2} | {:6.1} {:+.2} | {:?}",
                f.t_s[k],
                pl[0],
                pl[1],
                pl[2],
                pl[5],
                st.base_pos_world.x,
                st.base_pos_world.z - lift,
                pitch,
                st.base_ang_vel_body.y,
                pitch - pl[2],
                st.base_ang_vel_body.y - pl[5],
                st.foot_pos_world[rr].x,
                slip,
                grf.x / grf.z.max(1e-9),
                grf.y / grf.z.max(1e-9),
                grf.z,
                f.tau_nm[k][6],
                st.foot_contact
            );
        }
        let phase = if k >= r.flight_start_index {
            Phase::Flight
        } else {
            Phase::Contact
        };
        let js = JointState::from_slices(&st.q, &st.qdot).unwrap();
        let out = ctrl.compute(&r.samples[k], &js, None, phase).unwrap();
        sim.step(&out.torque_nm).unwrap();
    }
}
