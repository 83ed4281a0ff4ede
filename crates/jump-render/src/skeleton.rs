//! The robot's link points in the world for one [`Frame`], from a1-model's leg geometry.
//!
//! a1-model gives the foot position but not the joint positions along the leg, so the chain
//! is walked here with [`a1_model::LegGeometry`] and the same rotations as a1-model's forward
//! kinematics (hip about +x, thigh and calf about +y); the foot is taken from
//! [`a1_model::Robot::foot_position`] itself.

use a1_model::{Leg, NUM_LEGS, Robot};
use nalgebra::{Rotation3, Vector3};

use crate::error::Result;
use crate::frame::Frame;

/// The joint positions of one leg in the world, m.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LegPoints {
    /// Hip (abduction) joint.
    pub hip_m: Vector3<f64>,
    /// Thigh joint (the "hip" of the side view: where the thigh starts).
    pub thigh_m: Vector3<f64>,
    /// Calf joint (the knee).
    pub knee_m: Vector3<f64>,
    /// Foot-sphere centre.
    pub foot_m: Vector3<f64>,
}

/// Everything the side view draws of the robot, in world coordinates.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Skeleton {
    /// Trunk-frame origin, m.
    pub base_m: Vector3<f64>,
    /// The 8 corners of the trunk box (centred on the trunk-frame origin), m.
    pub trunk_corners_m: [Vector3<f64>; 8],
    /// The legs in [`Leg::ALL`] order (FR, FL, RR, RL).
    pub legs: [LegPoints; NUM_LEGS],
    /// Foot-sphere radius, m.
    pub foot_radius_m: f64,
}

impl Skeleton {
    /// The link points of `robot` in pose `frame` with a trunk box of `trunk_box_m` (x, y, z).
    ///
    /// # Errors
    ///
    /// As [`Frame::checked`] (with index 0).
    pub fn new(robot: &Robot, frame: &Frame, trunk_box_m: [f64; 3]) -> Result<Skeleton> {
        Self::new_indexed(robot, frame, trunk_box_m, 0)
    }

    pub(crate) fn new_indexed(
        robot: &Robot,
        frame: &Frame,
        trunk_box_m: [f64; 3],
        index: usize,
    ) -> Result<Skeleton> {
        let (base, rot) = frame.checked(index)?;
        let world = |p: Vector3<f64>| base + rot * p;
        let [hx, hy, hz] = trunk_box_m.map(|v| 0.5 * v);
        let mut corners = [Vector3::zeros(); 8];
        for (i, c) in corners.iter_mut().enumerate() {
            let s = |bit: usize| if i & bit == 0 { -1.0 } else { 1.0 };
            *c = world(Vector3::new(s(1) * hx, s(2) * hy, s(4) * hz));
        }
        let legs = Leg::ALL.map(|leg| {
            let g = robot.leg_geometry(leg);
            let [q_hip, q_thigh, _] = leg.of(&frame.q_rad);
            let r_hip = Rotation3::from_axis_angle(&Vector3::x_axis(), q_hip);
            let r_thigh = Rotation3::from_axis_angle(&Vector3::y_axis(), q_thigh);
            let thigh = g.hip_origin_m + r_hip * g.thigh_origin_m;
            let knee = g.hip_origin_m + r_hip * (g.thigh_origin_m + r_thigh * g.calf_origin_m);
            LegPoints {
                hip_m: world(g.hip_origin_m),
                thigh_m: world(thigh),
                knee_m: world(knee),
                foot_m: world(robot.foot_position(leg, &leg.of(&frame.q_rad))),
            }
        });
        Ok(Skeleton {
            base_m: base,
            trunk_corners_m: corners,
            legs,
            foot_radius_m: robot.foot_radius_m(),
        })
    }

    /// Every drawn point (trunk corners, joints, feet), m.
    pub fn points(&self) -> impl Iterator<Item = Vector3<f64>> + '_ {
        self.trunk_corners_m.iter().copied().chain(
            self.legs
                .iter()
                .flat_map(|l| [l.hip_m, l.thigh_m, l.knee_m, l.foot_m]),
        )
    }
}
