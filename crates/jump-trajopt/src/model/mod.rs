//! Sagittal 5-link A1 model: trunk + front leg + rear leg (each planar leg stands for the left and
//! right legs together).
//!
//! Generalized coordinates `q = [x, z, pitch, thigh_F, calf_F, thigh_R, calf_R]`: `x` forward and
//! `z` up (world) of the trunk-frame origin, `pitch` the rotation about +y (positive = nose down,
//! the URDF/MuJoCo convention), joint angles with the A1's thigh/calf sign convention. A vector
//! `p = (px, pz)` fixed in a body whose absolute angle is `phi` has world components
//! `(cos phi px + sin phi pz, -sin phi px + cos phi pz)`.
//!
//! The rigid-body terms are written once, generic over the scalar (`f64` or a `num-dual` dual
//! number), so the collocation constraints get exact derivatives.

mod dynamics;

pub(crate) use dynamics::GRAVITY_M_S2;
pub(crate) use dynamics::LagrangianParts;
pub use dynamics::{FOOT_FRONT, FOOT_REAR, NQ, NU, PointSet, RigidBodyTerms};

use serde::{Deserialize, Serialize};

/// Parameters of the planar model (same fields and meaning as `a1_model::PlanarParams`).
///
/// Frames: "trunk frame" = x forward, z up, origin at the trunk link origin. Each leg link frame
/// rotates with its joint; at joint angle 0 the link points straight down (-z).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PlanarModel {
    /// Trunk + the four hip links (hips locked at 0), kg.
    pub trunk_mass_kg: f64,
    /// Iyy of that lumped body about its own COM, kg m^2.
    pub trunk_inertia_kg_m2: f64,
    /// (x, z) of the lumped trunk COM in the trunk frame, m.
    pub trunk_com_m: [f64; 2],
    /// (x, z) of the front thigh joint axis in the trunk frame, m.
    pub hip_front_m: [f64; 2],
    /// (x, z) of the rear thigh joint axis in the trunk frame, m.
    pub hip_rear_m: [f64; 2],
    /// Thigh joint -> calf joint, m.
    pub thigh_length_m: f64,
    /// Calf joint -> foot-sphere centre, m.
    pub calf_length_m: f64,
    /// Two thighs, kg.
    pub thigh_mass_kg: f64,
    /// (x, z) of the thigh COM in the thigh frame, m.
    pub thigh_com_m: [f64; 2],
    /// Iyy of the two thighs about their COM, kg m^2.
    pub thigh_inertia_kg_m2: f64,
    /// Two calves + two feet, kg.
    pub calf_mass_kg: f64,
    /// (x, z) of the calf COM in the calf frame, m.
    pub calf_com_m: [f64; 2],
    /// Iyy of the two calves (with feet) about their COM, kg m^2.
    pub calf_inertia_kg_m2: f64,
    /// Foot sphere radius, m.
    pub foot_radius_m: f64,
    /// Torque limit per planar joint (2 x the per-motor limit), N m.
    pub joint_torque_limit_nm: f64,
    /// Joint speed limit, rad/s.
    pub joint_speed_limit_rad_s: f64,
    /// Thigh joint limits (lower, upper), rad.
    pub thigh_limits_rad: [f64; 2],
    /// Calf joint limits (lower, upper), rad.
    pub calf_limits_rad: [f64; 2],
    /// Lateral distance of each foot from its hip abduction axis, m (0.0838 on the A1). The
    /// ground force's moment about that axis is held by the hip motors, whose winding loss the
    /// battery-power constraint counts (see [`crate::TrajoptSettings::power_limit`]).
    pub foot_lateral_offset_m: f64,
    /// How a foot in contact touches the ground. `true` (the default): the foot is the sphere of
    /// radius [`Self::foot_radius_m`], the contact force acts at its lowest point and the sphere
    /// rolls without slipping, so its centre moves `r` per radian of calf rotation, as the A1's
    /// ball feet do in MuJoCo (and on the robot). `false`: the sphere centre is pinned and takes
    /// the force (a point foot). The difference is a moment of
    /// `r f_x` on the whole body, about 1 N m at push-off: over the 0.3 s rear-leg phase it
    /// changes the take-off pitch rate by about 1 rad/s (see `docs/decisions/trajopt-solver.md`).
    #[serde(default = "rolling_feet_default")]
    pub rolling_feet: bool,
}

fn rolling_feet_default() -> bool {
    true
}

impl PlanarModel {
    /// The planar A1 from the bundled URDF (`a1_model::Robot::a1().planar_params()`).
    pub fn a1() -> Self {
        Self::from_params(&a1_model::Robot::a1().planar_params())
    }

    /// Copy the fields of the a1-model planar parameters.
    pub fn from_params(p: &a1_model::PlanarParams) -> Self {
        Self {
            trunk_mass_kg: p.trunk_mass_kg,
            trunk_inertia_kg_m2: p.trunk_inertia_kg_m2,
            trunk_com_m: p.trunk_com_m,
            hip_front_m: p.hip_front_m,
            hip_rear_m: p.hip_rear_m,
            thigh_length_m: p.thigh_length_m,
            calf_length_m: p.calf_length_m,
            thigh_mass_kg: p.thigh_mass_kg,
            thigh_com_m: p.thigh_com_m,
            thigh_inertia_kg_m2: p.thigh_inertia_kg_m2,
            calf_mass_kg: p.calf_mass_kg,
            calf_com_m: p.calf_com_m,
            calf_inertia_kg_m2: p.calf_inertia_kg_m2,
            foot_radius_m: p.foot_radius_m,
            joint_torque_limit_nm: p.joint_torque_limit_nm,
            joint_speed_limit_rad_s: p.joint_speed_limit_rad_s,
            thigh_limits_rad: p.thigh_limits_rad,
            calf_limits_rad: p.calf_limits_rad,
            foot_lateral_offset_m: p.foot_lateral_offset_m,
            rolling_feet: true,
        }
    }

    /// The planar A1 lumped by hand from the numbers in A1-FACTS.md (4.713 kg trunk); kept to
    /// cross-check [`Self::a1`] in the tests.
    #[cfg(test)]
    pub(crate) fn a1_facts() -> Self {
        a1_facts()
    }

    /// Total mass, kg.
    pub fn total_mass_kg(&self) -> f64 {
        self.trunk_mass_kg + 2.0 * (self.thigh_mass_kg + self.calf_mass_kg)
    }

    /// Joint limits of planar joint `j` (0 thigh_F, 1 calf_F, 2 thigh_R, 3 calf_R), rad.
    pub fn joint_limits_rad(&self, j: usize) -> [f64; 2] {
        if j.is_multiple_of(2) {
            self.thigh_limits_rad
        } else {
            self.calf_limits_rad
        }
    }

    /// Foot-sphere centre relative to the thigh joint, in the trunk frame, for joint angles
    /// `(thigh, calf)`: `(-l1 sin t - l2 sin(t+c), -l1 cos t - l2 cos(t+c))`.
    pub fn foot_in_hip_m(&self, thigh_rad: f64, calf_rad: f64) -> [f64; 2] {
        let (l1, l2) = (self.thigh_length_m, self.calf_length_m);
        [
            -l1 * thigh_rad.sin() - l2 * (thigh_rad + calf_rad).sin(),
            -l1 * thigh_rad.cos() - l2 * (thigh_rad + calf_rad).cos(),
        ]
    }

    /// Trunk-origin height above flat ground when both legs have joint angles `(thigh, calf)`
    /// and the pitch is zero (feet touching: foot centre at `foot_radius_m`).
    pub fn standing_height_m(&self, thigh_rad: f64, calf_rad: f64) -> f64 {
        self.foot_radius_m - self.hip_front_m[1] - self.foot_in_hip_m(thigh_rad, calf_rad)[1]
    }
}

/// The planar A1 lumped by hand from the numbers in A1-FACTS.md (4.713 kg trunk).
#[cfg(test)]
fn a1_facts() -> PlanarModel {
    let hip_x: f64 = 0.1805;
    let hip_com_dx: f64 = 0.003311;
    let m_hip: f64 = 0.696;
    let m_trunk: f64 = 4.713;
    let trunk_mass = m_trunk + 4.0 * m_hip;
    let com_z = (m_trunk * -0.0005 + 4.0 * m_hip * 3.1e-5) / trunk_mass;
    let hip_com_x = hip_x - hip_com_dx;
    let trunk_iyy = 0.0377999
        + m_trunk * (-0.0005 - com_z).powi(2)
        + 4.0 * (0.000807 + m_hip * (hip_com_x.powi(2) + (3.1e-5 - com_z).powi(2)));
    let (m_calf, m_foot): (f64, f64) = (0.166, 0.06);
    let mc = m_calf + m_foot;
    let cx = m_calf * 0.006435 / mc;
    let cz = (m_calf * -0.107388 + m_foot * -0.2) / mc;
    let calf_iyy = 0.003014
        + m_calf * ((0.006435 - cx).powi(2) + (-0.107388 - cz).powi(2))
        + m_foot * (cx.powi(2) + (-0.2 - cz).powi(2));
    PlanarModel {
        trunk_mass_kg: trunk_mass,
        trunk_inertia_kg_m2: trunk_iyy,
        trunk_com_m: [0.0, com_z],
        hip_front_m: [hip_x, 0.0],
        hip_rear_m: [-hip_x, 0.0],
        thigh_length_m: 0.2,
        calf_length_m: 0.2,
        thigh_mass_kg: 2.0 * 1.013,
        thigh_com_m: [-0.003237, -0.027326],
        thigh_inertia_kg_m2: 2.0 * 0.005139,
        calf_mass_kg: 2.0 * mc,
        calf_com_m: [cx, cz],
        calf_inertia_kg_m2: 2.0 * calf_iyy,
        foot_radius_m: 0.02,
        joint_torque_limit_nm: 67.0,
        joint_speed_limit_rad_s: 21.0,
        thigh_limits_rad: [-std::f64::consts::FRAC_PI_3, 4.18879],
        calf_limits_rad: [-2.69653, -0.916298],
        foot_lateral_offset_m: 0.0838,
        rolling_feet: true,
    }
}

#[cfg(test)]
mod tests {
    use super::PlanarModel;

    /// The URDF-derived planar model agrees with the hand-lumped A1-FACTS numbers.
    #[test]
    fn urdf_planar_model_matches_the_facts() {
        let (u, f) = (PlanarModel::a1(), PlanarModel::a1_facts());
        let close = |a: f64, b: f64, tol: f64| (a - b).abs() <= tol * (1.0 + b.abs());
        assert!(
            close(u.total_mass_kg(), f.total_mass_kg(), 0.02),
            "{} vs {}",
            u.total_mass_kg(),
            f.total_mass_kg()
        );
        assert!(close(u.thigh_length_m, 0.2, 1e-6) && close(u.calf_length_m, 0.2, 1e-6));
        assert!(close(u.hip_front_m[0], f.hip_front_m[0], 0.02));
        assert!(close(u.joint_torque_limit_nm, 67.0, 1e-9));
        assert!(close(u.trunk_inertia_kg_m2, f.trunk_inertia_kg_m2, 0.1));
        assert!((u.foot_lateral_offset_m - f.foot_lateral_offset_m).abs() < 1e-12);
    }
}
