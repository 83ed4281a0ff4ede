//! The trajectory file the env reads: a robot's 12 joints, feet, body path, at 10 ms and 1 ms.
//!
//! # File format (JSON, `schema_version` 1)
//! ```text
//! {
//!   "schema_version": 1,
//!   "robot": "a1",                             optional: the robot it was planned for (refused
//!                                              for a robot of another name)
//!   "goal": {"x_m": 0.6, "z_m": 0.2},          trunk displacement to touchdown, platform height
//!   "status": "converged", "stats": {...},     solver outcome (iterations, violation_inf, ...)
//!   "peak_voltage_v": 21.5, "peak_power_w": 1700.0,
//!   "planned_with": {...},                     optional: the motor limits and platform margin
//!                                              the optimizer planned with (PlanLimits)
//!   "joint_names": [12 names],                 Unitree order FR, FL, RR, RL x (hip, thigh, calf)
//!   "phase_end_s": [0.5, 0.8, 1.2],            end of double contact, rear contact, flight
//!   "initial_trunk": [x, z, pitch], "landing_trunk": [x, z, pitch],   m, m, rad (world)
//!   "coarse": Samples,                          the 10 ms grid (121 samples)
//!   "fine": Samples                             interpolated to 1 ms (1201 samples): q, qd cubic
//!                                              Hermite per interval, torque quadratic through the
//!                                              Hermite-Simpson midpoint (linear for trapezoidal)
//! }
//! Samples = {
//!   "dt_s": 0.01,
//!   "t_s": [N],
//!   "phase": [N] of "double-contact" | "rear-contact" | "flight",
//!   "contact": [N][4] bools per leg (FR, FL, RR, RL),
//!   "q_rad": [N][12], "qd_rad_s": [N][12],
//!   "tau_nm": [N][12]                           feed-forward torque per motor: thigh and calf
//!                                              planar / 2; hips in contact the abduction torque
//!                                              that balances the planned ground force (0 in
//!                                              flight; files written before 2026-12-17 have 0)
//!   "foot_pos_trunk_m": [N][4][3]               foot-sphere centre in the trunk frame (x fwd, y left, z up)
//!   "foot_vel_trunk_m_s": [N][4][3]             its velocity relative to the trunk (J_leg(q) qd)
//!   "trunk": [N][6]                             world x, z, pitch, xd, zd, pitch rate (m, rad, m/s, rad/s)
//! }
//! ```
//! Conventions: hip angles are 0, left = right, planar torques split equally between the left and
//! right motors; pitch positive = nose down (rotation about +y). At a phase switch the sample
//! carries the later phase. The trunk pose is the trunk-frame origin. jump-trajopt writes the
//! files (`Solution::to_trajectory`); jump-env, model-gap and `jumpctl render` read them.

use std::path::Path;

use a1_model::{JointId, NUM_JOINTS, Robot};
use motor_limits::MotorParams;
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result, read_text, write_atomic};

/// What the errors call a trajectory file.
const WHAT: &str = "trajectory file";

/// Schema version written and read by this build.
pub const SCHEMA_VERSION: u32 = 1;

/// A jump target: trunk displacement from the initial crouch to touchdown.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JumpGoal {
    /// Forward distance, m.
    pub x_m: f64,
    /// Height of the landing platform above the take-off ground, m.
    pub z_m: f64,
}

/// Contact phase of the planned jump.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Phase {
    /// Both feet on the ground.
    DoubleContact,
    /// Rear foot only.
    RearContact,
    /// No contact.
    Flight,
}

impl Phase {
    /// The three phases in the order a jump runs them.
    pub const ALL: [Phase; 3] = [Phase::DoubleContact, Phase::RearContact, Phase::Flight];

    /// Feet in contact (front, rear).
    pub fn contacts(self) -> [bool; 2] {
        match self {
            Phase::DoubleContact => [true, true],
            Phase::RearContact => [false, true],
            Phase::Flight => [false, false],
        }
    }
}

/// Why the solver stopped.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
#[non_exhaustive]
pub enum SolveStatus {
    /// Constraint violation below `violation_tol` and step below `step_tol`.
    Converged,
    /// The iteration limit was reached first.
    MaxIterations,
    /// A linearization was infeasible and the violation could not be reduced: the goal is most
    /// likely not reachable with these limits.
    Infeasible,
    /// The line search found no acceptable step (or the QP solver failed numerically).
    Stalled,
}

/// Per-solve statistics.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SolveStats {
    /// SQP iterations performed.
    pub iterations: usize,
    /// Interior-point iterations of all QPs.
    pub qp_iterations: u64,
    /// Max-norm (infinity norm) of the constraint violation at the returned point, in the rows'
    /// natural units (N and N m for dynamics rows, m/s for contact, m for clearance, V, W, rad,
    /// rad/s for the integration rows).
    pub violation_inf: f64,
    /// Cost at the returned point.
    pub cost: f64,
    /// Wall-clock time of the solve, s.
    pub solve_time_s: f64,
    /// Where the time went, s (sums over the iterations).
    #[serde(default)]
    pub timing: SolveTiming,
}

/// Wall-clock time per section of a solve, s.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SolveTiming {
    /// Constraint values and exact Jacobians (dual numbers).
    pub jacobian_s: f64,
    /// Lagrangian Hessian blocks and their convexification.
    pub hessian_s: f64,
    /// QP assembly and clarabel solves (including second-order corrections).
    pub qp_s: f64,
    /// Merit evaluations of the line search (constraint values only).
    pub line_search_s: f64,
}

/// The motor limits and the platform margin a trajectory was planned with.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PlanLimits {
    /// Motor and battery constants of the voltage and power constraints (torque limit, battery
    /// voltage and power, ...).
    pub motor: MotorParams,
    /// Whether the motor voltage constraint `|alpha tau + beta qd| <= V_bat` was enforced.
    pub voltage_limit: bool,
    /// Whether the total battery power `<= P_bat` was enforced.
    pub power_limit: bool,
    /// The landing platform's edge lay this far behind the rear foot's landing point, m.
    pub platform_margin_m: f64,
}

/// Time series of a trajectory at one sampling step.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Samples {
    /// Sampling step, s.
    pub dt_s: f64,
    /// Sample times, s.
    pub t_s: Vec<f64>,
    /// Contact phase per sample.
    pub phase: Vec<Phase>,
    /// Feet in contact per sample (FR, FL, RR, RL).
    pub contact: Vec<[bool; 4]>,
    /// Joint angles, rad, Unitree order.
    pub q_rad: Vec<[f64; NUM_JOINTS]>,
    /// Joint speeds, rad/s.
    pub qd_rad_s: Vec<[f64; NUM_JOINTS]>,
    /// Feed-forward motor torques, N m.
    pub tau_nm: Vec<[f64; NUM_JOINTS]>,
    /// Foot positions in the trunk frame, m (FR, FL, RR, RL).
    pub foot_pos_trunk_m: Vec<[[f64; 3]; 4]>,
    /// Foot velocities relative to the trunk, in the trunk frame, m/s.
    pub foot_vel_trunk_m_s: Vec<[[f64; 3]; 4]>,
    /// Trunk world x, z, pitch, xd, zd, pitch rate.
    pub trunk: Vec<[f64; 6]>,
}

impl Samples {
    /// Number of samples.
    pub fn len(&self) -> usize {
        self.t_s.len()
    }

    /// True if there are no samples.
    pub fn is_empty(&self) -> bool {
        self.t_s.is_empty()
    }

    fn check(&self, context: &str, name: &str) -> Result<()> {
        let n = self.t_s.len();
        let lens = [
            ("phase", self.phase.len()),
            ("contact", self.contact.len()),
            ("q_rad", self.q_rad.len()),
            ("qd_rad_s", self.qd_rad_s.len()),
            ("tau_nm", self.tau_nm.len()),
            ("foot_pos_trunk_m", self.foot_pos_trunk_m.len()),
            ("foot_vel_trunk_m_s", self.foot_vel_trunk_m_s.len()),
            ("trunk", self.trunk.len()),
        ];
        if n < 2 {
            return Err(Error::ShapeMismatch {
                context: context.into(),
                field: format!("{name}.t_s"),
                expected: 2,
                got: n,
            });
        }
        for (field, got) in lens {
            if got != n {
                return Err(Error::ShapeMismatch {
                    context: context.into(),
                    field: format!("{name}.{field}"),
                    expected: n,
                    got,
                });
            }
        }
        let finite = self.t_s.iter().all(|v| v.is_finite())
            && self.q_rad.iter().flatten().all(|v| v.is_finite())
            && self.qd_rad_s.iter().flatten().all(|v| v.is_finite())
            && self.tau_nm.iter().flatten().all(|v| v.is_finite())
            && self.trunk.iter().flatten().all(|v| v.is_finite())
            && self
                .foot_pos_trunk_m
                .iter()
                .flatten()
                .flatten()
                .all(|v| v.is_finite())
            && self
                .foot_vel_trunk_m_s
                .iter()
                .flatten()
                .flatten()
                .all(|v| v.is_finite());
        if !finite {
            return Err(Error::NonFinite {
                context: context.into(),
                field: name.into(),
            });
        }
        for (index, w) in self.t_s.windows(2).enumerate() {
            if w[1] <= w[0] {
                return Err(Error::NonIncreasingTime {
                    context: context.into(),
                    field: name.into(),
                    index: index + 1,
                    t_s: w[1],
                    previous_s: w[0],
                });
            }
        }
        Ok(())
    }

    /// Every joint angle inside `robot`'s limits widened by [`JOINT_LIMIT_TOLERANCE_RAD`].
    fn check_limits(&self, robot: &Robot, context: &str, name: &str) -> Result<()> {
        for (sample, q) in self.q_rad.iter().enumerate() {
            for (&id, &value_rad) in JointId::ALL.iter().zip(q) {
                let j = robot.joint(id);
                if value_rad < j.lower_rad - JOINT_LIMIT_TOLERANCE_RAD
                    || value_rad > j.upper_rad + JOINT_LIMIT_TOLERANCE_RAD
                {
                    return Err(Error::JointOutOfLimits {
                        context: context.into(),
                        field: name.into(),
                        sample,
                        joint: j.name.clone(),
                        value_rad,
                        lower_rad: j.lower_rad,
                        upper_rad: j.upper_rad,
                        tolerance_rad: JOINT_LIMIT_TOLERANCE_RAD,
                    });
                }
            }
        }
        Ok(())
    }
}

/// How far (rad) a trajectory's joint angle may lie outside the robot's joint limits before
/// [`JumpTrajectory::check_robot`] refuses it: room for the interpolation of the `fine` samples
/// between limit-respecting knots, far below the error of an angle written in degrees.
pub const JOINT_LIMIT_TOLERANCE_RAD: f64 = 0.1;

/// A jump trajectory as stored under `assets/trajectories/`.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct JumpTrajectory {
    /// Always [`SCHEMA_VERSION`] when written by this build.
    pub schema_version: u32,
    /// The target.
    pub goal: JumpGoal,
    /// Solver outcome.
    pub status: SolveStatus,
    /// Solver statistics.
    pub stats: SolveStats,
    /// Peak motor voltage demand, V.
    pub peak_voltage_v: f64,
    /// Peak total electrical power, W.
    pub peak_power_w: f64,
    /// The motor limits and platform margin the optimizer planned with (`None` when the file
    /// does not record them).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub planned_with: Option<PlanLimits>,
    /// The robot the jump was planned for (its `robot.toml` name, the URDF's `<robot name>`);
    /// [`Self::check_robot`] refuses the file for a robot of another name. `None` in files that
    /// do not record it: those are checked by joint names and limits only.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub robot: Option<String>,
    /// Joint names: the robot's, in [`JointId::ALL`] order ([`a1_model::JOINT_NAMES`] for the A1);
    /// checked by [`Self::check_robot`].
    pub joint_names: Vec<String>,
    /// End times of the three phases, s.
    pub phase_end_s: [f64; 3],
    /// Trunk world (x, z, pitch) at the start, m, m, rad.
    pub initial_trunk: [f64; 3],
    /// Trunk world (x, z, pitch) at touchdown.
    pub landing_trunk: [f64; 3],
    /// The optimization grid.
    pub coarse: Samples,
    /// `coarse` interpolated to `fine.dt_s` (cubic Hermite states, quadratic/linear torque).
    pub fine: Samples,
}

impl JumpTrajectory {
    /// Write as JSON, atomically (a temporary file beside `path`, then a rename).
    ///
    /// # Errors
    /// [`Error::Io`] / [`Error::Json`].
    pub fn save(&self, path: impl AsRef<Path>) -> Result<()> {
        let path = path.as_ref();
        let text = serde_json::to_string(self).map_err(|source| Error::Json {
            what: WHAT,
            path: path.to_path_buf(),
            source,
        })?;
        // atomically: a stopped `jumpctl trajopt --all` never leaves half a file in the library
        write_atomic(WHAT, path, text.as_bytes())
    }

    /// Read and check a trajectory file.
    ///
    /// # Errors
    /// [`Error::Io`], [`Error::Json`], [`Error::UnknownSchemaVersion`] (checked before the rest is
    /// parsed), [`Error::ShapeMismatch`] (series of unequal length, wrong joint count),
    /// [`Error::NonFinite`] or [`Error::NonIncreasingTime`]. What depends on the robot (joint
    /// names, joint limits) is checked by [`Self::check_robot`].
    pub fn load(path: impl AsRef<Path>) -> Result<Self> {
        let path = path.as_ref();
        let text = read_text(WHAT, path)?;
        Self::from_json_str(&text, path)
    }

    /// Parse and check the JSON text of a trajectory file (`path` is only used in errors).
    ///
    /// # Errors
    /// As [`Self::load`], without the I/O error.
    pub fn from_json_str(text: &str, path: &Path) -> Result<Self> {
        #[derive(Deserialize)]
        struct Version {
            schema_version: u32,
        }
        let json = |source| Error::Json {
            what: WHAT,
            path: path.to_path_buf(),
            source,
        };
        let v: Version = serde_json::from_str(text).map_err(json)?;
        if v.schema_version != SCHEMA_VERSION {
            return Err(Error::UnknownSchemaVersion {
                path: path.to_path_buf(),
                found: v.schema_version,
                supported: SCHEMA_VERSION,
            });
        }
        let t: Self = serde_json::from_str(text).map_err(json)?;
        let ctx = path.display().to_string();
        if t.joint_names.len() != NUM_JOINTS {
            return Err(Error::ShapeMismatch {
                context: ctx,
                field: "joint_names".into(),
                expected: NUM_JOINTS,
                got: t.joint_names.len(),
            });
        }
        t.coarse.check(&ctx, "coarse")?;
        t.fine.check(&ctx, "fine")?;
        Ok(t)
    }

    /// Checks the file against the robot it is used with: the recorded `robot` (if any) must
    /// be `robot`'s name, `joint_names` must be `robot`'s
    /// joints in [`JointId::ALL`] order (another robot's names or a permuted order are refused,
    /// since every 12-vector of the file is read in that order), and every joint angle of
    /// `coarse` and `fine` must lie inside the robot's limits widened by
    /// [`JOINT_LIMIT_TOLERANCE_RAD`]. `context` names the file in errors.
    ///
    /// # Errors
    /// [`Error::OtherRobot`] naming both robots, [`Error::JointNames`] naming the first wrong
    /// entry, [`Error::JointOutOfLimits`] naming
    /// the samples' field, the sample and the joint.
    pub fn check_robot(&self, robot: &Robot, context: &str) -> Result<()> {
        if let Some(planned_for) = &self.robot
            && planned_for != robot.name()
        {
            return Err(Error::OtherRobot {
                what: "trajectory",
                context: context.into(),
                recorded: planned_for.clone(),
                robot: robot.name().to_owned(),
            });
        }
        for (index, (found, &id)) in self.joint_names.iter().zip(&JointId::ALL).enumerate() {
            let expected = &robot.joint(id).name;
            if found == expected {
                continue;
            }
            let reason = match robot.joint_id(found) {
                Some(other) => format!(
                    "the order is permuted (`{found}` is the robot's joint {})",
                    other.index()
                ),
                None => format!("`{found}` is not a joint of robot `{}`", robot.name()),
            };
            return Err(Error::JointNames {
                context: context.into(),
                index,
                found: found.clone(),
                expected: expected.clone(),
                reason,
            });
        }
        self.coarse.check_limits(robot, context, "coarse")?;
        self.fine.check_limits(robot, context, "fine")
    }

    /// The planar state at the first sample: `[x, z, pitch, thigh_F, calf_F, thigh_R, calf_R]`.
    pub fn initial_planar_q(&self) -> [f64; 7] {
        let q = &self.coarse.q_rad[0];
        let tr = &self.coarse.trunk[0];
        [tr[0], tr[1], tr[2], q[1], q[2], q[7], q[8]]
    }
}
