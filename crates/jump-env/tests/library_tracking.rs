//! Issue 4's tracking must-hold on the committed library: under ideal conditions (flat ground,
//! nominal masses, the paper's high joint gains, the controller's voltage-and-power limits),
//! the feed-forward tracking controller lands every one of the 13 jumps within 5 cm of its goal
//! and within 10 degrees of upright (`EpisodeReport::success`), after the landing hold. Ideal
//! episodes are deterministic, so one episode per jump decides it. `JUMP_LIBRARY_DIR=<dir>`
//! runs the same check on another library (e.g. one written by `generate_library`).
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::print_stdout)]

use a1_model::Robot;
use jump_env::{EnvSettings, FeedForward, NoisePreset};

#[test]
fn every_library_jump_lands_within_5_cm_and_upright_under_ideal_conditions() {
    let robot = Robot::a1();
    // `JUMP_LIBRARY_DIR` checks a candidate library instead of the committed one
    let dir = std::env::var_os("JUMP_LIBRARY_DIR").map_or_else(
        || std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/trajectories"),
        std::path::PathBuf::from,
    );
    let library = jump_env::load_library(&robot, &dir, jump_env::MAX_ACCEPTED_VIOLATION).unwrap();
    assert_eq!(library.len(), 13);
    let settings = EnvSettings {
        noise: NoisePreset::Ideal.settings(),
        ..EnvSettings::default()
    };
    let mut failures = Vec::new();
    for r in &library {
        let report = jump_env::evaluate(
            &a1_model::RobotFolder::a1(),
            &settings,
            std::slice::from_ref(r),
            &FeedForward,
            1,
            0,
            1,
            &|_| {},
        )
        .unwrap()
        .remove(0);
        println!(
            "{}: landing error {:.3} m, pitch {:.1} deg, roll {:.1} deg, reward {:.1}",
            r.name,
            report.landing_error_m,
            report.final_pitch_deg,
            report.final_roll_deg,
            report.reward
        );
        if !report.landed {
            failures.push(format!(
                "{} ({:.3} m, pitch {:.1} deg)",
                r.name, report.landing_error_m, report.final_pitch_deg
            ));
        }
    }
    assert!(failures.is_empty(), "not landed: {failures:?}");
}
