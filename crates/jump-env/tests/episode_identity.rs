//! Pins the env's episodes bit for bit: for a fixed set of cases (ideal and blocks, high and low
//! gains, zero actions, seeded random actions through a delayed, weakened, limited plant with
//! ramped offsets, and a committed policy), the episode report and a hash of every value of
//! every 1 kHz trace row must equal `fixtures/episode-identity.json`.
//!
//! The fixture was written by the env before its episode loop moved onto `jump-runner`'s
//! `RobotIo` runner, so this test is the proof that the runner reproduces those episodes
//! exactly. Rewrite it only for an intended change of the episodes:
//! `JUMPCTL_WRITE_FIXTURE=1 cargo test -p jump-env --test episode_identity`.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::{Path, PathBuf};

use jump_env::{ACTION_DIM, EnvSettings, EpisodeTrace, JumpEnv, NoisePreset};
use motor_limits::LimitMode;
use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

mod common;

#[derive(Debug, PartialEq, Serialize, Deserialize)]
struct Case {
    name: String,
    seed: u64,
    /// The report as JSON (serde_json writes f64 exactly: shortest round-trip form).
    report: String,
    /// FNV-1a over the bits of every number and flag of every trace row.
    trace_hash: String,
    rows: usize,
}

fn fixture_path() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/episode-identity.json")
}

struct Fnv(u64);

impl Fnv {
    fn f(&mut self, x: f64) {
        for b in x.to_bits().to_le_bytes() {
            self.0 ^= u64::from(b);
            self.0 = self.0.wrapping_mul(0x0100_0000_01b3);
        }
    }
    fn all(&mut self, xs: &[f64]) {
        xs.iter().for_each(|&x| self.f(x));
    }
}

fn trace_hash(t: &EpisodeTrace) -> String {
    let mut h = Fnv(0xcbf2_9ce4_8422_2325);
    for r in &t.rows {
        h.f(r.t_s);
        h.f(r.phase as u8 as f64);
        h.all(&r.base_pos_m);
        h.all(&r.base_quat_wxyz);
        h.all(&r.base_rpy_rad);
        h.all(&r.q_rad);
        h.all(&r.qdot_rad_s);
        h.all(&r.tau_requested_nm);
        h.all(&r.tau_commanded_nm);
        h.all(&r.tau_applied_nm);
        h.all(&r.voltage_v);
        h.f(r.power_commanded_w);
        h.f(r.power_applied_w);
        r.contact.iter().for_each(|&c| h.f(f64::from(u8::from(c))));
        h.all(&r.offsets_m);
        r.foot_pos_m.iter().for_each(|p| h.all(p));
        r.foot_force_n.iter().for_each(|p| h.all(p));
    }
    format!("{:016x}", h.0)
}

/// How a case picks its actions.
enum Actions {
    Zero,
    Random(u64),
    Policy(Box<sac::Policy>),
}

fn run(env: &mut JumpEnv, seed: u64, actions: &Actions) -> (String, String, usize) {
    let mut rng = ChaCha8Rng::seed_from_u64(match actions {
        Actions::Random(s) => *s,
        _ => 0,
    });
    let mut obs = env.reset_episode(seed).unwrap();
    loop {
        let a: Vec<f64> = match actions {
            Actions::Zero => vec![0.0; ACTION_DIM],
            Actions::Random(_) => (0..ACTION_DIM)
                .map(|_| rng.random_range(-1.0..1.0))
                .collect(),
            Actions::Policy(p) => p.act(&obs).unwrap(),
        };
        let step = env.step_episode(&a).unwrap();
        if step.terminated {
            break;
        }
        obs = step.obs;
    }
    let report = serde_json::to_string(env.last_report().unwrap()).unwrap();
    let trace = env.last_trace().unwrap();
    (report, trace_hash(trace), trace.rows.len())
}

fn cases() -> Vec<Case> {
    let library = common::library();
    let ideal = EnvSettings {
        noise: NoisePreset::Ideal.settings(),
        ..EnvSettings::default()
    };
    let mut low = EnvSettings {
        noise: NoisePreset::Blocks10cm.settings(),
        ..EnvSettings::default()
    };
    low.controller = jump_control::ControllerSettings::low_gains();
    let mut plant = EnvSettings {
        noise: NoisePreset::Blocks10cm.settings(),
        ramp_offsets: true,
        plant_limits: Some(LimitMode::VoltageAndPower),
        ..EnvSettings::default()
    };
    plant.plant_actuation.delay_s = 0.0025;
    plant.plant_actuation.strength = 0.9;
    let policy = sac::Policy::load(
        &Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/fixtures/blocks-10cm-low-650k.sacp"),
    )
    .unwrap();
    let runs: Vec<(&str, EnvSettings, Vec<u64>, Actions)> = vec![
        ("ideal-high-zero", ideal, vec![1], Actions::Zero),
        (
            "blocks-10cm-low-zero",
            low.clone(),
            vec![2, 3],
            Actions::Zero,
        ),
        (
            "blocks-10cm-plant-random",
            plant,
            vec![4],
            Actions::Random(7),
        ),
        (
            "blocks-10cm-low-policy",
            low,
            vec![5],
            Actions::Policy(Box::new(policy)),
        ),
    ];
    let mut out = Vec::new();
    for (name, settings, seeds, actions) in runs {
        let mut env = JumpEnv::new(settings, library.clone()).unwrap();
        env.set_record_trace(true);
        for seed in seeds {
            let (report, trace_hash, rows) = run(&mut env, seed, &actions);
            out.push(Case {
                name: name.into(),
                seed,
                report,
                trace_hash,
                rows,
            });
        }
    }
    out
}

#[test]
fn episodes_equal_the_recorded_ones_bit_for_bit() {
    let got = cases();
    if std::env::var_os("JUMPCTL_WRITE_FIXTURE").is_some() {
        let text = serde_json::to_string_pretty(&got).unwrap();
        atomic_file::write_atomic(&fixture_path(), text.as_bytes()).unwrap();
    }
    let want: Vec<Case> =
        serde_json::from_str(&std::fs::read_to_string(fixture_path()).unwrap()).unwrap();
    assert_eq!(got.len(), want.len());
    for (g, w) in got.iter().zip(&want) {
        assert_eq!(g, w, "case {} seed {}", w.name, w.seed);
    }
}

#[test]
fn recording_a_trace_does_not_change_the_episode() {
    let mut env = common::env(
        NoisePreset::Blocks10cm,
        jump_control::ControllerSettings::high_gains(),
    );
    let reports: Vec<String> = [false, true]
        .into_iter()
        .map(|on| {
            env.set_record_trace(on);
            env.reset_episode(11).unwrap();
            while !env.step_episode(&[0.3; ACTION_DIM]).unwrap().terminated {}
            serde_json::to_string(env.last_report().unwrap()).unwrap()
        })
        .collect();
    assert_eq!(reports[0], reports[1]);
}
