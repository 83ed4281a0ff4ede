//! Set-up shared by the simulator tests and the `tick_latency` bench: the committed jump
//! library and an env over it.
#![allow(dead_code, clippy::unwrap_used)]

use std::path::{Path, PathBuf};

use jump_control::ControllerSettings;
use jump_env::{EnvSettings, JumpEnv, JumpReference, NoisePreset};

/// The repository's root.
pub(crate) fn root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

/// The committed 13-jump library.
pub(crate) fn library() -> Vec<JumpReference> {
    jump_env::load_library(
        &a1_model::Robot::a1(),
        &root().join("assets/trajectories"),
        jump_env::MAX_ACCEPTED_VIOLATION,
    )
    .unwrap()
}

/// The paper's env settings with `noise` and the joint gains `gains`.
pub(crate) fn settings(noise: NoisePreset, gains: ControllerSettings) -> EnvSettings {
    EnvSettings {
        noise: noise.settings(),
        controller: gains,
        ..EnvSettings::default()
    }
}

/// An env over the library.
pub(crate) fn env(noise: NoisePreset, gains: ControllerSettings) -> JumpEnv {
    JumpEnv::new(settings(noise, gains), library()).unwrap()
}
