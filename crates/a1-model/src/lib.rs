#![doc = include_str!("../README.md")]

mod error;
mod folder;
mod gains;
mod joint;
mod kinematics;
mod names;
mod parts;
mod planar;
mod robot;
mod state;
mod urdf;

pub use error::{Error, Result};
pub use folder::{
    A1_DESCRIPTION, A1_DIR, DESCRIPTION_FILE, GainSets, LibraryGoals, MAX_LIBRARY_GOALS,
    RobotDescription, RobotFolder,
};
pub use gains::JointGains;
pub use joint::{JOINT_NAMES, JointId, JointKind, Leg, NUM_JOINTS, NUM_LEGS};
pub use kinematics::IK_LIMIT_TOL_RAD;
pub use names::JointNameMap;
pub use planar::PlanarParams;
pub use robot::{A1_URDF, A1_URDF_PATH, HOME_LEG_RAD, JointInfo, LegGeometry, LinkInfo, Robot};
pub use state::{PlanarPose, RobotState};
