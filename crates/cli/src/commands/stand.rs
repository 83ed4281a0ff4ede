//! `jumpctl stand`: the A1 holds its home pose under a joint PD.

use a1_model::{JointId, Leg, NUM_JOINTS};
use anyhow::Context;
use sim_mujoco::{InitialState, Scene, SceneSettings};

/// Arguments of `jumpctl stand`.
#[derive(clap::Args, Debug)]
pub(crate) struct StandArgs {
    /// How long to stand (s).
    #[arg(long, default_value_t = 5.0)]
    seconds: f64,
    /// Joint PD stiffness (N m/rad).
    #[arg(long, default_value_t = 300.0)]
    kp: f64,
    /// Joint PD damping (N m s/rad).
    #[arg(long, default_value_t = 3.0)]
    kd: f64,
    /// Print a line every this many seconds.
    #[arg(long, default_value_t = 0.5)]
    every: f64,
}

pub(crate) fn run(args: &StandArgs) -> anyhow::Result<()> {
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
    let scene = Scene::a1(&SceneSettings::default()).context("building the A1 scene")?;
    let robot = scene.robot();
    let home = robot.home_pose();
    let nominal = robot.nominal_standing_height_m();
    let mut sim = scene.sim()?;
    sim.reset(&InitialState::at_rest(nominal, home))?;
    println!(
        "A1 standing under joint PD (Kp {}, Kd {}), nominal base height {:.4} m, total mass {:.3} kg",
        args.kp,
        args.kd,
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
            tau[i] = args.kp * (home[i] - state.q[i]) - args.kd * state.qdot[i];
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
