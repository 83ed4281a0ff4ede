#![doc = include_str!("../README.md")]

mod adam;
mod agent;
mod buffer;
pub mod checkpoint;
mod env;
mod error;
mod learner;
mod mlp;
mod normalizer;
pub mod onnx;
mod pendulum;
mod policy;
mod replay;
mod rng;
mod scalar;
mod settings;
pub mod squashed;
mod trainer;

pub use adam::{Adam, AdamConfig, polyak};
pub use agent::Agent;
pub use buffer::Buffer;
pub use env::{Env, Step};
pub use error::{Error, Result};
pub use learner::{Batch, Learner, UpdateConfig, UpdateStats};
pub use mlp::{Activation, Mlp, MlpCache};
pub use normalizer::ObsNormalizer;
pub use onnx::OnnxModelInfo;
pub use pendulum::{PENDULUM_MAX_STEPS, Pendulum};
pub use policy::{Policy, PolicyScratch};
pub use replay::{ObsScale, ReplayBuffer};
pub use rng::Rng;
pub use scalar::Scalar;
pub use settings::{
    HEAD_INIT_SCALE, MAX_BATCH_SIZE, MAX_BUFFER_SIZE, MAX_ENVS, MAX_EVAL_EPISODES,
    MAX_GRADIENT_STEPS, MAX_HIDDEN_LAYERS, MAX_HIDDEN_WIDTH, MAX_MEAN_RETURN_WINDOW, MAX_THREADS,
    SacSettings, TrainSettings,
};
pub use trainer::{
    CHECKPOINT_FILE, EpisodeRecord, EvalRecord, Observer, POLICY_FILE, Progress, TrainSummary,
    Trainer, episode_seed, eval_seed,
};
