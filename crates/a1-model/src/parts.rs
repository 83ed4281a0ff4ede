//! The parts of a robot as read from its URDF: joints, links' mass properties, leg geometry.

use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};

/// One actuated joint as read from the URDF.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct JointInfo {
    /// URDF joint name.
    pub name: String,
    /// URDF child link name (the body the joint moves).
    pub child_link: String,
    /// Lower position limit, rad.
    pub lower_rad: f64,
    /// Upper position limit, rad.
    pub upper_rad: f64,
    /// Torque limit (`<limit effort>`), N m.
    pub effort_nm: f64,
    /// Speed limit (`<limit velocity>`), rad/s.
    pub velocity_rad_s: f64,
    /// Viscous damping (`<dynamics damping>`, 0 if absent), N m s/rad.
    pub damping_nm_s_per_rad: f64,
    /// Coulomb friction (`<dynamics friction>`, 0 if absent), N m.
    pub friction_nm: f64,
}

impl JointInfo {
    /// `true` if `angle_rad` lies in `[lower_rad, upper_rad]`.
    pub fn within_limits(&self, angle_rad: f64) -> bool {
        angle_rad >= self.lower_rad && angle_rad <= self.upper_rad
    }
}

/// One URDF link's mass properties.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct LinkInfo {
    /// URDF link name.
    pub name: String,
    /// Mass, kg (0 for a link without `<inertial>`).
    pub mass_kg: f64,
    /// Centre of mass in the link frame, m.
    pub com_m: Vector3<f64>,
    /// Rotational inertia about the COM, in link-frame axes, kg m^2. If the URDF's
    /// `<inertial><origin rpy>` is non-zero the tensor has been rotated into the link frame
    /// (`R I R^T`, R from the rpy).
    pub inertia: Matrix3<f64>,
}

/// The fixed geometry of one leg, read from the URDF joint origins.
///
/// At zero joint angles every leg frame is parallel to the trunk frame (leg joints carry no
/// origin rotation), so the foot-sphere centre in the trunk frame is
/// `hip_origin_m + Rx(q_hip) (thigh_origin_m + Ry(q_thigh) (calf_origin_m + Ry(q_calf) foot_centre_m))`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct LegGeometry {
    /// Hip joint origin in the trunk frame, m.
    pub hip_origin_m: Vector3<f64>,
    /// Thigh joint origin in the hip-link frame, m (A1 FR: (0, -0.0838, 0)).
    pub thigh_origin_m: Vector3<f64>,
    /// Calf joint origin in the thigh-link frame, m (A1: (0, 0, -0.2)).
    pub calf_origin_m: Vector3<f64>,
    /// Foot-sphere centre in the calf-link frame, m (A1: (0, 0, -0.2)): the fixed calf -> foot
    /// joint chain composed with the sphere's collision origin.
    pub foot_centre_m: Vector3<f64>,
}

impl LegGeometry {
    /// Thigh joint position in the trunk frame when the hip angle is 0, m.
    pub fn thigh_joint_at_zero_hip_m(&self) -> Vector3<f64> {
        self.hip_origin_m + self.thigh_origin_m
    }
}
