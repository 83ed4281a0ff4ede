//! A hand-written "leveling" policy, to see how much the foot-offset action space can recover
//! under blocks before any learning: from the episode's start state (the first block of the
//! observation) it reads each foot's height in the world, and offsets every foot's desired
//! position in the trunk frame by `gain x (its height - the mean height)` along the trunk's z,
//! constant over the episode, so that the trunk would stand level on the blocks.
//!
//! `cargo run --release -p jump-env --example leveling -- DIR NOISE EPISODES GAIN...`
//! e.g. `... -- assets/trajectories blocks-10cm 50 0 0.5 1`
#![allow(clippy::print_stdout, clippy::unwrap_used, clippy::expect_used)]

use jump_env::{
    ACTION_DIM, ActionSource, EnvSettings, FeedForward, NoisePreset, STATE_DIM, STATE_FIELDS,
    evaluate, field_offset, load_library,
};
use nalgebra::{Quaternion, UnitQuaternion, Vector3};

struct Leveling {
    gain: f64,
    max_offset_m: f64,
}

impl ActionSource for Leveling {
    fn action(&self, obs: &[f64]) -> Result<Vec<f64>, String> {
        let start = &obs[..STATE_DIM];
        let field = |name: &str, len: usize| {
            let off = field_offset(name).unwrap();
            let scale = STATE_FIELDS.iter().find(|f| f.name == name).unwrap().scale;
            (0..len).map(|i| start[off + i] / scale).collect::<Vec<_>>()
        };
        let q = field("base_quat", 4);
        let rot = UnitQuaternion::from_quaternion(Quaternion::new(q[0], q[1], q[2], q[3]));
        let feet = field("foot_pos", 12);
        let world_z: Vec<f64> = (0..4)
            .map(|l| (rot * Vector3::new(feet[3 * l], feet[3 * l + 1], feet[3 * l + 2])).z)
            .collect();
        let mean = world_z.iter().sum::<f64>() / 4.0;
        let mut a = vec![0.0; ACTION_DIM];
        for l in 0..4 {
            a[3 * l + 2] = (self.gain * (world_z[l] - mean) / self.max_offset_m).clamp(-1.0, 1.0);
        }
        Ok(a)
    }
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let robot = a1_model::Robot::a1();
    let refs = load_library(&robot, std::path::Path::new(&args[0]), 1e-6).unwrap();
    let preset: NoisePreset = args[1].parse().unwrap();
    let episodes: usize = args[2].parse().unwrap();
    let mut settings = EnvSettings::default();
    settings.noise = preset.settings();
    for g in &args[3..] {
        let gain: f64 = g.parse().unwrap();
        let source: Box<dyn ActionSource> = if gain == 0.0 {
            Box::new(FeedForward)
        } else {
            Box::new(Leveling {
                gain,
                max_offset_m: settings.controller.max_offset_m,
            })
        };
        let reports = evaluate(
            &a1_model::RobotFolder::a1(),
            &settings,
            &refs,
            source.as_ref(),
            episodes,
            0,
            2,
            &|_| {},
        )
        .unwrap();
        let r: Vec<f64> = reports.iter().map(|r| r.reward).collect();
        let mean = r.iter().sum::<f64>() / r.len() as f64;
        let ok = reports.iter().filter(|r| r.landed).count();
        println!("gain {gain}: mean reward {mean:.1} over {episodes}, success {ok}");
    }
}
