//! Safe MuJoCo adapter for the jumpctl scene: the only crate of the workspace with unsafe code
//! (in its `ffi` module) or a C library.
//!
//! Layer: above `a1-model` (joint order, link names, the URDF), below `jump-env` and `model-gap`.
//! It takes the joint order from a1-model and never recomputes it: at load it looks every joint,
//! foot and the trunk up by the names a1-model gives and errors if the model disagrees.
//!
//! - [`Scene`]: the compiled model — the URDF loaded by MuJoCo, plus a free base, a floor, one
//!   torque motor per joint, foot sites, and optional blocks, platform and physics overrides
//!   ([`SceneSettings`]), all edited on the `MjSpec` before compiling.
//! - [`Sim`]: one simulation that owns its data (`Send`, one per thread), stepping at 1 kHz with
//!   12 torques and reporting a [`RobotState`]. Instability is an [`Error::Unstable`] value.
//!
//! The loaded libmujoco must be 3.17.0 ([`check_mujoco_version`], run by [`Scene::build`]).
//!
//! ```no_run
//! use sim_mujoco::{InitialState, Scene, SceneSettings};
//! let scene = Scene::a1(&SceneSettings::default())?;
//! let mut sim = scene.sim()?;
//! let robot = scene.robot();
//! sim.reset(&InitialState::at_rest(robot.nominal_standing_height_m(), robot.home_pose()))?;
//! sim.step(&[0.0; 12])?;
//! println!("base height {:.3} m", sim.state().base_pos_world.z);
//! # Ok::<(), sim_mujoco::Error>(())
//! ```

mod error;
mod ffi;
mod scene;
mod sim;
mod version;

pub use error::{Error, Result};
pub use scene::{
    Block, FLOOR_GEOM, FrictionCone, PAYLOAD_BODY, PLATFORM_GEOM, Payload, Platform, Scene,
    SceneSettings, block_geom_name, foot_site_name,
};
pub use sim::{Accelerations, EXPLOSION_SPEED, InitialState, RobotState, Sim};
pub use version::{
    EXPECTED_MUJOCO_VERSION, EXPECTED_MUJOCO_VERSION_NUMBER, check_mujoco_version,
    loaded_mujoco_version,
};
