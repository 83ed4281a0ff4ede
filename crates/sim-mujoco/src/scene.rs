//! Building the MuJoCo scene: the robot from its URDF, a floor, 12 torque motors, foot sites, and
//! optional blocks under the feet, a landing platform and physics overrides — all applied on the
//! `MjSpec` before compiling, so every change is a fresh, consistent model.

use std::sync::Arc;

use a1_model::{JointId, Leg, Robot};
use mujoco_rs::mujoco_c::{
    _mjtGeomBase as GeomType, _mjtObjBase as Obj, mjtCone, mjtIntegrator, mjtLimited, mjtTrn,
};
use mujoco_rs::prelude::*;
use serde::{Deserialize, Serialize};

pub use jump_data::{Block, Platform};

use crate::error::{Error, Result};
use crate::layout::{Layout, foot_site_name};
use crate::sim::Sim;
use crate::version::check_mujoco_version;

/// Largest [`Payload::mass_kg`] a scene accepts (kg): about 1.6 times the A1's own 12.45 kg,
/// well above what its motors can stand up with (Unitree rates the A1 for about 5 kg).
pub const MAX_PAYLOAD_KG: f64 = 20.0;

/// A point mass rigidly attached to the trunk (e.g. a payload or a mis-modelled battery).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Payload {
    /// Mass (kg); must be > 0 and at most [`MAX_PAYLOAD_KG`].
    pub mass_kg: f64,
    /// Position in the trunk frame (m).
    pub pos_trunk_m: [f64; 3],
}

/// Tunables of the scene. The defaults are the nominal A1 model (see `assets/a1/README.md`).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SceneSettings {
    /// Physics time step (s). The controller runs at 1 kHz, so 0.001.
    pub timestep_s: f64,
    /// Sliding friction coefficient of the feet, the floor, blocks and platform.
    pub foot_friction: f64,
    /// MuJoCo `solref` (time constant s, damping ratio) of every contact (set on the ground,
    /// blocks, platform and the robot's geoms alike, since MuJoCo mixes the two geoms' values):
    /// larger time constants make softer contacts. Default (0.003, 1): a stiff contact, as the
    /// optimizer's rigid ground and the paper's PyBullet assume (static sinkage ~0.1 mm). MuJoCo's
    /// own default (0.02, 1) sinks several mm under push-off loads, and joint-space tracking of a
    /// plan made for rigid ground then fails: the library's feed-forward jumps score 90-97 at
    /// 0.002-0.005 s and fall over at 0.01-0.02 s (see `docs/decisions/tracking-fidelity.md`).
    /// MuJoCo needs at least twice the time step (0.002 s at 1 kHz).
    pub ground_solref: [f64; 2],
    /// Rotor inertia reflected to each joint (kg m^2), MuJoCo `armature`. No measured public
    /// value exists for the A1; 0 by default.
    pub joint_armature_kg_m2: f64,
    /// Viscous damping of every joint (N m s/rad); `None` keeps the URDF's values.
    pub joint_damping_nm_s_per_rad: Option<f64>,
    /// Coulomb friction of every joint (N m), MuJoCo `frictionloss`; `None` keeps the URDF's.
    pub joint_friction_nm: Option<f64>,
    /// Scale of the trunk's mass (1 = nominal).
    pub trunk_mass_scale: f64,
    /// Scale of the trunk's rotational inertia (1 = nominal).
    pub trunk_inertia_scale: f64,
    /// A point mass welded to the trunk, if any (added as a body named `payload`).
    pub payload: Option<Payload>,
    /// Boxes on the floor (e.g. one under each foot).
    pub blocks: Vec<Block>,
    /// A landing platform, if any.
    pub platform: Option<Platform>,
    /// MuJoCo's friction cone (`option/cone`): `pyramidal` (MuJoCo's default) or `elliptic`
    /// (this scene's default, with `impratio` 10).
    pub friction_cone: FrictionCone,
    /// MuJoCo `option/impratio`: frictional-to-normal constraint impedance ratio. Values above 1
    /// (with the elliptic cone) make friction harder, i.e. less of the soft-contact creep that lets
    /// loaded feet slide below the friction limit. MuJoCo's default is 1; this scene's is 10: with
    /// MuJoCo's pyramidal cone and impratio 1 a pushing A1 foot slid 5-15 cm/s at |f_x / f_z| =
    /// 0.46-0.75 against mu 0.8 (rubber feet on a floor do not), which made the rear legs lose 2 cm
    /// of push-off and flipped the most demanding library jumps; with the elliptic cone and 10 the
    /// same push slides below 1.5 cm/s (`docs/decisions/tracking-fidelity.md`).
    pub impratio: f64,
    /// MuJoCo `option/noslip_iterations`: iterations of the post-solver that removes the
    /// tangential slip of soft contacts. 0 (MuJoCo's default) is off.
    pub noslip_iterations: u32,
    /// A robot hung on a stand: the trunk stays where [`crate::Sim::reset`] puts it. The free
    /// base joint is kept (so states, layouts and the base channels are the same as for a
    /// floating robot) but its six degrees of freedom get an armature of 1e7 (kg, kg m^2) and
    /// a damping of 1e9 (N s/m, N m s/rad, integrated implicitly): the A1's weight (118 N) then moves the trunk by about
    /// 1e-7 m/s, the legs' reactions (tens of N m) turn it by about 1e-8 rad/s, and a start
    /// velocity decays within 0.01 s, so the joints move as on a rigidly fixed base to within
    /// about 1e-6 of their inertia coupling.
    pub fixed_base: bool,
}

/// Armature of the base's degrees of freedom with [`SceneSettings::fixed_base`] (kg, kg m^2).
pub(crate) const FIXED_BASE_ARMATURE: f64 = 1.0e7;
/// Damping of the base's degrees of freedom with [`SceneSettings::fixed_base`] (N s/m,
/// N m s/rad).
pub(crate) const FIXED_BASE_DAMPING: f64 = 1.0e9;

/// MuJoCo's friction-cone model (`option/cone`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum FrictionCone {
    /// The pyramid approximation, MuJoCo's default.
    #[default]
    Pyramidal,
    /// The exact (elliptic) cone.
    Elliptic,
}

impl Default for SceneSettings {
    fn default() -> Self {
        Self {
            timestep_s: 0.001,
            foot_friction: 0.8,
            ground_solref: [0.003, 1.0],
            joint_armature_kg_m2: 0.0,
            joint_damping_nm_s_per_rad: None,
            joint_friction_nm: None,
            trunk_mass_scale: 1.0,
            trunk_inertia_scale: 1.0,
            payload: None,
            blocks: Vec::new(),
            platform: None,
            friction_cone: FrictionCone::Elliptic,
            impratio: 10.0,
            noslip_iterations: 0,
            fixed_base: false,
        }
    }
}

impl SceneSettings {
    /// Checks every field; called by [`Scene::build`].
    ///
    /// # Errors
    /// [`Error::InvalidSetting`] naming the first bad field.
    pub fn validate(&self) -> Result<()> {
        fn bad(field: &'static str, reason: impl Into<String>) -> Result<()> {
            Err(Error::InvalidSetting {
                field,
                reason: reason.into(),
            })
        }
        let positive = |x: f64| x.is_finite() && x > 0.0;
        if !positive(self.timestep_s) || self.timestep_s > 0.01 {
            return bad(
                "timestep_s",
                format!("{} is not in (0, 0.01] s", self.timestep_s),
            );
        }
        if !positive(self.foot_friction) {
            return bad(
                "foot_friction",
                format!("{} must be > 0", self.foot_friction),
            );
        }
        if !self.ground_solref.iter().all(|&x| positive(x)) {
            return bad(
                "ground_solref",
                format!("{:?} must be positive", self.ground_solref),
            );
        }
        if !positive(self.impratio) {
            return bad("impratio", format!("{} must be > 0", self.impratio));
        }
        if self.noslip_iterations > 1000 {
            return bad(
                "noslip_iterations",
                format!("{} is more than 1000", self.noslip_iterations),
            );
        }
        if !(self.joint_armature_kg_m2.is_finite() && self.joint_armature_kg_m2 >= 0.0) {
            return bad("joint_armature_kg_m2", "must be finite and >= 0");
        }
        for (field, v) in [
            (
                "joint_damping_nm_s_per_rad",
                self.joint_damping_nm_s_per_rad,
            ),
            ("joint_friction_nm", self.joint_friction_nm),
        ] {
            if let Some(v) = v
                && !(v.is_finite() && v >= 0.0)
            {
                return bad(field, format!("{v} must be finite and >= 0"));
            }
        }
        for (field, v) in [
            ("trunk_mass_scale", self.trunk_mass_scale),
            ("trunk_inertia_scale", self.trunk_inertia_scale),
        ] {
            if !positive(v) {
                return bad(field, format!("{v} must be > 0"));
            }
        }
        if let Some(p) = &self.payload
            && (!positive(p.mass_kg)
                || p.mass_kg > MAX_PAYLOAD_KG
                || !p.pos_trunk_m.iter().all(|x| x.is_finite()))
        {
            return bad(
                "payload",
                format!("{p:?} needs a mass in (0, {MAX_PAYLOAD_KG}] kg and a finite position"),
            );
        }
        for b in &self.blocks {
            let finite = b
                .center_xy_m
                .iter()
                .chain(&b.half_size_xy_m)
                .all(|x| x.is_finite());
            if !finite || !positive(b.height_m) || !b.half_size_xy_m.iter().all(|&x| x > 0.0) {
                return bad(
                    "blocks",
                    format!("{b:?} needs a finite centre and positive sizes"),
                );
            }
        }
        if let Some(p) = &self.platform
            && (!p.near_edge_x_m.is_finite()
                || !positive(p.height_m)
                || !positive(p.length_m)
                || !positive(p.width_m))
        {
            return bad(
                "platform",
                format!("{p:?} needs a finite edge and positive sizes"),
            );
        }
        Ok(())
    }
}

/// A compiled scene: the MuJoCo model plus the layout that maps it to the robot's joints and feet.
/// Cheap to clone; the model is shared (`Arc`) by every [`Sim`] made from it.
#[derive(Clone, Debug)]
pub struct Scene {
    model: Arc<MjModel>,
    layout: Arc<Layout>,
    robot: Arc<Robot>,
    settings: SceneSettings,
}

/// The names of the scene's static geoms.
pub const FLOOR_GEOM: &str = "floor";
/// Name of the `i`-th block geom.
pub fn block_geom_name(i: usize) -> String {
    format!("block_{i}")
}
/// Name of the payload body, when [`SceneSettings::payload`] is set.
pub const PAYLOAD_BODY: &str = "payload";
/// Name of the platform geom.
pub const PLATFORM_GEOM: &str = "platform";

impl Scene {
    /// The bundled A1 with the given settings.
    ///
    /// # Errors
    /// As [`Scene::build`].
    pub fn a1(settings: &SceneSettings) -> Result<Self> {
        Self::build(&Robot::a1(), a1_model::A1_URDF, settings)
    }

    /// Builds the scene for `robot`, whose URDF text is `urdf_xml` (the same text the robot was
    /// parsed from). Checks the MuJoCo version first.
    ///
    /// # Errors
    /// [`Error::VersionMismatch`], [`Error::InvalidSetting`], [`Error::Model`] if MuJoCo rejects
    /// the model, [`Error::MissingElement`] if the URDF lacks a joint or link the robot names.
    pub fn build(robot: &Robot, urdf_xml: &str, settings: &SceneSettings) -> Result<Self> {
        check_mujoco_version()?;
        settings.validate()?;
        let mut spec = MjSpec::from_xml_string(urdf_xml).map_err(|e| Error::Model {
            stage: "parse",
            message: e.to_string(),
        })?;
        edit_spec(&mut spec, robot, settings)?;
        let model = spec.compile().map_err(|e| Error::Model {
            stage: "compile",
            message: e.to_string(),
        })?;
        let layout = Layout::from_model(&model, robot)?;
        Ok(Self {
            model: Arc::new(model),
            layout: Arc::new(layout),
            robot: Arc::new(robot.clone()),
            settings: settings.clone(),
        })
    }

    /// A fresh simulation of this scene, in the model's reference configuration (call
    /// [`Sim::reset`] to place the robot).
    ///
    /// # Errors
    /// [`Error::Model`] if MuJoCo cannot allocate the data.
    pub fn sim(&self) -> Result<Sim> {
        Sim::new(self.model.clone(), self.layout.clone())
    }

    /// The compiled MuJoCo model.
    pub fn model(&self) -> &MjModel {
        &self.model
    }

    /// The shared model handle (for building bare MuJoCo loops, e.g. benchmarks).
    pub fn model_arc(&self) -> Arc<MjModel> {
        self.model.clone()
    }

    /// The robot this scene was built from.
    pub fn robot(&self) -> &Robot {
        &self.robot
    }

    /// The settings the scene was built with.
    pub fn settings(&self) -> &SceneSettings {
        &self.settings
    }

    /// Mass of the named body in the compiled model (kg), if it exists.
    pub fn body_mass_kg(&self, name: &str) -> Option<f64> {
        let id = self.model.name_to_id(Obj::mjOBJ_BODY, name)?;
        self.model.body_mass().get(id).copied()
    }

    /// Total mass of all bodies of the compiled model (kg).
    pub fn total_mass_kg(&self) -> f64 {
        self.model.body_mass().iter().sum()
    }

    /// Index of the MuJoCo site at the foot of `leg`.
    pub fn foot_site_id(&self, leg: Leg) -> usize {
        self.layout.foot_site[leg.index()]
    }

    /// Index of the first DoF (in `qvel`) of joint `id`.
    pub fn joint_dof(&self, id: JointId) -> usize {
        self.layout.joint_dof[id.index()]
    }

    /// Index of the first `qvel` entry of the floating base (6 DoF: linear world, angular body).
    pub fn base_dof(&self) -> usize {
        self.layout.free_dof
    }
}

fn edit_spec(spec: &mut MjSpec, robot: &Robot, s: &SceneSettings) -> Result<()> {
    {
        let opt = spec.option_mut();
        opt.timestep = s.timestep_s;
        opt.integrator = mjtIntegrator::mjINT_IMPLICITFAST as i32;
        opt.cone = match s.friction_cone {
            FrictionCone::Pyramidal => mjtCone::mjCONE_PYRAMIDAL,
            FrictionCone::Elliptic => mjtCone::mjCONE_ELLIPTIC,
        } as i32;
        opt.impratio = s.impratio;
        opt.noslip_iterations = s.noslip_iterations as i32;
    }

    // Floating base and trunk mass/inertia.
    {
        let trunk = spec
            .body_mut(robot.trunk_link())
            .ok_or_else(|| Error::missing("body", robot.trunk_link()))?;
        {
            let free = trunk.add_free_joint();
            free.set_name("base_free").map_err(edit_err)?;
            if s.fixed_base {
                free.set_armature(FIXED_BASE_ARMATURE);
                free.damping_mut()[0] = FIXED_BASE_DAMPING;
            }
        }
        let mass = trunk.mass() * s.trunk_mass_scale;
        trunk.set_mass(mass);
        for v in trunk.inertia_mut() {
            *v *= s.trunk_inertia_scale;
        }
        for v in trunk.fullinertia_mut() {
            *v *= s.trunk_inertia_scale;
        }
        if let Some(p) = &s.payload {
            // A joint-less child body is welded to the trunk; the inertia of a 2 cm sphere.
            let body = trunk.add_body();
            body.set_name(PAYLOAD_BODY).map_err(edit_err)?;
            *body.pos_mut() = p.pos_trunk_m;
            body.set_mass(p.mass_kg);
            let i = 0.4 * p.mass_kg * 0.02 * 0.02;
            *body.inertia_mut() = [i, i, i];
            body.set_explicitinertial(true);
        }
    }

    // Joint physics overrides.
    for id in JointId::ALL {
        let name = &robot.joint(id).name;
        let joint = spec
            .joint_mut(name)
            .ok_or_else(|| Error::missing("joint", name))?;
        joint.set_armature(s.joint_armature_kg_m2);
        if let Some(d) = s.joint_damping_nm_s_per_rad {
            joint.damping_mut()[0] = d;
        }
        if let Some(f) = s.joint_friction_nm {
            joint.set_frictionloss(f);
        }
    }

    // Robot geoms collide with the environment only (no self-collision), with the foot friction
    // and the ground's solref: MuJoCo mixes the two geoms' solref of a contact (solmix-weighted
    // mean), so the robot side must carry it too for `ground_solref` to be the contact's.
    for geom in spec.geom_iter_mut() {
        geom.set_contype(1);
        geom.set_conaffinity(0);
        geom.friction_mut()[0] = s.foot_friction;
        geom.solref_mut()[0] = s.ground_solref[0];
        geom.solref_mut()[1] = s.ground_solref[1];
    }

    // Foot sites (for positions, velocities and Jacobians) at the foot-link origins.
    for leg in Leg::ALL {
        let foot = robot.foot_link(leg);
        let site_name = foot_site_name(robot, leg);
        let body = spec
            .body_mut(foot)
            .ok_or_else(|| Error::missing("body", foot))?;
        body.add_site().set_name(&site_name).map_err(edit_err)?;
    }

    // Environment: floor, blocks and platform collide with the robot.
    let world = spec.world_body_mut();
    let env_geom = |g: &mut mujoco_rs::wrappers::mj_editing::MjsGeom, name: &str| -> Result<()> {
        g.set_name(name).map_err(edit_err)?;
        g.set_contype(0);
        g.set_conaffinity(1);
        g.friction_mut()[0] = s.foot_friction;
        g.solref_mut()[0] = s.ground_solref[0];
        g.solref_mut()[1] = s.ground_solref[1];
        Ok(())
    };
    {
        let floor = world.add_geom();
        floor.set_type(GeomType::mjGEOM_PLANE);
        *floor.size_mut() = [0.0, 0.0, 0.05];
        env_geom(floor, FLOOR_GEOM)?;
    }
    for (i, b) in s.blocks.iter().enumerate() {
        let g = world.add_geom();
        g.set_type(GeomType::mjGEOM_BOX);
        *g.size_mut() = [b.half_size_xy_m[0], b.half_size_xy_m[1], b.height_m / 2.0];
        *g.pos_mut() = [b.center_xy_m[0], b.center_xy_m[1], b.height_m / 2.0];
        env_geom(g, &block_geom_name(i))?;
    }
    if let Some(p) = &s.platform {
        let g = world.add_geom();
        g.set_type(GeomType::mjGEOM_BOX);
        *g.size_mut() = [p.length_m / 2.0, p.width_m / 2.0, p.height_m / 2.0];
        *g.pos_mut() = [p.near_edge_x_m + p.length_m / 2.0, 0.0, p.height_m / 2.0];
        env_geom(g, PLATFORM_GEOM)?;
    }

    // One torque motor per joint, in a1-model's joint order, limited to the URDF effort.
    for id in JointId::ALL {
        let info = robot.joint(id);
        let act = spec.add_actuator();
        act.set_name(&format!("{}_motor", info.name))
            .map_err(edit_err)?;
        act.set_trntype(mjtTrn::mjTRN_JOINT);
        act.set_target(&info.name);
        act.set_to_motor();
        act.set_ctrllimited(mjtLimited::mjLIMITED_TRUE);
        *act.ctrlrange_mut() = [-info.effort_nm, info.effort_nm];
    }
    Ok(())
}

fn edit_err(e: MjEditError) -> Error {
    Error::Model {
        stage: "edit",
        message: e.to_string(),
    }
}
