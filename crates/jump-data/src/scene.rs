//! The scene records of an episode: [`Block`]s under the feet and the landing [`Platform`], as
//! the simulator builds them (sim-mujoco's `SceneSettings`) and a trace's sidecar records them.

use a1_model::{Leg, NUM_JOINTS, PlanarPose, Robot};
use nalgebra::UnitQuaternion;
use serde::{Deserialize, Serialize};

/// A box standing on the floor, e.g. under one foot. Its top is at `height_m`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Block {
    /// Centre of the block in the world x-y plane (m).
    pub center_xy_m: [f64; 2],
    /// Half extents in x and y (m).
    #[serde(default = "Block::default_half_size")]
    pub half_size_xy_m: [f64; 2],
    /// Height of the top face above the floor (m); must be > 0.
    pub height_m: f64,
}

impl Block {
    fn default_half_size() -> [f64; 2] {
        [0.05, 0.05]
    }

    /// A 0.1 m x 0.1 m block of the given height centred at `center_xy_m`.
    pub fn new(center_xy_m: [f64; 2], height_m: f64) -> Self {
        Self {
            center_xy_m,
            half_size_xy_m: Self::default_half_size(),
            height_m,
        }
    }
}

/// A landing platform: a box whose top is at `height_m`, starting at `near_edge_x_m` in x.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Platform {
    /// x of the edge facing the robot (m).
    pub near_edge_x_m: f64,
    /// Height of the top face (m); must be > 0.
    pub height_m: f64,
    /// Extent in x (m).
    #[serde(default = "Platform::default_extent")]
    pub length_m: f64,
    /// Extent in y, centred on y = 0 (m).
    #[serde(default = "Platform::default_extent")]
    pub width_m: f64,
}

impl Platform {
    fn default_extent() -> f64 {
        1.0
    }

    /// The landing platform of a jump onto a raised goal: its top at `height_m`, its near edge
    /// 5 cm behind the rear feet of the landing pose (the trunk at `goal`, the joints at
    /// `landing_q_rad`), 1 m x 1 m.
    pub fn behind_landing(
        robot: &Robot,
        goal: &PlanarPose,
        landing_q_rad: &[f64; NUM_JOINTS],
        height_m: f64,
    ) -> Self {
        let rot = UnitQuaternion::from_euler_angles(0.0, goal.pitch_rad, 0.0);
        let rear = Leg::ALL
            .iter()
            .map(|leg| (rot * robot.foot_position(*leg, &leg.of(landing_q_rad))).x)
            .fold(f64::INFINITY, f64::min);
        Self::new(goal.x_m + rear - 0.05, height_m)
    }

    /// A 1 m x 1 m platform.
    pub fn new(near_edge_x_m: f64, height_m: f64) -> Self {
        Self {
            near_edge_x_m,
            height_m,
            length_m: Self::default_extent(),
            width_m: Self::default_extent(),
        }
    }
}
