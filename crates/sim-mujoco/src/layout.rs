//! Where each robot quantity lives in a compiled MuJoCo model, found by the names a1-model gives.

use a1_model::{JointId, Leg, NUM_JOINTS, NUM_LEGS, Robot};
use mujoco_rs::mujoco_c::_mjtObjBase as Obj;
use mujoco_rs::prelude::*;

use crate::error::{Error, Result};

/// The name given to the foot site of `leg`.
pub fn foot_site_name(robot: &Robot, leg: Leg) -> String {
    format!("{}_site", robot.foot_link(leg))
}

/// Where each robot quantity lives in the compiled model; computed once per scene.
#[derive(Debug)]
pub(crate) struct Layout {
    pub(crate) free_qpos: usize,
    pub(crate) free_dof: usize,
    pub(crate) joint_qpos: [usize; NUM_JOINTS],
    pub(crate) joint_dof: [usize; NUM_JOINTS],
    /// Actuator index of each joint (equal to the joint index: actuators are added in order).
    pub(crate) actuator: [usize; NUM_JOINTS],
    pub(crate) trunk_body: usize,
    pub(crate) foot_site: [usize; NUM_LEGS],
    pub(crate) foot_geom: [usize; NUM_LEGS],
}

impl Layout {
    pub(crate) fn from_model(model: &MjModel, robot: &Robot) -> Result<Self> {
        let id_of = |kind: &'static str, obj: Obj, name: &str| {
            model
                .name_to_id(obj, name)
                .ok_or_else(|| Error::missing(kind, name))
        };
        let free = id_of("joint", Obj::mjOBJ_JOINT, "base_free")?;
        let mut joint_qpos = [0; NUM_JOINTS];
        let mut joint_dof = [0; NUM_JOINTS];
        let mut actuator = [0; NUM_JOINTS];
        for id in JointId::ALL {
            let name = &robot.joint(id).name;
            let j = id_of("joint", Obj::mjOBJ_JOINT, name)?;
            joint_qpos[id.index()] = model.jnt_qposadr()[j] as usize;
            joint_dof[id.index()] = model.jnt_dofadr()[j] as usize;
            actuator[id.index()] =
                id_of("actuator", Obj::mjOBJ_ACTUATOR, &format!("{name}_motor"))?;
        }
        let mut foot_site = [0; NUM_LEGS];
        let mut foot_geom = [0; NUM_LEGS];
        for leg in Leg::ALL {
            foot_site[leg.index()] = id_of("site", Obj::mjOBJ_SITE, &foot_site_name(robot, leg))?;
            let body = id_of("body", Obj::mjOBJ_BODY, robot.foot_link(leg))?;
            let first = model.body_geomadr()[body];
            if model.body_geomnum()[body] < 1 || first < 0 {
                return Err(Error::missing(
                    "foot collision geom on body",
                    robot.foot_link(leg),
                ));
            }
            foot_geom[leg.index()] = first as usize;
        }
        Ok(Self {
            free_qpos: model.jnt_qposadr()[free] as usize,
            free_dof: model.jnt_dofadr()[free] as usize,
            joint_qpos,
            joint_dof,
            actuator,
            trunk_body: id_of("body", Obj::mjOBJ_BODY, robot.trunk_link())?,
            foot_site,
            foot_geom,
        })
    }
}
