//! The jump MDP on MuJoCo (paper Sections III-B and IV): episodes that track a jump reference
//! with the tracking controller of `jump-control`, learned foot offsets at 50 Hz in the contact
//! phases, per-episode noise (blocks under the feet, trunk mass and inertia), the motor-limit
//! mode of the controller and optionally of the plant, and the sparse terminal reward.
//!
//! Layer: composes a1-model, motor-limits, jump-control, sim-mujoco and sac (it implements
//! [`sac::Env`]).
//!
//! Status: episodes, noise, observation, reward, per-episode reports, per-tick traces
//! ([`EpisodeTrace`], format in `docs/trace-format.md`), the vector env, loading the optimizer's
//! jump library and the evaluation loop are built and tested. Known problem: the feed-forward
//! baseline lands the flat jumps of the committed library but not the platform jumps (see the
//! README's baseline table).

mod env;
mod error;
mod eval;
mod noise;
mod observation;
mod reference;
mod settings;
mod trace;
mod vec_env;

pub use env::{ACTION_DIM, EpisodeReport, JumpEnv, episode_ticks, platform_for};
pub use error::{Error, Result};
pub use eval::{ActionSource, EvalSummary, FeedForward, MeanStd, evaluate, run_episode};
pub use noise::{BlockLayout, NoisePreset, NoiseSample, NoiseSettings};
pub use observation::{Field, HISTORY_LEN, OBSERVATION_DIM, STATE_DIM, STATE_FIELDS, field_offset};
pub use reference::{
    JumpReference, MAX_ACCEPTED_VIOLATION, PlanarPose, from_trajectory, load_library,
    load_library_skipping,
};
pub use settings::{
    EnvSettings, LandingSettings, OrientationError, PlantActuation, RewardTiming, SuccessCriteria,
};
pub use trace::{
    EpisodeTrace, TRACE_SCHEMA_VERSION, TraceLimits, TraceMeta, TracePhase, TraceRow,
    trace_csv_header,
};
pub use vec_env::VecJumpEnv;
