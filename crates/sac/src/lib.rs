//! Pure-Rust Soft Actor-Critic; defines the Env trait.
#![doc = "See the crate README for the overview."]

mod adam;
mod error;
mod learner;
mod mlp;
mod rng;
mod scalar;
pub mod squashed;

pub use adam::{Adam, AdamConfig, polyak};
pub use error::{Error, Result};
pub use learner::{Batch, Learner, UpdateConfig, UpdateStats};
pub use mlp::{Activation, Mlp, MlpCache};
pub use rng::Rng;
pub use scalar::Scalar;
