//! `jumpctl bench`: the adapter's step (apply torques + step + read state) and the whole jump
//! env (controller, limits, observation, resets) against a bare `mj_step` loop on the same
//! model, each on 1 and 2 threads started together behind a barrier (set-up not timed).

use std::time::Instant;

use a1_model::{JointId, NUM_JOINTS};
use anyhow::Context;
use mujoco_rs::prelude::MjData;
use sim_mujoco::{InitialState, Scene, SceneSettings};

/// Arguments of `jumpctl bench`.
#[derive(clap::Args, Debug)]
pub(crate) struct BenchArgs {
    /// Physics steps per measurement (each measurement restarts from standing).
    #[arg(long, default_value_t = 20_000)]
    steps: usize,
    /// Repetitions; medians are reported.
    #[arg(long, default_value_t = 5)]
    repeats: usize,
    /// Trajectory the env benchmark tracks.
    #[arg(long, default_value = "assets/trajectories/jump_x0.60_z0.00.json")]
    trajectory: std::path::PathBuf,
}

const KP: f64 = 300.0;
const KD: f64 = 3.0;

/// The adapter loop. With a barrier, the set-up (allocating the data, reset) happens before it
/// and only the stepping after it is timed. Returns the seconds spent stepping.
fn adapter_run(
    scene: &Scene,
    steps: usize,
    barrier: Option<&std::sync::Barrier>,
) -> anyhow::Result<f64> {
    let robot = scene.robot();
    let home = robot.home_pose();
    let mut sim = scene.sim()?;
    sim.reset(&InitialState::at_rest(
        robot.nominal_standing_height_m(),
        home,
    ))?;
    let mut state = sim.state();
    let mut tau = [0.0; NUM_JOINTS];
    if let Some(b) = barrier {
        b.wait();
    }
    let t0 = Instant::now();
    for _ in 0..steps {
        for id in JointId::ALL {
            let i = id.index();
            tau[i] = KP * (home[i] - state.q[i]) - KD * state.qdot[i];
        }
        sim.step(&tau)?;
        sim.read_state(&mut state);
    }
    Ok(t0.elapsed().as_secs_f64())
}

fn bare_run(
    scene: &Scene,
    steps: usize,
    barrier: Option<&std::sync::Barrier>,
) -> anyhow::Result<f64> {
    // Same model, same start, the same PD law, but straight on mj_step with raw indices.
    let robot = scene.robot();
    let home = robot.home_pose();
    let mut sim = scene.sim()?;
    sim.reset(&InitialState::at_rest(
        robot.nominal_standing_height_m(),
        home,
    ))?;
    let mut data = MjData::new(scene.model_arc());
    data.qpos_mut().copy_from_slice(sim.data().qpos());
    data.forward();
    let qadr: Vec<usize> = JointId::ALL.iter().map(|&id| 7 + id.index()).collect();
    if let Some(b) = barrier {
        b.wait();
    }
    let t0 = Instant::now();
    for _ in 0..steps {
        for (i, &a) in qadr.iter().enumerate() {
            let (q, v) = (data.qpos()[a], data.qvel()[a - 1]);
            data.ctrl_mut()[i] = KP * (home[i] - q) - KD * v;
        }
        data.step();
    }
    Ok(t0.elapsed().as_secs_f64())
}

/// Feed-forward jump episodes through the whole env (reset with scene, controller, limits,
/// physics, observation, report) until at least `ticks` physics steps have run. Returns
/// (seconds, physics ticks, policy steps).
fn env_run(
    references: &[jump_env::JumpReference],
    ticks: usize,
    seed: u64,
    barrier: Option<&std::sync::Barrier>,
) -> anyhow::Result<(f64, usize, usize)> {
    use sac::Env as _;
    let settings = jump_env::EnvSettings::default();
    let per_episode = jump_env::episode_ticks(&settings, &references[0]);
    let mut env = jump_env::JumpEnv::new(settings, references.to_vec())?;
    env.reset(seed)?; // builds and caches the scene outside the timing
    if let Some(b) = barrier {
        b.wait();
    }
    let zero = [0.0; jump_env::ACTION_DIM];
    let (mut done, mut policy_steps, mut k) = (0, 0, 0);
    let t0 = Instant::now();
    while done < ticks {
        env.reset(seed + k)?;
        loop {
            policy_steps += 1;
            if env.step(&zero)?.terminated {
                break;
            }
        }
        done += per_episode;
        k += 1;
    }
    Ok((t0.elapsed().as_secs_f64(), done, policy_steps))
}

/// Runs `f` on two threads started together; returns the wall time until both finished.
fn two_threads<T: Send>(
    f: impl Fn(&std::sync::Barrier) -> anyhow::Result<T> + Sync,
) -> anyhow::Result<(f64, Vec<T>)> {
    let barrier = std::sync::Barrier::new(3);
    let (wall, results) = std::thread::scope(|s| {
        let handles: Vec<_> = (0..2).map(|_| s.spawn(|| f(&barrier))).collect();
        barrier.wait();
        let t0 = Instant::now();
        let results: Vec<anyhow::Result<T>> = handles
            .into_iter()
            .map(|h| {
                h.join()
                    .unwrap_or_else(|_| Err(anyhow::anyhow!("thread panicked")))
            })
            .collect();
        (t0.elapsed().as_secs_f64(), results)
    });
    let results = results.into_iter().collect::<anyhow::Result<Vec<T>>>()?;
    Ok((wall, results))
}

fn median(mut xs: Vec<f64>) -> f64 {
    xs.sort_by(f64::total_cmp);
    xs[xs.len() / 2]
}

pub(crate) fn run(args: &BenchArgs) -> anyhow::Result<()> {
    anyhow::ensure!(
        args.steps > 0 && args.repeats > 0,
        "--steps and --repeats must be > 0"
    );
    let scene = Scene::a1(&SceneSettings::default()).context("building the A1 scene")?;
    anyhow::ensure!(
        scene.model().ffi().nv == 18 && scene.model().ffi().nq == 19,
        "bench assumes the A1 layout (free base first)"
    );
    let robot = a1_model::Robot::a1();
    let traj = jump_data::JumpTrajectory::load(&args.trajectory)
        .with_context(|| format!("loading {}", args.trajectory.display()))?;
    let reference = jump_env::from_trajectory(&robot, "bench", &traj, f64::INFINITY)?;
    let refs = vec![reference];
    let n = args.steps;
    let mut m: [Vec<f64>; 6] = Default::default();
    let mut policy_rate = Vec::new();
    for r in 0..args.repeats {
        m[0].push(n as f64 / bare_run(&scene, n, None)?);
        m[1].push(n as f64 / adapter_run(&scene, n, None)?);
        let (t, ticks, ps) = env_run(&refs, n, r as u64, None)?;
        m[2].push(ticks as f64 / t);
        policy_rate.push(ps as f64 / t);
        m[3].push(2.0 * n as f64 / two_threads(|b| bare_run(&scene, n, Some(b)))?.0);
        m[4].push(2.0 * n as f64 / two_threads(|b| adapter_run(&scene, n, Some(b)))?.0);
        let (wall, res) = two_threads(|b| env_run(&refs, n, r as u64, Some(b)))?;
        m[5].push(res.iter().map(|x| x.1).sum::<usize>() as f64 / wall);
    }
    let [b, a, e, b2, a2, e2] = m.map(median);
    println!(
        "physics steps per measurement: {n}, repeats: {} (medians); env: feed-forward episodes of {}",
        args.repeats,
        args.trajectory.display()
    );
    println!("                        1 thread (steps/s)   2 threads (steps/s)   2 / 1");
    for (name, one, two) in [
        ("bare mj_step loop", b, b2),
        ("adapter step", a, a2),
        ("env (physics ticks)", e, e2),
    ] {
        println!(
            "{name:22}  {one:>10.0} ({:>5.2} us)  {two:>12.0}        {:.3}",
            1e6 / one,
            two / one
        );
    }
    println!("env policy steps/s (1 thread): {:.0}", median(policy_rate));
    println!("adapter / bare            : {:.3}  (target >= 0.9)", a / b);
    println!("env / bare                : {:.3}  (target >= 0.8)", e / b);
    println!("adapter 2 threads / 1     : {:.3}  (target >= 1.8)", a2 / a);
    println!("env 2 threads / 1         : {:.3}  (target >= 1.8)", e2 / e);
    println!(
        "bare mj_step 2 threads / 1: {:.3}  (what the machine allows)",
        b2 / b
    );
    Ok(())
}
