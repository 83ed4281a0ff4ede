//! [`RobotState`]: what a robot's sensors report at one instant, in this crate's joint and leg
//! order. A simulator fills it (sim-mujoco) and so would a hardware driver; the controller, the
//! observation and the jump runner read it. [`PlanarPose`]: the trunk's pose in the sagittal
//! plane (a jump's start and goal).

use nalgebra::{UnitQuaternion, Vector3};
use serde::{Deserialize, Serialize};

use crate::joint::{NUM_JOINTS, NUM_LEGS};

/// The robot's state as the controller and the MDP see it. All arrays are in this crate's joint
/// and leg order. Frames: "world" is the inertial frame, z up (MuJoCo's world in simulation);
/// "body" is the trunk frame.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RobotState {
    /// Time of the measurement (s): the simulation time, or the driver's monotonic clock.
    pub time_s: f64,
    /// Trunk-frame origin in the world (m).
    pub base_pos_world: Vector3<f64>,
    /// Trunk orientation, world from body.
    pub base_quat: UnitQuaternion<f64>,
    /// Linear velocity of the trunk origin in the world frame (m/s).
    pub base_lin_vel_world: Vector3<f64>,
    /// Angular velocity of the trunk in the body frame (rad/s).
    pub base_ang_vel_body: Vector3<f64>,
    /// Joint positions (rad).
    pub q: [f64; NUM_JOINTS],
    /// Joint velocities (rad/s).
    pub qdot: [f64; NUM_JOINTS],
    /// Foot-sphere centres in the world (m).
    pub foot_pos_world: [Vector3<f64>; NUM_LEGS],
    /// Foot-sphere centre velocities in the world (m/s).
    pub foot_vel_world: [Vector3<f64>; NUM_LEGS],
    /// Whether each foot touches the floor, a block or the platform now.
    pub foot_contact: [bool; NUM_LEGS],
    /// Force exerted on each foot by the ground during the last step, world frame (N).
    pub foot_force_world: [Vector3<f64>; NUM_LEGS],
}

/// A sagittal body pose: trunk-frame origin (x, z) in the world and pitch about +y.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct PlanarPose {
    /// Forward position (m).
    pub x_m: f64,
    /// Height (m).
    pub z_m: f64,
    /// Pitch about +y (rad; positive = nose down).
    pub pitch_rad: f64,
}
