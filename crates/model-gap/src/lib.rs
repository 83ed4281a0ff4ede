//! Sim-vs-measured model-gap workflow: find, name and fit the missing physical effect.
//!
//! Work in progress: see the crate README and the issue tracker for what is implemented.
