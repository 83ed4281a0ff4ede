//! Motor-dynamics (voltage) and battery-power torque limits (paper Algorithm 1).
//!
//! Work in progress: see the crate README and the issue tracker for what is implemented.
