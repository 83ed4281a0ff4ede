//! Pure-Rust Soft Actor-Critic; defines the Env trait.
//!
//! Work in progress: see the crate README and the issue tracker for what is implemented.
