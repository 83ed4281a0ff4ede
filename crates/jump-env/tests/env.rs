//! The jump environment in MuJoCo with hold references: the controller holds the stand, feet
//! follow offset references, determinism, the vector env, and bad input.
#![allow(clippy::unwrap_used, clippy::expect_used)]

use a1_model::{Leg, Robot};
use jump_control::JointOffsetMap;
use jump_env::{
    ACTION_DIM, EnvSettings, Error, JumpEnv, JumpReference, NoisePreset, OBSERVATION_DIM,
    OrientationError, RewardTiming, VecJumpEnv,
};
use sac::Env;

fn hold_env(settings: EnvSettings, seconds: f64) -> JumpEnv {
    let robot = Robot::a1();
    JumpEnv::new(
        settings,
        vec![JumpReference::hold(&robot, robot.home_pose(), seconds)],
    )
    .unwrap()
}

fn run_episode(env: &mut JumpEnv, seed: u64, action: &[f64; ACTION_DIM]) -> (Vec<f64>, f64, usize) {
    let mut obs = env.reset(seed).unwrap();
    assert_eq!(obs.len(), OBSERVATION_DIM);
    let mut steps = 0;
    loop {
        let s = env.step(action).unwrap();
        steps += 1;
        obs = s.obs;
        if s.terminated {
            return (obs, s.reward, steps);
        }
        assert_eq!(s.reward, 0.0, "the reward is sparse");
    }
}

#[test]
fn the_controller_holds_the_standing_pose() {
    let mut env = hold_env(EnvSettings::default(), 1.0);
    let (_, reward, steps) = run_episode(&mut env, 0, &[0.0; ACTION_DIM]);
    let report = env.last_report().unwrap().clone();
    assert_eq!(steps, 50, "1 s of contact at 50 Hz");
    assert!(!report.unstable);
    // The reward is taken after the landing controller (Kp 100) has held the pose for 0.5 s:
    // the trunk sags about 1.5 cm under its weight below the kinematic standing height.
    assert!(report.landing_error_m < 0.02, "{report:?}");
    assert!(report.landed, "{report:?}");
    assert!(reward > 97.0, "{reward}");
    // Standing needs little: no motor near its voltage limit, far below the battery power.
    assert!(
        report.peak_voltage_v < 10.0 && report.peak_power_w < 300.0,
        "{report:?}"
    );
}

#[test]
fn the_feet_follow_an_offset_reference_with_the_damped_inverse_map() {
    // Offsets raise every desired foot position by 3 cm in the trunk frame: the trunk sinks.
    // The damped inverse moves the joint PD's target with the foot, so the foot follows.
    let mut settings = EnvSettings::default();
    settings.landing.settle_s = 0.0;
    settings.controller.joint_offset_map = JointOffsetMap::DampedInverse;
    let mut env = hold_env(settings, 1.0);
    let dz = 0.03;
    let mut action = [0.0; ACTION_DIM];
    for l in 0..4 {
        action[3 * l + 2] = dz / 0.05; // normalized: 1 = the 5 cm bound
    }
    env.reset(1).unwrap();
    for _ in 0..49 {
        assert!(!env.step(&action).unwrap().terminated);
    }
    let robot = Robot::a1();
    let state = env.robot_state().unwrap().clone();
    let home = robot.home_pose();
    let r_inv = state.base_quat.inverse();
    for leg in Leg::ALL {
        let desired = robot.foot_position(leg, &leg.of(&home)).z + dz;
        let actual = (r_inv * (state.foot_pos_world[leg.index()] - state.base_pos_world)).z;
        assert!(
            (actual - desired).abs() < 0.01,
            "{leg:?}: foot z {actual} vs desired {desired}"
        );
    }
    let sunk = robot.nominal_standing_height_m() - state.base_pos_world.z;
    assert!(
        (sunk - dz).abs() < 0.01,
        "trunk sank {sunk} m for a {dz} m offset"
    );
}

/// Mean trunk height over the last 0.2 s of a 1 s stand with every foot offset raised by
/// `dz` (m), and the policy steps taken.
fn stand_height_with_offset(map: JointOffsetMap, dz: f64) -> f64 {
    let mut settings = EnvSettings::default();
    settings.landing.settle_s = 0.0;
    settings.controller.joint_offset_map = map;
    let mut env = hold_env(settings, 1.0);
    let mut action = [0.0; ACTION_DIM];
    for l in 0..4 {
        action[3 * l + 2] = dz / 0.05;
    }
    env.reset(1).unwrap();
    let mut z = Vec::new();
    for k in 0..49 {
        assert!(!env.step(&action).unwrap().terminated);
        if k >= 39 {
            z.push(env.robot_state().unwrap().base_pos_world.z);
        }
    }
    z.iter().sum::<f64>() / z.len() as f64
}

#[test]
fn the_papers_transpose_map_gives_the_offsets_a_few_millimetres_of_authority() {
    // The paper's map (the default): the joint PD's target moves by J^T dp only, so the joint
    // PD (Kp 300, about 7500 N/m at the foot) mostly holds the foot against the Cartesian
    // offset's 500 N/m: a 3 cm offset moves the trunk by millimetres, not by 3 cm.
    let base = stand_height_with_offset(JointOffsetMap::Transpose, 0.0);
    let sunk = base - stand_height_with_offset(JointOffsetMap::Transpose, 0.03);
    assert!((0.0005..0.006).contains(&sunk), "trunk sank {sunk} m");
    let inverse = base - stand_height_with_offset(JointOffsetMap::DampedInverse, 0.03);
    assert!(inverse > 5.0 * sunk, "{inverse} vs {sunk}");
    assert_eq!(
        EnvSettings::default().controller.joint_offset_map,
        JointOffsetMap::Transpose
    );
}

#[test]
fn the_same_seed_gives_the_same_episode_bit_for_bit() {
    let settings = EnvSettings {
        noise: NoisePreset::Blocks10cm.settings(),
        ..EnvSettings::default()
    };
    let mut env = hold_env(settings, 0.4);
    let action = [0.3; ACTION_DIM];
    let a = run_episode(&mut env, 42, &action);
    let ra = env.last_report().unwrap().clone();
    let b = run_episode(&mut env, 42, &action);
    let rb = env.last_report().unwrap().clone();
    assert!(
        a.0.iter()
            .zip(&b.0)
            .all(|(x, y)| x.to_bits() == y.to_bits())
    );
    assert_eq!(a.1.to_bits(), b.1.to_bits());
    assert_eq!(ra, rb);
    // Another seed draws other blocks.
    run_episode(&mut env, 43, &action);
    assert_ne!(env.last_report().unwrap().noise, ra.noise);
}

#[test]
fn the_vector_env_equals_sequential_stepping() {
    let settings = EnvSettings {
        noise: NoisePreset::Blocks5cm.settings(),
        ..EnvSettings::default()
    };
    let seeds = [5_u64, 6, 7];
    let action = vec![-0.2; ACTION_DIM];
    let mut sequential = Vec::new();
    for &s in &seeds {
        let mut env = hold_env(settings.clone(), 0.2);
        env.reset(s).unwrap();
        sequential.push(env.step(&action).unwrap());
    }
    let envs = seeds
        .iter()
        .map(|_| hold_env(settings.clone(), 0.2))
        .collect();
    let mut v = VecJumpEnv::new(envs, 2).unwrap();
    v.reset(&seeds).unwrap();
    let batch = v.step(&vec![action.clone(); 3]).unwrap();
    assert_eq!(batch, sequential);
}

#[test]
fn bad_input_gives_clear_errors() {
    let mut env = hold_env(EnvSettings::default(), 0.2);
    assert!(matches!(
        env.step(&[0.0; ACTION_DIM]),
        Err(Error::NoEpisode)
    ));
    env.reset(0).unwrap();
    assert!(matches!(
        env.step(&[0.0; 3]),
        Err(Error::InvalidAction { .. })
    ));
    let mut a = [0.0; ACTION_DIM];
    a[5] = f64::NAN;
    let err = env.step(&a).unwrap_err().to_string();
    assert!(err.contains("component 5"), "{err}");
    assert!(JumpEnv::new(EnvSettings::default(), vec![]).is_err());
    let mut bad = EnvSettings::default();
    bad.noise.max_block_height_m = -1.0;
    let robot = Robot::a1();
    let err = JumpEnv::new(
        bad,
        vec![JumpReference::hold(&robot, robot.home_pose(), 0.1)],
    )
    .unwrap_err();
    assert!(
        matches!(
            err,
            Error::InvalidSetting {
                field: "noise.max_block_height_m",
                ..
            }
        ),
        "{err}"
    );
}

#[test]
fn evaluation_is_the_same_on_one_and_two_threads() {
    let settings = EnvSettings {
        noise: NoisePreset::Blocks5cm.settings(),
        ..EnvSettings::default()
    };
    let robot = Robot::a1();
    let refs = vec![JumpReference::hold(&robot, robot.home_pose(), 0.2)];
    let on_threads = |threads| {
        jump_env::evaluate(
            &a1_model::RobotFolder::a1(),
            &settings,
            &refs,
            &jump_env::FeedForward,
            4,
            10,
            threads,
            &|_| {},
        )
        .unwrap()
    };
    let (one, two) = (on_threads(1), on_threads(2));
    assert_eq!(one, two);
    assert_eq!(
        one.iter().map(|r| r.seed).collect::<Vec<_>>(),
        vec![10, 11, 12, 13]
    );
    let summary = jump_env::EvalSummary::of(&one);
    assert_eq!(summary.episodes, 4);
    assert_eq!(summary.unstable, 0);
}

#[test]
fn the_committed_library_loads_and_unsolved_files_are_named() {
    let robot = Robot::a1();
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/trajectories");
    let (refs, skipped) = jump_env::load_library_skipping(&robot, &dir, 1e-5).unwrap();
    assert_eq!(refs.len() + skipped.len(), 13, "{skipped:?}");
    for r in &refs {
        // 1.2 s at 1 ms; the highest jump has a 0.1 s longer push (jump_trajopt::library_settings)
        let (len, flight) = if r.name == "jump_x0.70_z0.40" {
            (1301, 800..1000)
        } else {
            (1201, 700..900)
        };
        assert_eq!(r.samples.len(), len, "{}", r.name);
        assert!(flight.contains(&r.flight_start_index), "{}", r.name);
    }
    // The strict loader fails on the first unsolved file, naming it.
    if let Some(first) = skipped.first() {
        let err = jump_env::load_library(&robot, &dir, 1e-5)
            .unwrap_err()
            .to_string();
        assert!(
            first.contains(err.split('\'').nth(1).unwrap_or("?")),
            "{err} vs {first}"
        );
    }
    let empty = tempfile_dir();
    assert!(jump_env::load_library(&robot, &empty, 1e-5).is_err());
}

fn tempfile_dir() -> std::path::PathBuf {
    let d = std::env::temp_dir().join(format!("jump-env-empty-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

#[test]
fn a_trace_records_every_tick_with_its_phase_and_limits() {
    let settings = EnvSettings {
        plant_limits: Some(motor_limits::LimitMode::VoltageAndPower),
        ..EnvSettings::default()
    };
    let file = std::path::Path::new("../../assets/trajectories/jump_x0.60_z0.00.json");
    let refs = jump_env::load_library(&Robot::a1(), file, 1e-5).unwrap();
    // The pre-settle is not traced.
    let ticks = jump_env::episode_ticks(&settings, &refs[0])
        - (settings.pre_settle_s * 1000.0).round() as usize;
    let mut env = JumpEnv::new(settings, refs).unwrap();
    env.set_record_trace(true);
    let report = jump_env::run_episode(&mut env, &jump_env::FeedForward, 4).unwrap();
    let trace = env.last_trace().unwrap();
    assert_eq!(trace.rows.len(), ticks);
    assert_eq!(trace.meta.report.as_ref(), Some(&report));
    let phases: Vec<_> = trace.rows.iter().map(|r| r.phase).collect();
    let first_flight = phases
        .iter()
        .position(|p| *p == jump_env::TracePhase::Flight)
        .unwrap();
    let first_landing = phases
        .iter()
        .position(|p| *p == jump_env::TracePhase::Landing)
        .unwrap();
    assert!((trace.meta.flight_start_s - trace.rows[first_flight].t_s + 1e-3).abs() < 1e-9);
    assert!((trace.meta.landing_start_s - trace.rows[first_landing].t_s + 1e-3).abs() < 1e-9);
    assert!(
        phases[..first_flight]
            .iter()
            .all(|p| *p == jump_env::TracePhase::Contact)
    );
    // The plant obeys the limits: applied torques never demand more than the battery voltage,
    // and the report's peaks are the commanded demand, which the trace reproduces.
    let motors = motor_limits::MotorModel::new(motor_limits::MotorParams::a1()).unwrap();
    let mut peak_v: f64 = 0.0;
    for (k, r) in trace.rows.iter().enumerate() {
        let qdot = if k == 0 {
            [0.0; 12]
        } else {
            trace.rows[k - 1].qdot_rad_s
        };
        for (j, (&tau, &w)) in r.tau_applied_nm.iter().zip(&qdot).enumerate() {
            let v = motors.voltage_v(tau, w);
            assert!(v.abs() <= 21.5 + 1e-6, "tick {k} joint {j}: {v} V");
        }
        peak_v = peak_v.max(r.voltage_v.iter().fold(0.0_f64, |m, v| m.max(v.abs())));
    }
    assert!((peak_v - report.peak_voltage_v).abs() < 1e-9);
    // Files: header + one line per tick, and a sidecar that parses back.
    let dir = std::env::temp_dir().join(format!("jump-env-trace-{}", std::process::id()));
    let csv = trace.write(&dir, 0).unwrap();
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(header.len(), jump_env::trace_csv_header().len());
    assert_eq!(lines.clone().count(), ticks);
    assert!(lines.all(|l| l.split(',').count() == header.len()));
    let meta: jump_env::TraceMeta =
        serde_json::from_str(&std::fs::read_to_string(dir.join("episode_0.json")).unwrap())
            .unwrap();
    assert_eq!(meta.limits.battery_voltage_v, 21.5);
    assert_eq!(meta.reference, trace.meta.reference);
}

/// The landing hold's explicit joint damping is stable at the 1 kHz control rate: no joint speed
/// zigzags tick by tick (each step more than 1 rad/s, the sign alternating) through the hold.
/// With a landing PD of 200 / 10 the rear calves did so on 447 of the 501 ticks after this jump.
#[test]
fn the_landing_hold_does_not_oscillate_at_the_control_rate() {
    let file = std::path::Path::new("../../assets/trajectories/jump_x0.50_z0.00.json");
    let count = |landing: jump_env::LandingSettings| {
        let settings = EnvSettings {
            landing,
            ..EnvSettings::default()
        };
        let refs = jump_env::load_library(&Robot::a1(), file, 1e-5).unwrap();
        let mut env = JumpEnv::new(settings, refs).unwrap();
        env.set_record_trace(true);
        jump_env::run_episode(&mut env, &jump_env::FeedForward, 0).unwrap();
        let trace = env.last_trace().unwrap();
        let hold: Vec<_> = trace
            .rows
            .iter()
            .filter(|r| r.phase == jump_env::TracePhase::Landing)
            .collect();
        assert!(hold.len() > 400, "{} landing ticks", hold.len());
        let mut zigzags = 0;
        for w in hold.windows(3) {
            for j in 0..12 {
                let a = w[1].qdot_rad_s[j] - w[0].qdot_rad_s[j];
                let b = w[2].qdot_rad_s[j] - w[1].qdot_rad_s[j];
                if a * b < 0.0 && a.abs() > 1.0 && b.abs() > 1.0 {
                    zigzags += 1;
                }
            }
        }
        zigzags
    };
    let default = count(jump_env::LandingSettings::default());
    assert!(
        default <= 10,
        "{default} zigzags with the default landing gains"
    );
    // The check can fail: the old gains oscillate.
    let old = count(jump_env::LandingSettings {
        kp_nm_per_rad: 200.0,
        kd_nm_s_per_rad: 10.0,
        ..jump_env::LandingSettings::default()
    });
    assert!(old > 200, "{old} zigzags with 200 / 10");
}

#[test]
fn plant_actuation_delays_and_scales_the_applied_torque() {
    let robot = Robot::a1();
    let refs = vec![JumpReference::hold(&robot, robot.home_pose(), 0.1)];
    let traced = |actuation: jump_env::PlantActuation| {
        let settings = EnvSettings {
            plant_actuation: actuation,
            ..EnvSettings::default()
        };
        let mut env = JumpEnv::new(settings, refs.clone()).unwrap();
        env.set_record_trace(true);
        jump_env::run_episode(&mut env, &jump_env::FeedForward, 0).unwrap();
        env.last_trace().unwrap().rows.clone()
    };
    let weak = traced(jump_env::PlantActuation {
        strength: 0.5,
        ..Default::default()
    });
    for r in &weak {
        for j in 0..12 {
            assert_eq!(r.tau_applied_nm[j], 0.5 * r.tau_commanded_nm[j]);
        }
    }
    // 2.5 ms: halfway between the commands of 2 and 3 ticks ago.
    let late = traced(jump_env::PlantActuation {
        delay_s: 0.0025,
        ..Default::default()
    });
    for k in 3..late.len() {
        for j in 0..12 {
            let want =
                0.5 * late[k - 2].tau_commanded_nm[j] + 0.5 * late[k - 3].tau_commanded_nm[j];
            assert!(
                (late[k].tau_applied_nm[j] - want).abs() < 1e-12,
                "tick {k} joint {j}"
            );
        }
    }
    let bad = EnvSettings {
        plant_actuation: jump_env::PlantActuation {
            delay_s: -1.0,
            ..Default::default()
        },
        ..EnvSettings::default()
    };
    let err = JumpEnv::new(bad, refs.clone()).unwrap_err().to_string();
    assert!(err.contains("plant_actuation.delay_s"), "{err}");
}

#[test]
fn ramped_offsets_go_linearly_from_the_last_step_and_held_ones_jump() {
    let offsets_of = |ramp: bool| {
        let settings = EnvSettings {
            ramp_offsets: ramp,
            ..EnvSettings::default()
        };
        let bound = settings.controller.max_offset_m;
        let n = settings.physics_steps_per_action;
        let mut env = hold_env(settings, 1.0);
        env.set_record_trace(true);
        env.reset(3).unwrap();
        env.step(&[1.0; ACTION_DIM]).unwrap();
        env.step(&[0.0; ACTION_DIM]).unwrap();
        loop {
            if env.step(&[0.0; ACTION_DIM]).unwrap().terminated {
                break;
            }
        }
        let trace = env.last_trace().unwrap();
        // FR z of the first two policy steps, in units of the bound.
        let fr_z: Vec<f64> = trace.rows[..2 * n]
            .iter()
            .map(|r| r.offsets_m[2] / bound)
            .collect();
        (fr_z, n)
    };
    let (ramped, n) = offsets_of(true);
    for j in 0..n {
        let up = (j + 1) as f64 / n as f64;
        assert!((ramped[j] - up).abs() < 1e-12, "tick {j}: {}", ramped[j]);
        assert!((ramped[n + j] - (1.0 - up)).abs() < 1e-12, "tick {}", n + j);
    }
    let (held, _) = offsets_of(false);
    assert!(held[..n].iter().all(|&o| o == 1.0), "{held:?}");
    assert!(held[n..].iter().all(|&o| o == 0.0), "{held:?}");
}

/// The library's (0.6, 0.2) jump.
fn library_jump(name: &str) -> JumpReference {
    let robot = Robot::a1();
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/trajectories");
    jump_env::load_library(&robot, &dir, jump_env::MAX_ACCEPTED_VIOLATION)
        .unwrap()
        .into_iter()
        .find(|r| r.name.contains(name))
        .unwrap()
}

#[test]
fn paired_blocks_start_the_robot_pitched_on_all_four_feet() {
    let settings = EnvSettings {
        noise: NoisePreset::Blocks10cm.settings(),
        ..EnvSettings::default()
    };
    let mut env = JumpEnv::new(settings, vec![library_jump("x0.60_z0.20")]).unwrap();
    for seed in 0..6 {
        env.reset(seed).unwrap();
        let scene = env.scene_settings().unwrap().clone();
        let state = env.robot_state().unwrap().clone();
        // One block per foot pair (front, rear), each spanning both feet of its pair.
        assert!(scene.blocks.len() <= 2, "seed {seed}: {:?}", scene.blocks);
        assert!(
            state.foot_contact.iter().all(|&c| c),
            "seed {seed}: contacts {:?}",
            state.foot_contact
        );
        let (roll, pitch, _) = state.base_quat.euler_angles();
        assert!(roll.abs() < 0.01, "seed {seed}: roll {roll}");
        // Pitched by the height difference over the 0.37 m between the foot pairs (nose up is
        // negative pitch).
        let heights = |front: bool| {
            scene
                .blocks
                .iter()
                .filter(|b| (b.center_xy_m[0] > 0.0) == front)
                .map(|b| b.height_m)
                .sum::<f64>()
        };
        let expected = -((heights(true) - heights(false)) / 0.37).atan();
        assert!(
            (pitch - expected).abs() < 0.04,
            "seed {seed}: pitch {pitch} vs {expected}"
        );
    }
}

#[test]
fn the_reward_is_taken_at_the_end_of_the_trajectory_with_a_bounded_orientation_error() {
    let jump = library_jump("x0.60_z0.20");
    let run = |timing: RewardTiming, orientation: OrientationError, noise: NoisePreset| {
        let settings = EnvSettings {
            noise: noise.settings(),
            reward_timing: timing,
            orientation_error: orientation,
            ..EnvSettings::default()
        };
        let mut env = JumpEnv::new(settings, vec![jump.clone()]).unwrap();
        (0..8)
            .map(|seed| {
                let (_, reward, steps) = run_episode(&mut env, seed, &[0.0; ACTION_DIM]);
                assert_eq!(steps, 40, "0.8 s of contact at 50 Hz");
                (reward, env.last_report().unwrap().clone())
            })
            .collect::<Vec<_>>()
    };
    let paper = run(
        RewardTiming::TrajectoryEnd,
        OrientationError::Geodesic,
        NoisePreset::Blocks10cm,
    );
    for (reward, r) in &paper {
        let (p, o) = (
            r.end_position_error_m.unwrap(),
            r.end_orientation_error_rad.unwrap(),
        );
        assert_eq!(*reward, 100.0 * (1.0 - p - o), "{r:?}");
        assert!((0.0..=std::f64::consts::PI).contains(&o), "{r:?}");
        // The landing metrics come from after the hold, not from the reward's instant.
        assert_ne!(r.post_hold_score, *reward);
        assert_eq!(
            r.landed,
            r.landing_error_m <= 0.05
                && r.final_roll_deg.abs().max(r.final_pitch_deg.abs()) <= 10.0
        );
    }
    // The same episodes scored after the hold give the post-hold score as the reward.
    let held = run(
        RewardTiming::AfterLandingHold,
        OrientationError::Geodesic,
        NoisePreset::Blocks10cm,
    );
    for ((_, a), (reward, b)) in paper.iter().zip(&held) {
        assert_eq!(a.post_hold_score, *reward);
        assert_eq!(a.landing_error_m, b.landing_error_m);
    }
    // Under ideal conditions the geodesic angle and the Euler norm agree closely.
    let ideal_geo = run(
        RewardTiming::TrajectoryEnd,
        OrientationError::Geodesic,
        NoisePreset::Ideal,
    );
    let ideal_euler = run(
        RewardTiming::TrajectoryEnd,
        OrientationError::EulerNorm,
        NoisePreset::Ideal,
    );
    assert!(ideal_geo[0].0 > 85.0, "{:?}", ideal_geo[0]);
    assert!((ideal_geo[0].0 - ideal_euler[0].0).abs() < 0.5);
}

#[test]
fn tilted_starts_are_redrawn_and_counted() {
    // With a 0.05 rad limit most 0-10 cm block pairs (up to 0.26 rad) are redrawn.
    let settings = EnvSettings {
        noise: NoisePreset::Blocks10cm.settings(),
        max_start_tilt_rad: 0.05,
        ..EnvSettings::default()
    };
    let mut env = hold_env(settings, 0.1);
    let mut redraws = 0;
    for seed in 0..10 {
        env.reset(seed).unwrap();
        let q = env.robot_state().unwrap().base_quat;
        let tilt = (q * nalgebra::Vector3::z()).z.acos();
        assert!(tilt <= 0.05, "seed {seed}: tilt {tilt}");
        for _ in 0..10 {
            if env.step(&[0.0; ACTION_DIM]).unwrap().terminated {
                break;
            }
        }
        let r = env.last_report().unwrap();
        let [f, _, b, _] = r.noise.block_heights_m;
        assert!((f - b).abs() < 0.02, "seed {seed}: kept {:?}", r.noise);
        redraws += r.start_redraws;
    }
    assert!(redraws >= 10, "{redraws}");
}

/// A robot folder's motor, high gains and landing gains become the env's defaults; the A1's are
/// exactly [`EnvSettings::default`].
#[test]
fn a_robot_folder_sets_the_motor_and_the_tracking_and_landing_gains() {
    assert_eq!(
        EnvSettings::for_robot(&a1_model::RobotFolder::a1()),
        EnvSettings::default()
    );
    let go1 = a1_model::RobotFolder::load(concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/go1"))
        .unwrap();
    let s = EnvSettings::for_robot(&go1);
    let d = go1.description();
    assert_eq!(s.controller.motor, d.motor);
    assert_eq!(s.controller.motor.torque_limit_nm, 23.7);
    assert_eq!(s.controller.joint, d.gains.high);
    assert_eq!(
        (s.landing.kp_nm_per_rad, s.landing.kd_nm_s_per_rad),
        (80.0, 6.0)
    );
    assert_eq!(s.landing.settle_s, EnvSettings::default().landing.settle_s);
}
