//! `jumpctl bench sim`: the adapter's step (apply torques + step + read state) against a bare
//! `mj_step` loop on the same model, and 2 threads against 1.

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
}

const KP: f64 = 300.0;
const KD: f64 = 3.0;

fn adapter_run(scene: &Scene, steps: usize) -> anyhow::Result<f64> {
    adapter_run_synced(scene, steps, None)
}

/// The adapter loop; with a barrier, the set-up (allocating the data, reset) happens before it
/// and only the stepping after it is timed by the caller.
fn adapter_run_synced(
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
    Ok(steps as f64 / t0.elapsed().as_secs_f64())
}

fn bare_run(scene: &Scene, steps: usize) -> anyhow::Result<f64> {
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
    let t0 = Instant::now();
    for _ in 0..steps {
        for (i, &a) in qadr.iter().enumerate() {
            let (q, v) = (data.qpos()[a], data.qvel()[a - 1]);
            data.ctrl_mut()[i] = KP * (home[i] - q) - KD * v;
        }
        data.step();
    }
    Ok(steps as f64 / t0.elapsed().as_secs_f64())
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
    let (mut bare, mut adapter, mut two) = (Vec::new(), Vec::new(), Vec::new());
    for _ in 0..args.repeats {
        bare.push(bare_run(&scene, args.steps)?);
        adapter.push(adapter_run(&scene, args.steps)?);
        let t0 = Instant::now();
        let results: Vec<anyhow::Result<f64>> = std::thread::scope(|s| {
            let handles: Vec<_> = (0..2)
                .map(|_| s.spawn(|| adapter_run(&scene, args.steps)))
                .collect();
            handles
                .into_iter()
                .map(|h| {
                    h.join()
                        .unwrap_or_else(|_| Err(anyhow::anyhow!("thread panicked")))
                })
                .collect()
        });
        for r in results {
            r?;
        }
        two.push(2.0 * args.steps as f64 / t0.elapsed().as_secs_f64());
    }
    let (b, a, t) = (median(bare), median(adapter), median(two));
    println!(
        "steps per measurement: {}, repeats: {} (medians)",
        args.steps, args.repeats
    );
    println!(
        "bare mj_step loop      : {:>10.0} steps/s ({:.2} us/step)",
        b,
        1e6 / b
    );
    println!(
        "adapter, 1 thread      : {:>10.0} steps/s ({:.2} us/step)",
        a,
        1e6 / a
    );
    println!("adapter, 2 threads     : {:>10.0} steps/s", t);
    println!("adapter / bare         : {:.3}  (target >= 0.9)", a / b);
    println!("2 threads / 1 thread   : {:.3}  (target >= 1.8)", t / a);
    Ok(())
}
