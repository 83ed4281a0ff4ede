#![doc = include_str!("../README.md")]

mod error;
mod ffi;
mod layout;
mod scene;
mod sim;
mod version;

pub use error::{Error, Result};
pub use layout::foot_site_name;
pub use scene::{
    Block, FLOOR_GEOM, FrictionCone, MAX_PAYLOAD_KG, PAYLOAD_BODY, PLATFORM_GEOM, Payload,
    Platform, Scene, SceneSettings, block_geom_name,
};
pub use sim::{Accelerations, EXPLOSION_SPEED, InitialState, RobotState, Sim};
pub use version::{
    EXPECTED_MUJOCO_VERSION, EXPECTED_MUJOCO_VERSION_NUMBER, check_mujoco_version,
    loaded_mujoco_version,
};
