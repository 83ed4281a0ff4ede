//! The jump MDP on MuJoCo (paper Sections III-B and IV): episodes that track a jump reference
//! with the tracking controller of `jump-control`, learned foot offsets at 50 Hz in the contact
//! phases, per-episode noise (blocks under the feet, trunk mass and inertia), the motor-limit
//! mode of the controller and optionally of the plant, and the sparse terminal reward.
//!
//! Layer: composes a1-model, motor-limits, jump-control, sim-mujoco and sac (it implements
//! [`sac::Env`]).
//!
//! Status: the episode machinery, noise, observation, reward, per-episode report and the vector
//! env are built and tested with hold references; loading the optimizer's jump library (the
//! `jump-trajopt` file format) and the feed-forward baseline evaluation (`jumpctl eval`) are not
//! built yet.

mod env;
mod error;
mod eval;
mod noise;
mod observation;
mod reference;
mod settings;
mod vec_env;

pub use env::{ACTION_DIM, EpisodeReport, JumpEnv, platform_for};
pub use error::{Error, Result};
pub use eval::{ActionSource, EvalSummary, FeedForward, MeanStd, evaluate, run_episode};
pub use noise::{NoisePreset, NoiseSample, NoiseSettings};
pub use observation::{Field, HISTORY_LEN, OBSERVATION_DIM, STATE_DIM, STATE_FIELDS, field_offset};
pub use reference::{
    JumpReference, MAX_ACCEPTED_VIOLATION, PlanarPose, from_trajectory, load_library,
    load_library_skipping,
};
pub use settings::{EnvSettings, LandingSettings, SuccessCriteria};
pub use vec_env::VecJumpEnv;
