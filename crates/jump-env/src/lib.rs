#![doc = include_str!("../README.md")]

mod env;
mod error;
mod eval;
mod noise;
mod overlay;
mod plant;
mod reference;
mod settings;
mod vec_env;

pub use env::{JumpEnv, RunnerStart, env_id, episode_ticks, platform_for};
pub use error::{Error, Result};
pub use eval::{ActionSource, FeedForward, evaluate, run_episode};
// The records an episode and an evaluation produce are jump-data's (read without the simulator).
pub use jump_data::{
    EpisodeReport, EpisodeTrace, EvalSummary, MeanStd, NoiseSample, TRACE_SCHEMA_VERSION,
    TraceLimits, TraceMeta, TracePhase, TraceRow, trace_csv_header,
};
pub use jump_runner::{
    ACTION_DIM, Field, HISTORY_LEN, OBSERVATION_DIM, STATE_DIM, STATE_FIELDS, field_offset,
};
pub use noise::{BlockLayout, NoisePreset, NoiseSettings};
pub use overlay::{EnvOverlay, EnvOverlayOptions};
pub use plant::SimPlant;
pub use reference::{
    JumpReference, MAX_ACCEPTED_VIOLATION, PlanarPose, from_trajectory, load_library,
    load_library_skipping,
};
pub use settings::{
    EnvSettings, LandingSettings, OrientationError, PlantActuation, RewardTiming, SuccessCriteria,
};
pub use vec_env::VecJumpEnv;
