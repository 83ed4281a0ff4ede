//! The typed robot: joints, links, leg geometry, masses.

use std::path::Path;
use std::sync::OnceLock;

use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::joint::{JointId, Leg, NUM_JOINTS, NUM_LEGS};
use crate::names::JointNameMap;
use crate::planar::PlanarParams;

/// The bundled A1 URDF (`assets/a1/a1.urdf`), as text.
pub const A1_URDF: &str = include_str!("../../../assets/a1/a1.urdf");

/// Absolute path of the bundled A1 URDF in this checkout (for loaders that want a file, e.g. MuJoCo).
pub const A1_URDF_PATH: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/a1/a1.urdf");

/// The standing pose of one leg, `[hip, thigh, calf]` in rad, used by [`Robot::home_pose`].
pub const HOME_LEG_RAD: [f64; 3] = [0.0, 0.9, -1.8];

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

/// A quadruped with the topology trunk -> hip -> thigh -> calf -> foot per leg, loaded from URDF.
///
/// Cheap to clone (a few kB); `Send + Sync`.
#[derive(Clone, Debug)]
pub struct Robot {
    pub(crate) name: String,
    pub(crate) trunk: String,
    pub(crate) feet: [String; NUM_LEGS],
    pub(crate) joints: [JointInfo; NUM_JOINTS],
    pub(crate) legs: [LegGeometry; NUM_LEGS],
    pub(crate) links: Vec<LinkInfo>,
    pub(crate) total_mass_kg: f64,
    pub(crate) foot_radius_m: f64,
    pub(crate) planar: PlanarParams,
    pub(crate) planar_exact: bool,
}

// `Robot` is shared across threads by the simulator and the training loop.
const _: fn() = || {
    fn check<T: Clone + std::fmt::Debug + Send + Sync>() {}
    check::<Robot>();
};

impl Robot {
    /// The Unitree A1 from the bundled `assets/a1/a1.urdf` with the default (A1) names.
    ///
    /// Parsed once per process and cloned afterwards.
    ///
    /// # Panics
    ///
    /// Only if the bundled URDF is broken, which the crate's tests rule out.
    pub fn a1() -> Robot {
        static A1: OnceLock<Robot> = OnceLock::new();
        A1.get_or_init(
            || match Robot::from_urdf_str(A1_URDF, &JointNameMap::default()) {
                Ok(robot) => robot,
                Err(e) => panic!("the bundled assets/a1/a1.urdf does not load: {e}"),
            },
        )
        .clone()
    }

    /// Parses URDF text.
    ///
    /// # Errors
    ///
    /// [`Error::MalformedUrdf`] for invalid XML/URDF (with line and column for XML syntax
    /// errors); [`Error::DuplicateJoint`] / [`Error::DuplicateLink`] for a name declared twice,
    /// [`Error::RepeatedMapName`] for a `names` map that gives one name to two joints or feet;
    /// [`Error::InvalidMass`] / [`Error::InvalidInertia`] for mass properties no body has;
    /// [`Error::MissingJoint`],
    /// [`Error::MissingLink`], [`Error::WrongParent`], [`Error::UnsupportedJointType`],
    /// [`Error::UnsupportedAxis`], [`Error::RotatedJointOrigin`], [`Error::FootNotOnCalf`],
    /// [`Error::MissingFootSphere`], [`Error::InconsistentFootRadius`], [`Error::DegenerateLeg`],
    /// [`Error::InvalidLimits`] or [`Error::NonFinite`] when the robot does not have the required
    /// topology (see the crate docs).
    pub fn from_urdf_str(xml: &str, names: &JointNameMap) -> Result<Robot> {
        crate::urdf::scan(xml)?;
        let urdf = urdf_rs::read_from_string(xml).map_err(|e| Error::MalformedUrdf {
            line: None,
            column: None,
            source: Box::new(e),
        })?;
        crate::urdf::build(&urdf, names)
    }

    /// Reads and parses a URDF file.
    ///
    /// # Errors
    ///
    /// [`Error::Io`] if the file cannot be read, otherwise as [`Robot::from_urdf_str`].
    pub fn from_urdf_file(path: impl AsRef<Path>, names: &JointNameMap) -> Result<Robot> {
        let path = path.as_ref();
        let xml = std::fs::read_to_string(path).map_err(|source| Error::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Robot::from_urdf_str(&xml, names)
    }

    /// The URDF `<robot name>`.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// Limits, dynamics and name of joint `id`.
    pub fn joint(&self, id: JointId) -> &JointInfo {
        &self.joints[id.index()]
    }

    /// All 12 joints in [`JointId::ALL`] order.
    pub fn joints(&self) -> &[JointInfo; NUM_JOINTS] {
        &self.joints
    }

    /// The joint with URDF name `name`, if it is one of the 12 leg joints.
    pub fn joint_id(&self, name: &str) -> Option<JointId> {
        self.joints
            .iter()
            .position(|j| j.name == name)
            .and_then(JointId::from_index)
    }

    /// Name of the trunk link (the frame of all leg kinematics).
    pub fn trunk_link(&self) -> &str {
        &self.trunk
    }

    /// Name of `leg`'s foot link, e.g. `"FR_foot"`.
    pub fn foot_link(&self, leg: Leg) -> &str {
        &self.feet[leg.index()]
    }

    /// Every URDF link (in file order) with its mass properties.
    pub fn links(&self) -> &[LinkInfo] {
        &self.links
    }

    /// The link called `name`.
    pub fn link(&self, name: &str) -> Option<&LinkInfo> {
        self.links.iter().find(|l| l.name == name)
    }

    /// Sum of all link masses, kg (A1: 12.453).
    pub fn total_mass_kg(&self) -> f64 {
        self.total_mass_kg
    }

    /// Foot collision-sphere radius, m (A1: 0.02).
    pub fn foot_radius_m(&self) -> f64 {
        self.foot_radius_m
    }

    /// Fixed geometry of `leg` (joint origins and foot centre), as read from the URDF.
    pub fn leg_geometry(&self, leg: Leg) -> &LegGeometry {
        &self.legs[leg.index()]
    }

    /// Standing pose: [`HOME_LEG_RAD`] = (0, 0.9, -1.8) rad per leg, in [`JointId::ALL`] order.
    pub fn home_pose(&self) -> [f64; NUM_JOINTS] {
        std::array::from_fn(|i| HOME_LEG_RAD[i % 3])
    }

    /// Height of the trunk-frame origin over flat ground in the home pose with a level trunk, m:
    /// the lowest foot-sphere centre's depth below the trunk origin plus the foot radius
    /// (A1: 0.4 cos 0.9 + 0.02 = 0.26864).
    pub fn nominal_standing_height_m(&self) -> f64 {
        let q = self.home_pose();
        let lowest_z = Leg::ALL
            .iter()
            .map(|&leg| self.foot_position(leg, &leg.of(&q)).z)
            .fold(f64::INFINITY, f64::min);
        -lowest_z + self.foot_radius_m
    }

    /// The sagittal 5-link model's parameters, derived from the same URDF numbers
    /// (see [`PlanarParams`] for each step).
    pub fn planar_params(&self) -> PlanarParams {
        self.planar.clone()
    }

    /// `true` if the planar model reproduces the 3-D robot exactly (with hips at 0): every
    /// thigh and calf segment points straight down (-z) at zero angles, left and right thigh
    /// joints coincide in x-z, all four legs have the same segment lengths, and the front and rear
    /// pair bodies have the same mass, COM and Iyy (all to 1e-12 in SI units). True for the A1.
    /// When false, [`Robot::planar_params`] still returns lengths and bodies averaged as
    /// documented on [`PlanarParams`], but its feet and dynamics differ from the 3-D ones.
    pub fn planar_is_exact(&self) -> bool {
        self.planar_exact
    }
}
