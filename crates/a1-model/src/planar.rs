//! The sagittal 5-link jump model and its derivation from the 3-D URDF numbers.

use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};

use crate::joint::{JointKind, Leg, NUM_JOINTS, NUM_LEGS};
use crate::parts::{JointInfo, LegGeometry};

/// Sagittal 5-link model: trunk + front leg + rear leg, each planar leg standing for the left and
/// right legs together.
///
/// Generalized coordinates `q = [x, z, pitch, thigh_F, calf_F, thigh_R, calf_R]`: x forward, z up
/// (world), of the TRUNK FRAME ORIGIN; pitch = rotation about +y (URDF/MuJoCo convention,
/// positive = nose down); joint angles with the same sign convention as the A1's thigh/calf
/// joints. Foot position relative to the thigh joint for joint angles `(t, c)` is
/// `(-l1 sin t - l2 sin(t + c), -l1 cos t - l2 cos(t + c))` in the trunk x-z plane.
///
/// # Derivation (what [`Robot::planar_params`](crate::Robot::planar_params) does)
///
/// All links are placed at zero joint angles, where every leg frame is parallel to the trunk
/// frame. Each link goes to one planar body:
/// - **trunk**: every link outside the four thigh subtrees, i.e. the trunk, the four hip links
///   (hips locked at 0, so they ride with the trunk) and anything fixed to them;
/// - **front / rear thigh**: the FR + FL (RR + RL) thigh links and anything fixed to them except
///   the calf subtree;
/// - **front / rear calf**: the FR + FL (RR + RL) calf links and everything below them (feet).
///
/// For each body: mass = sum of the link masses (so a pair of legs is "doubled"); COM (x, z) =
/// mass-weighted mean of the link COMs, each expressed relative to its own leg's joint (thigh
/// joint for thighs, calf joint for calves; y dropped); Iyy about that COM = sum over links of
/// (link Iyy about its own COM, in trunk-parallel axes) + m ((x_i - x_c)^2 + (z_i - z_c)^2)
/// (parallel-axis theorem; lateral offsets do not enter Iyy).
///
/// The struct has one thigh and one calf description for both planar legs: they are the mean of
/// the front (FR + FL) and rear (RR + RL) pair bodies, which are equal for the A1.
///
/// Geometry: `hip_front_m` / `hip_rear_m` = mean (x, z) of the left and right thigh-joint
/// positions at zero hip angle; `thigh_length_m` = mean over the 4 legs of the x-z length of the
/// calf-joint offset in the thigh frame; `calf_length_m` = same for the foot-sphere centre in the
/// calf frame. Limits: torque = 2 x the smallest thigh/calf `effort`; speed = the smallest
/// thigh/calf `velocity`; angle limits = the intersection over the 4 legs.
/// [`Robot::planar_is_exact`](crate::Robot::planar_is_exact) says whether these averages are exact.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct PlanarParams {
    /// Trunk + the 4 hip links (+ anything fixed to them), kg.
    pub trunk_mass_kg: f64,
    /// Iyy of that lumped body about its own COM, kg m^2.
    pub trunk_inertia_kg_m2: f64,
    /// (x, z) of that COM in the trunk frame, m.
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
    /// (x, z) of their COM in the thigh frame (rotates with the thigh joint; at q = 0 parallel to
    /// the trunk, the link pointing down -z), m.
    pub thigh_com_m: [f64; 2],
    /// Iyy of the two thighs about their COM, kg m^2.
    pub thigh_inertia_kg_m2: f64,
    /// Two calves + two feet, kg.
    pub calf_mass_kg: f64,
    /// (x, z) of their COM in the calf frame, m.
    pub calf_com_m: [f64; 2],
    /// Iyy of the two calves + feet about their COM, kg m^2.
    pub calf_inertia_kg_m2: f64,
    /// Foot sphere radius, m.
    pub foot_radius_m: f64,
    /// Per planar joint = 2 x the per-joint limit, N m.
    pub joint_torque_limit_nm: f64,
    /// Joint speed limit, rad/s.
    pub joint_speed_limit_rad_s: f64,
    /// Thigh angle limits [lower, upper], rad.
    pub thigh_limits_rad: [f64; 2],
    /// Calf angle limits [lower, upper], rad.
    pub calf_limits_rad: [f64; 2],
    /// Mean over the 4 legs of the foot-sphere centre's lateral distance from its hip
    /// abduction axis at hip angle 0 (thigh + calf + foot y offsets), m: the lever of the ground
    /// force about the hip motor, which the planar model has no joint for.
    pub foot_lateral_offset_m: f64,
}

/// Which planar body a URDF link is lumped into.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum BodyGroup {
    Trunk,
    Thigh(Leg),
    Calf(Leg),
}

/// A link's mass properties at zero joint angles, in the trunk frame.
#[derive(Clone, Debug)]
pub(crate) struct ZeroPoseBody {
    pub(crate) mass_kg: f64,
    pub(crate) com_trunk_m: Vector3<f64>,
    pub(crate) inertia_trunk: Matrix3<f64>,
    pub(crate) group: BodyGroup,
}

/// (mass, COM (x, z), Iyy about COM) of point-ish bodies given as (mass, x, z, Iyy_own).
fn lump(parts: &[(f64, f64, f64, f64)]) -> (f64, [f64; 2], f64) {
    let mass: f64 = parts.iter().map(|p| p.0).sum();
    if mass <= 0.0 {
        return (0.0, [0.0, 0.0], parts.iter().map(|p| p.3).sum());
    }
    let x = parts.iter().map(|p| p.0 * p.1).sum::<f64>() / mass;
    let z = parts.iter().map(|p| p.0 * p.2).sum::<f64>() / mass;
    let iyy = parts
        .iter()
        .map(|&(m, px, pz, i)| i + m * ((px - x).powi(2) + (pz - z).powi(2)))
        .sum();
    (mass, [x, z], iyy)
}

const EXACT_TOL_M: f64 = 1e-12;

/// Derives the planar parameters; also says whether they are exact (see `Robot::planar_is_exact`).
pub(crate) fn derive(
    bodies: &[ZeroPoseBody],
    legs: &[LegGeometry; NUM_LEGS],
    joints: &[JointInfo; NUM_JOINTS],
    foot_radius_m: f64,
) -> (PlanarParams, bool) {
    let thigh_joint = |leg: Leg| legs[leg.index()].thigh_joint_at_zero_hip_m();
    let calf_joint = |leg: Leg| thigh_joint(leg) + legs[leg.index()].calf_origin_m;
    let parts = |want: &dyn Fn(BodyGroup) -> Option<Vector3<f64>>| -> Vec<(f64, f64, f64, f64)> {
        bodies
            .iter()
            .filter_map(|b| {
                want(b.group).map(|frame| {
                    let c = b.com_trunk_m - frame;
                    (b.mass_kg, c.x, c.z, b.inertia_trunk[(1, 1)])
                })
            })
            .collect()
    };
    let trunk = lump(&parts(&|g| (g == BodyGroup::Trunk).then(Vector3::zeros)));
    let thigh = |front: bool| {
        lump(&parts(&|g| match g {
            BodyGroup::Thigh(leg) if leg.is_front() == front => Some(thigh_joint(leg)),
            _ => None,
        }))
    };
    let calf = |front: bool| {
        lump(&parts(&|g| match g {
            BodyGroup::Calf(leg) if leg.is_front() == front => Some(calf_joint(leg)),
            _ => None,
        }))
    };
    // The planar model has one thigh and one calf body description for both legs; use the mean
    // of the front and rear pairs (equal for the A1).
    let mean_body = |f: (f64, [f64; 2], f64), r: (f64, [f64; 2], f64)| {
        (
            0.5 * (f.0 + r.0),
            [0.5 * (f.1[0] + r.1[0]), 0.5 * (f.1[1] + r.1[1])],
            0.5 * (f.2 + r.2),
        )
    };
    let (thigh_f, thigh_r, calf_f, calf_r) = (thigh(true), thigh(false), calf(true), calf(false));
    let thigh_body = mean_body(thigh_f, thigh_r);
    let calf_body = mean_body(calf_f, calf_r);

    let hip_xz = |a: Leg, b: Leg| {
        let p = 0.5 * (thigh_joint(a) + thigh_joint(b));
        [p.x, p.z]
    };
    let sagittal = |v: &Vector3<f64>| v.x.hypot(v.z);
    let foot_lateral_offset_m = legs
        .iter()
        .map(|l| (l.thigh_origin_m.y + l.calf_origin_m.y + l.foot_centre_m.y).abs())
        .sum::<f64>()
        / NUM_LEGS as f64;
    let thigh_length_m =
        legs.iter().map(|l| sagittal(&l.calf_origin_m)).sum::<f64>() / NUM_LEGS as f64;
    let calf_length_m =
        legs.iter().map(|l| sagittal(&l.foot_centre_m)).sum::<f64>() / NUM_LEGS as f64;

    let of_kind = |k: JointKind| {
        joints
            .iter()
            .enumerate()
            .filter(move |(i, _)| i % 3 == k.index())
    };
    let sagittal_joints = || {
        of_kind(JointKind::Thigh)
            .chain(of_kind(JointKind::Calf))
            .map(|(_, j)| j)
    };
    let effort = sagittal_joints()
        .map(|j| j.effort_nm)
        .fold(f64::INFINITY, f64::min);
    let speed = sagittal_joints()
        .map(|j| j.velocity_rad_s)
        .fold(f64::INFINITY, f64::min);
    let limits = |k: JointKind| {
        let lo = of_kind(k)
            .map(|(_, j)| j.lower_rad)
            .fold(f64::NEG_INFINITY, f64::max);
        let hi = of_kind(k)
            .map(|(_, j)| j.upper_rad)
            .fold(f64::INFINITY, f64::min);
        [lo, hi]
    };

    let params = PlanarParams {
        trunk_mass_kg: trunk.0,
        trunk_inertia_kg_m2: trunk.2,
        trunk_com_m: trunk.1,
        hip_front_m: hip_xz(Leg::FrontRight, Leg::FrontLeft),
        hip_rear_m: hip_xz(Leg::RearRight, Leg::RearLeft),
        thigh_length_m,
        calf_length_m,
        thigh_mass_kg: thigh_body.0,
        thigh_com_m: thigh_body.1,
        thigh_inertia_kg_m2: thigh_body.2,
        calf_mass_kg: calf_body.0,
        calf_com_m: calf_body.1,
        calf_inertia_kg_m2: calf_body.2,
        foot_radius_m,
        joint_torque_limit_nm: 2.0 * effort,
        joint_speed_limit_rad_s: speed,
        thigh_limits_rad: limits(JointKind::Thigh),
        calf_limits_rad: limits(JointKind::Calf),
        foot_lateral_offset_m,
    };

    // Exactness: segments straight down, left/right mirror images in x-z, equal lengths, and
    // front and rear leg bodies equal (1e-12 in SI units).
    let straight = legs.iter().all(|l| {
        l.calf_origin_m.x.abs() <= EXACT_TOL_M
            && l.calf_origin_m.z < 0.0
            && l.foot_centre_m.x.abs() <= EXACT_TOL_M
            && l.foot_centre_m.z < 0.0
            && (sagittal(&l.calf_origin_m) - thigh_length_m).abs() <= EXACT_TOL_M
            && (sagittal(&l.foot_centre_m) - calf_length_m).abs() <= EXACT_TOL_M
    });
    let mirror = |a: Leg, b: Leg| {
        let (pa, pb) = (thigh_joint(a), thigh_joint(b));
        (pa.x - pb.x).abs() <= EXACT_TOL_M && (pa.z - pb.z).abs() <= EXACT_TOL_M
    };
    let same_body = |a: (f64, [f64; 2], f64), b: (f64, [f64; 2], f64)| {
        (a.0 - b.0).abs() <= EXACT_TOL_M
            && (a.1[0] - b.1[0]).abs() <= EXACT_TOL_M
            && (a.1[1] - b.1[1]).abs() <= EXACT_TOL_M
            && (a.2 - b.2).abs() <= EXACT_TOL_M
    };
    let exact = straight
        && mirror(Leg::FrontRight, Leg::FrontLeft)
        && mirror(Leg::RearRight, Leg::RearLeft)
        && same_body(thigh_f, thigh_r)
        && same_body(calf_f, calf_r);
    (params, exact)
}
