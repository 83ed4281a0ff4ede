//! The typed robot: joints, links, leg geometry, masses.

use crate::joint::{JointId, Leg, NUM_JOINTS, NUM_LEGS};
pub use crate::parts::{JointInfo, LegGeometry, LinkInfo};
use crate::planar::PlanarParams;

/// The bundled A1 URDF (`assets/a1/a1.urdf`), as text.
pub const A1_URDF: &str = include_str!("../../../assets/a1/a1.urdf");

/// Absolute path of the bundled A1 URDF in this checkout (for loaders that want a file, e.g. MuJoCo).
pub const A1_URDF_PATH: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/a1/a1.urdf");

/// The standing pose of one leg, `[hip, thigh, calf]` in rad, of a robot loaded from a URDF
/// alone; a robot folder's description sets its own (`stand_pose_rad` in `robot.toml`).
pub const HOME_LEG_RAD: [f64; 3] = [0.0, 0.9, -1.8];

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
    pub(crate) stand_leg_rad: [f64; 3],
    pub(crate) planar: PlanarParams,
    pub(crate) planar_exact: bool,
}

// `Robot` is shared across threads by the simulator and the training loop.
const _: fn() = || {
    fn check<T: Clone + std::fmt::Debug + Send + Sync>() {}
    check::<Robot>();
};

impl Robot {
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

    /// Standing pose, the same `[hip, thigh, calf]` per leg, in [`JointId::ALL`] order: the
    /// robot folder's `stand_pose_rad` (A1: (0, 0.9, -1.8) rad), or [`HOME_LEG_RAD`] for a robot
    /// loaded from a URDF alone.
    pub fn home_pose(&self) -> [f64; NUM_JOINTS] {
        std::array::from_fn(|i| self.stand_leg_rad[i % 3])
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
