//! Unitree A1 (or any same-topology quadruped) from URDF: typed joints, leg kinematics, planar jump model.
//!
//! Work in progress: see the crate README and the issue tracker for what is implemented.
