//! `jumpctl stand`: the robot (`--robot`, default the A1) holds its stand pose under a joint PD.

use a1_model::{JointId, Leg, NUM_JOINTS};
use anyhow::Context;
use sim_mujoco::{InitialState, Scene, SceneSettings};

/// Arguments of `jumpctl stand`.
#[derive(clap::Args, Debug)]
pub(crate) struct StandArgs {
    /// How long to stand (s).
    #[arg(long, default_value_t = 5.0)]
    seconds: f64,
    /// Joint PD stiffness (N m/rad; default: the robot's high gains, the A1's 300).
    #[arg(long)]
    kp: Option<f64>,
    /// Joint PD damping (N m s/rad; default: the robot's high gains, the A1's 3).
    #[arg(long)]
    kd: Option<f64>,
    /// Print a line every this many seconds.
    #[arg(long, default_value_t = 0.5)]
    every: f64,
}

pub(crate) fn run(args: &StandArgs, robot: &super::Robot) -> anyhow::Result<()> {
    anyhow::ensure!(
        args.seconds.is_finite() && args.seconds > 0.0,
        "--seconds must be a positive number, got {}",
        args.seconds
    );
    anyhow::ensure!(
        args.every > 0.0,
        "--every must be positive, got {}",
        args.every
    );
    let folder = robot.load()?;
    let high = folder.description().gains.high;
    let (kp, kd) = (
        args.kp.unwrap_or(high.kp_nm_per_rad),
        args.kd.unwrap_or(high.kd_nm_s_per_rad),
    );
    let scene = Scene::build(folder.robot(), folder.urdf_xml(), &SceneSettings::default())
        .with_context(|| format!("building the {} scene", folder.name()))?;
    let robot = scene.robot();
    let home = robot.home_pose();
    let nominal = robot.nominal_standing_height_m();
    let mut sim = scene.sim()?;
    sim.reset(&InitialState::at_rest(nominal, home))?;
    println!(
        "{} standing under joint PD (Kp {kp}, Kd {kd}), nominal base height {:.4} m, total mass {:.3} kg",
        folder.name(),
        nominal,
        scene.total_mass_kg()
    );
    println!(
        "{:>6}  {:>9}  {:>8} {:>8} {:>8} {:>8}  (vertical foot forces, N)",
        "t (s)",
        "height (m)",
        Leg::ALL[0].prefix(),
        Leg::ALL[1].prefix(),
        Leg::ALL[2].prefix(),
        Leg::ALL[3].prefix()
    );
    let dt = scene.settings().timestep_s;
    let steps = (args.seconds / dt).round() as usize;
    let every = ((args.every / dt).round() as usize).max(1);
    let mut tau = [0.0; NUM_JOINTS];
    let mut state = sim.state();
    for k in 0..=steps {
        if k % every == 0 {
            let f = state.foot_force_world;
            println!(
                "{:>6.2}  {:>10.4}  {:>8.1} {:>8.1} {:>8.1} {:>8.1}",
                state.time_s, state.base_pos_world.z, f[0].z, f[1].z, f[2].z, f[3].z
            );
        }
        if k == steps {
            break;
        }
        for id in JointId::ALL {
            let i = id.index();
            tau[i] = kp * (home[i] - state.q[i]) - kd * state.qdot[i];
        }
        sim.step(&tau)
            .with_context(|| format!("simulating at t = {:.3} s", state.time_s))?;
        sim.read_state(&mut state);
    }
    let drift = (state.base_pos_world.z - nominal) * 1000.0;
    println!(
        "final base height {:.4} m ({drift:+.1} mm from nominal)",
        state.base_pos_world.z
    );
    Ok(())
}
