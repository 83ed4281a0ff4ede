//! Safe MuJoCo adapter for the A1 jump scene (the only crate with unsafe code).
//!
//! Work in progress: see the crate README and the issue tracker for what is implemented.
