//! Three-phase direct-collocation jump trajectory optimizer (faer + clarabel SQP).
//!
//! Work in progress: see the crate README and the issue tracker for what is implemented.
