//! One simulation instance: owns its `MjData`, steps at the scene's time step with 12 joint
//! torques, and reports the robot's state. Several instances (one per thread) can share a scene.

use std::sync::Arc;

use a1_model::{JointId, Leg, NUM_JOINTS, NUM_LEGS};
use mujoco_rs::mujoco_c::{_mjtObjBase as Obj, mjtWarning};
use mujoco_rs::prelude::*;
use nalgebra::{Matrix3, UnitQuaternion, Vector3};

use crate::error::{Error, Result};
use crate::layout::Layout;
pub use a1_model::RobotState;

/// Speed (m/s or rad/s) above which a generalized velocity counts as an explosion.
pub const EXPLOSION_SPEED: f64 = 1.0e3;

/// Generalized accelerations of the robot at one instant (see [`Sim::accelerations`]).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Accelerations {
    /// Acceleration of the trunk-frame origin, world frame (m/s^2).
    pub base_lin_acc_world: Vector3<f64>,
    /// Angular acceleration of the trunk, trunk frame (rad/s^2).
    pub base_ang_acc_body: Vector3<f64>,
    /// Joint accelerations, a1-model order (rad/s^2).
    pub qddot: [f64; NUM_JOINTS],
}

/// Where to put the robot on [`Sim::reset`].
#[derive(Clone, Debug, PartialEq)]
pub struct InitialState {
    /// Trunk-frame origin in the world (m).
    pub base_pos_world: Vector3<f64>,
    /// Trunk orientation, world from body.
    pub base_quat: UnitQuaternion<f64>,
    /// Linear velocity of the trunk origin, world frame (m/s).
    pub base_lin_vel_world: Vector3<f64>,
    /// Angular velocity of the trunk, body frame (rad/s).
    pub base_ang_vel_body: Vector3<f64>,
    /// Joint positions (rad).
    pub q: [f64; NUM_JOINTS],
    /// Joint velocities (rad/s).
    pub qdot: [f64; NUM_JOINTS],
}

impl InitialState {
    /// At rest, upright, trunk origin at `height_m` above the world origin, joints at `q`.
    pub fn at_rest(height_m: f64, q: [f64; NUM_JOINTS]) -> Self {
        Self {
            base_pos_world: Vector3::new(0.0, 0.0, height_m),
            base_quat: UnitQuaternion::identity(),
            base_lin_vel_world: Vector3::zeros(),
            base_ang_vel_body: Vector3::zeros(),
            q,
            qdot: [0.0; NUM_JOINTS],
        }
    }
}

/// The instability warnings of MuJoCo that end an episode.
const FATAL_WARNINGS: [mjtWarning; 3] = [
    mjtWarning::mjWARN_BADQPOS,
    mjtWarning::mjWARN_BADQVEL,
    mjtWarning::mjWARN_BADQACC,
];

/// A simulation instance. `Send`, so each thread can own one.
pub struct Sim {
    data: MjData<Arc<MjModel>>,
    layout: Arc<Layout>,
    foot_force_world: [Vector3<f64>; NUM_LEGS],
    warnings_seen: [i32; FATAL_WARNINGS.len()],
}

impl std::fmt::Debug for Sim {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Sim")
            .field("time_s", &self.time_s())
            .finish_non_exhaustive()
    }
}

impl Sim {
    pub(crate) fn new(model: Arc<MjModel>, layout: Arc<Layout>) -> Result<Self> {
        let mut data = MjData::try_new(model).map_err(|e| Error::Model {
            stage: "allocate data",
            message: e.to_string(),
        })?;
        data.forward();
        let mut sim = Self {
            data,
            layout,
            foot_force_world: [Vector3::zeros(); NUM_LEGS],
            warnings_seen: [0; FATAL_WARNINGS.len()],
        };
        sim.warnings_seen = sim.warning_counts();
        Ok(sim)
    }

    /// Simulation time (s).
    pub fn time_s(&self) -> f64 {
        self.data.time()
    }

    /// Places the robot, zeroes time, controls and warm-starts, and recomputes all derived
    /// quantities (positions, contacts) for the new state.
    ///
    /// # Errors
    /// [`Error::NonFiniteState`] if any input is NaN or infinite.
    pub fn reset(&mut self, init: &InitialState) -> Result<()> {
        let finite = |xs: &[f64]| xs.iter().all(|x| x.is_finite());
        let checks: [(&'static str, bool); 6] = [
            ("base_pos_world", finite(init.base_pos_world.as_slice())),
            ("base_quat", finite(init.base_quat.as_vector().as_slice())),
            (
                "base_lin_vel_world",
                finite(init.base_lin_vel_world.as_slice()),
            ),
            (
                "base_ang_vel_body",
                finite(init.base_ang_vel_body.as_slice()),
            ),
            ("q", finite(&init.q)),
            ("qdot", finite(&init.qdot)),
        ];
        if let Some((field, _)) = checks.iter().find(|(_, ok)| !ok) {
            return Err(Error::NonFiniteState { field });
        }
        self.data.reset();
        let l = self.layout.clone();
        {
            let qpos = self.data.qpos_mut();
            qpos[l.free_qpos..l.free_qpos + 3].copy_from_slice(init.base_pos_world.as_slice());
            let q = init.base_quat.quaternion();
            qpos[l.free_qpos + 3..l.free_qpos + 7].copy_from_slice(&[q.w, q.i, q.j, q.k]);
            for id in JointId::ALL {
                qpos[l.joint_qpos[id.index()]] = init.q[id.index()];
            }
        }
        {
            let qvel = self.data.qvel_mut();
            qvel[l.free_dof..l.free_dof + 3].copy_from_slice(init.base_lin_vel_world.as_slice());
            qvel[l.free_dof + 3..l.free_dof + 6].copy_from_slice(init.base_ang_vel_body.as_slice());
            for id in JointId::ALL {
                qvel[l.joint_dof[id.index()]] = init.qdot[id.index()];
            }
        }
        self.data.forward();
        self.foot_force_world = [Vector3::zeros(); NUM_LEGS];
        self.warnings_seen = self.warning_counts();
        Ok(())
    }

    /// The accelerations these joint torques (N m, a1-model order) produce at the current state,
    /// contacts, damping and friction included, without advancing time (MuJoCo's `mj_forward`;
    /// the torques stay set as the controls). For checks of other models of the robot against
    /// MuJoCo's, e.g. the planar jump model in flight.
    ///
    /// # Errors
    /// [`Error::NonFiniteTorque`] if a torque is not finite (nothing is computed).
    pub fn accelerations(&mut self, torque_nm: &[f64; NUM_JOINTS]) -> Result<Accelerations> {
        self.set_controls(torque_nm)?;
        self.data.forward();
        let l = &self.layout;
        let qacc = self.data.qacc();
        let v = |i: usize| Vector3::new(qacc[i], qacc[i + 1], qacc[i + 2]);
        Ok(Accelerations {
            base_lin_acc_world: v(l.free_dof),
            base_ang_acc_body: v(l.free_dof + 3),
            qddot: std::array::from_fn(|j| qacc[l.joint_dof[j]]),
        })
    }

    /// Applies the 12 joint torques (N m, a1-model order) for one time step and advances.
    ///
    /// The step is split as MuJoCo's `mj_step2` then `mj_step1`, so that after it the positions,
    /// velocities and contacts reported by [`Sim::state`] belong to the new state, at the cost of
    /// one plain `mj_step`. The torques are clipped to the URDF effort by the motors' `ctrlrange`
    /// (the motor-limits crate applies the real limits before this).
    ///
    /// # Errors
    /// [`Error::NonFiniteTorque`] (nothing is applied) or [`Error::Unstable`] when MuJoCo reports
    /// a bad position/velocity/acceleration or a velocity explodes; the state is then not usable
    /// and the caller should [`Sim::reset`].
    pub fn step(&mut self, torque_nm: &[f64; NUM_JOINTS]) -> Result<()> {
        self.set_controls(torque_nm)?;
        self.data.step2();
        self.foot_force_world = self.compute_foot_forces();
        self.data.step1();
        self.check_stability()
    }

    /// Sets the motors' controls to the torques, or fails (setting nothing) on a non-finite one.
    fn set_controls(&mut self, torque_nm: &[f64; NUM_JOINTS]) -> Result<()> {
        if let Some(id) = JointId::ALL
            .into_iter()
            .find(|id| !torque_nm[id.index()].is_finite())
        {
            return Err(Error::NonFiniteTorque {
                joint: id,
                value: torque_nm[id.index()],
            });
        }
        let ctrl = self.data.ctrl_mut();
        for id in JointId::ALL {
            ctrl[self.layout.actuator[id.index()]] = torque_nm[id.index()];
        }
        Ok(())
    }

    fn warning_counts(&self) -> [i32; FATAL_WARNINGS.len()] {
        let w = &self.data.ffi().warning;
        FATAL_WARNINGS.map(|k| w[k as usize].number)
    }

    fn check_stability(&mut self) -> Result<()> {
        let counts = self.warning_counts();
        for (i, kind) in FATAL_WARNINGS.iter().enumerate() {
            if counts[i] != self.warnings_seen[i] {
                self.warnings_seen = counts;
                return Err(Error::Unstable {
                    time_s: self.time_s(),
                    reason: format!("MuJoCo warning {kind:?} (MuJoCo reset the state)"),
                });
            }
        }
        let qvel = self.data.qvel();
        if let Some(v) = qvel
            .iter()
            .find(|v| !v.is_finite() || v.abs() > EXPLOSION_SPEED)
        {
            return Err(Error::Unstable {
                time_s: self.time_s(),
                reason: format!("generalized velocity {v} exceeds {EXPLOSION_SPEED}"),
            });
        }
        if !self.data.qpos().iter().all(|x| x.is_finite()) {
            return Err(Error::Unstable {
                time_s: self.time_s(),
                reason: "non-finite qpos".into(),
            });
        }
        Ok(())
    }

    /// Force on each foot from everything it touches, world frame, from the constraint forces
    /// of the step just solved.
    fn compute_foot_forces(&self) -> [Vector3<f64>; NUM_LEGS] {
        let mut out = [Vector3::zeros(); NUM_LEGS];
        for (i, c) in self.data.contact().iter().enumerate() {
            let Some(leg) = self.foot_of(c.geom[0], c.geom[1]) else {
                continue;
            };
            let Ok(f) = self.data.try_contact_force(i) else {
                continue;
            };
            // Rows of `frame` are the contact axes (normal first) in world coordinates; the force
            // acts on geom[1] from geom[0].
            let fr = &c.frame;
            let mut world = Vector3::zeros();
            for k in 0..3 {
                world += Vector3::new(fr[3 * k], fr[3 * k + 1], fr[3 * k + 2]) * f[k];
            }
            let on_foot = if c.geom[1] as usize == self.layout.foot_geom[leg] {
                world
            } else {
                -world
            };
            out[leg] += on_foot;
        }
        out
    }

    fn foot_of(&self, g0: i32, g1: i32) -> Option<usize> {
        self.layout
            .foot_geom
            .iter()
            .position(|&g| g as i32 == g0 || g as i32 == g1)
    }

    /// The robot's state now (see [`RobotState`]).
    pub fn state(&self) -> RobotState {
        let mut s = RobotState::default();
        self.read_state(&mut s);
        s
    }

    /// The joint velocities now, a1-model order (rad/s), without allocating.
    pub fn joint_velocities(&self) -> [f64; NUM_JOINTS] {
        let qvel = self.data.qvel();
        std::array::from_fn(|i| qvel[self.layout.joint_dof[i]])
    }

    /// Writes the robot's state into `out` without allocating.
    pub fn read_state(&self, out: &mut RobotState) {
        let l = &*self.layout;
        let qpos = self.data.qpos();
        let qvel = self.data.qvel();
        out.time_s = self.data.time();
        let b = l.free_qpos;
        out.base_pos_world = Vector3::new(qpos[b], qpos[b + 1], qpos[b + 2]);
        out.base_quat = UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(
            qpos[b + 3],
            qpos[b + 4],
            qpos[b + 5],
            qpos[b + 6],
        ));
        let d = l.free_dof;
        out.base_lin_vel_world = Vector3::new(qvel[d], qvel[d + 1], qvel[d + 2]);
        out.base_ang_vel_body = Vector3::new(qvel[d + 3], qvel[d + 4], qvel[d + 5]);
        for id in JointId::ALL {
            out.q[id.index()] = qpos[l.joint_qpos[id.index()]];
            out.qdot[id.index()] = qvel[l.joint_dof[id.index()]];
        }
        let site_xpos = self.data.site_xpos();
        for leg in Leg::ALL {
            let site = l.foot_site[leg.index()];
            let p = site_xpos[site];
            out.foot_pos_world[leg.index()] = Vector3::new(p[0], p[1], p[2]);
            // [angular; linear] in the world frame.
            let v = self.data.object_velocity(Obj::mjOBJ_SITE, site, false);
            out.foot_vel_world[leg.index()] = Vector3::new(v[3], v[4], v[5]);
        }
        out.foot_contact = [false; NUM_LEGS];
        for c in self.data.contact() {
            if let Some(leg) = self.foot_of(c.geom[0], c.geom[1]) {
                out.foot_contact[leg] = true;
            }
        }
        out.foot_force_world = self.foot_force_world;
    }

    /// World-frame translational Jacobian (3 x nv, row-major) of the foot site of `leg`
    /// (`mj_jacSite`), and the trunk's world rotation, for comparisons with a1-model.
    pub fn foot_jacobian_world(&self, leg: Leg) -> (Vec<f64>, Matrix3<f64>) {
        let site = self.layout.foot_site[leg.index()];
        let (jacp, _) = self.data.jac_site(true, false, site);
        let xmat = self.data.xmat()[self.layout.trunk_body];
        (jacp, Matrix3::from_row_slice(&xmat))
    }

    /// Number of generalized velocities of the model.
    pub fn nv(&self) -> usize {
        self.data.qvel().len()
    }

    /// Read-only access to the underlying MuJoCo data (escape hatch for advanced use).
    pub fn data(&self) -> &MjData<Arc<MjModel>> {
        &self.data
    }
}
