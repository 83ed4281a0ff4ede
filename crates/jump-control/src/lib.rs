//! Jump tracking controller: joint PD + Cartesian PD + learned foot offsets, through motor limits.
//!
//! Work in progress: see the crate README and the issue tracker for what is implemented.
