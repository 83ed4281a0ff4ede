//! The jump MDP on MuJoCo: episodes, noise, observation, reward.
//!
//! Work in progress: see the crate README and the issue tracker for what is implemented.
