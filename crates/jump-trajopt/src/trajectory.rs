//! The trajectory file the env reads: 12 A1 joints, feet, body path, at 10 ms and 1 ms.
//!
//! # File format (JSON, `schema_version` 1)
//! ```text
//! {
//!   "schema_version": 1,
//!   "goal": {"x_m": 0.6, "z_m": 0.2},          trunk displacement to touchdown, platform height
//!   "status": "converged", "stats": {...},     solver outcome (iterations, violation_inf, ...)
//!   "peak_voltage_v": 21.5, "peak_power_w": 1700.0,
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
//! carries the later phase. The trunk pose is the trunk-frame origin.

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use a1_model::{JointId, Leg, Robot};

use crate::model::NQ;
use crate::replay::hermite;
use crate::solution::{PlanarKnot, Solution};
use crate::sqp::{SolveStats, SolveStatus};
use crate::transcription::{JumpGoal, Phase};

/// Schema version written and read by this build.
pub const SCHEMA_VERSION: u32 = 1;

/// Number of A1 joints in the file.
pub const NUM_JOINTS: usize = 12;

/// A1 joint names in Unitree order (`a1_model::JointId::ALL`, the order of every 12-vector in the
/// file; the names written to a file come from the robot's URDF, these are the A1 defaults).
pub const JOINT_NAMES: [&str; NUM_JOINTS] = [
    "FR_hip_joint",
    "FR_thigh_joint",
    "FR_calf_joint",
    "FL_hip_joint",
    "FL_thigh_joint",
    "FL_calf_joint",
    "RR_hip_joint",
    "RR_thigh_joint",
    "RR_calf_joint",
    "RL_hip_joint",
    "RL_thigh_joint",
    "RL_calf_joint",
];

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
    /// Joint names: the robot's, in [`JointId::ALL`] order ([`JOINT_NAMES`] for the A1);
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

fn sample_of(robot: &Robot, k: &PlanarKnot) -> Sample {
    let mut q = [0.0; NUM_JOINTS];
    let mut qd = [0.0; NUM_JOINTS];
    let mut tau = [0.0; NUM_JOINTS];
    let mut feet = [[0.0; 3]; 4];
    let mut feet_v = [[0.0; 3]; 4];
    for leg in 0..4 {
        // Unitree leg order FR, FL, RR, RL -> planar front (0) / rear (1)
        let planar = leg / 2;
        let (jt, jc) = (3 + 2 * planar, 4 + 2 * planar);
        q[3 * leg + 1] = k.q[jt];
        q[3 * leg + 2] = k.q[jc];
        qd[3 * leg + 1] = k.qd[jt];
        qd[3 * leg + 2] = k.qd[jc];
        tau[3 * leg + 1] = 0.5 * k.tau_nm[jt - 3];
        tau[3 * leg + 2] = 0.5 * k.tau_nm[jc - 3];
        let q_leg = [0.0, k.q[jt], k.q[jc]];
        let qd_leg = nalgebra::Vector3::new(0.0, k.qd[jt], k.qd[jc]);
        let a1_leg = Leg::ALL[leg];
        let (p, jac) = robot.foot_position_and_jacobian(a1_leg, &q_leg);
        let v = jac * qd_leg;
        if let Some(f) = k.force_n[planar] {
            tau[3 * leg] = hip_feedforward_nm(&jac, k.q[2], f);
        }
        feet[leg] = [p[0], p[1], p[2]];
        feet_v[leg] = [v[0], v[1], v[2]];
    }
    let contacts = k.phase.contacts();
    Sample {
        t: k.t_s,
        phase: k.phase,
        contact: [contacts[0], contacts[0], contacts[1], contacts[1]],
        q,
        qd,
        tau,
        feet,
        feet_v,
        trunk: [k.q[0], k.q[1], k.q[2], k.qd[0], k.qd[1], k.qd[2]],
    }
}

/// Contact forces of the front and rear planar foot (world x, z), N.
type Forces = [Option<[f64; 2]>; 2];

/// A planar foot's force inside one grid interval at fraction `s`: quadratic through the
/// Hermite-Simpson midpoint (as the transcription holds the forces), else linear; held at the
/// start value if the end value is unknown. `None` if the foot is not in contact there.
fn interpolate_force(
    a: Option<[f64; 2]>,
    mid: Option<[f64; 2]>,
    b: Option<[f64; 2]>,
    s: f64,
) -> Option<[f64; 2]> {
    let a = a?;
    Some(std::array::from_fn(|j| match (mid, b) {
        (Some(m), Some(b)) => {
            2.0 * (s - 0.5) * (s - 1.0) * a[j] - 4.0 * s * (s - 1.0) * m[j]
                + 2.0 * s * (s - 0.5) * b[j]
        }
        (None, Some(b)) => a[j] + s * (b[j] - a[j]),
        _ => a[j],
    }))
}

/// Feed-forward torque of one hip abduction motor in contact (N m): the planar model has no
/// abduction joint, but each foot sits `thigh_origin_m.y` (0.0838 m on the A1) beside the hip's
/// axis, so the planned ground force (half the planar foot's, world x and z) has a moment about
/// it. Without this torque the hip's PD has to be deflected to make it, and the left and right
/// feet then squeeze the ground sideways (about 0.3 f_z each), using up friction the plan
/// counted on for push-off. `tau = -(J^T f)_hip` with `J` the leg's trunk-frame foot Jacobian
/// at hip angle 0 and `f` rotated into the trunk frame by the planned pitch.
fn hip_feedforward_nm(jac: &nalgebra::Matrix3<f64>, pitch_rad: f64, pair_force_n: [f64; 2]) -> f64 {
    let world_from_trunk = nalgebra::Rotation3::from_euler_angles(0.0, pitch_rad, 0.0);
    let f_world = nalgebra::Vector3::new(0.5 * pair_force_n[0], 0.0, 0.5 * pair_force_n[1]);
    let f_trunk = world_from_trunk.transpose() * f_world;
    -jac.column(0).dot(&f_trunk)
}

struct Sample {
    t: f64,
    phase: Phase,
    contact: [bool; 4],
    q: [f64; NUM_JOINTS],
    qd: [f64; NUM_JOINTS],
    tau: [f64; NUM_JOINTS],
    feet: [[f64; 3]; 4],
    feet_v: [[f64; 3]; 4],
    trunk: [f64; 6],
}

fn collect(dt_s: f64, samples: &[Sample]) -> Samples {
    Samples {
        dt_s,
        t_s: samples.iter().map(|s| s.t).collect(),
        phase: samples.iter().map(|s| s.phase).collect(),
        contact: samples.iter().map(|s| s.contact).collect(),
        q_rad: samples.iter().map(|s| s.q).collect(),
        qd_rad_s: samples.iter().map(|s| s.qd).collect(),
        tau_nm: samples.iter().map(|s| s.tau).collect(),
        foot_pos_trunk_m: samples.iter().map(|s| s.feet).collect(),
        foot_vel_trunk_m_s: samples.iter().map(|s| s.feet_v).collect(),
        trunk: samples.iter().map(|s| s.trunk).collect(),
    }
}

fn lerp<const N: usize>(a: &[f64; N], b: &[f64; N], s: f64) -> [f64; N] {
    std::array::from_fn(|i| a[i] + s * (b[i] - a[i]))
}

impl JumpTrajectory {
    /// Build the file contents from a solution, interpolating to `fine_dt_s` (1 ms in the paper).
    ///
    /// # Errors
    /// [`Error::InvalidSetting`] if `fine_dt_s` does not divide the grid step.
    /// Joint order and foot kinematics come from `robot` (`a1_model::Robot::a1()` for the A1): hip
    /// angles 0, left legs equal to the right ones, torques split equally.
    pub fn from_solution(robot: &Robot, sol: &Solution, fine_dt_s: f64) -> Result<Self> {
        // unique grid times (at a switch keep the later phase's copy), each with the
        // Hermite-Simpson midpoint knot that follows it, if any
        // `end_force[i]`: the contact forces at knot i as the interval that ends there sees them
        // (at a switch, the earlier phase's copy)
        let mut knots: Vec<&PlanarKnot> = Vec::with_capacity(sol.knots.len());
        let mut mids: Vec<Option<&PlanarKnot>> = Vec::with_capacity(sol.knots.len());
        let mut end_force: Vec<Forces> = Vec::with_capacity(sol.knots.len());
        for k in &sol.knots {
            if k.midpoint {
                if let Some(m) = mids.last_mut() {
                    *m = Some(k);
                }
                continue;
            }
            let mut seen_from_before = k.force_n;
            if let Some(last) = knots.last()
                && (last.t_s - k.t_s).abs() < 1e-9
            {
                seen_from_before = last.force_n;
                knots.pop();
                mids.pop();
                end_force.pop();
            }
            knots.push(k);
            mids.push(None);
            end_force.push(seen_from_before);
        }
        let coarse: Vec<Sample> = knots.iter().map(|k| sample_of(robot, k)).collect();
        let dt = if knots.len() > 1 {
            knots[1].t_s - knots[0].t_s
        } else {
            0.0
        };
        let ratio = (dt / fine_dt_s).round();
        if fine_dt_s.is_nan()
            || fine_dt_s <= 0.0
            || ratio < 1.0
            || (ratio * fine_dt_s - dt).abs() > 1e-9
        {
            return Err(Error::InvalidSetting {
                name: "fine_dt_s",
                value: fine_dt_s,
                reason: "must divide the optimization grid step",
            });
        }
        let sub = ratio as usize;
        let mut fine = Vec::with_capacity((coarse.len() - 1) * sub + 1);
        for (i, (w, mid)) in knots.windows(2).zip(&mids).enumerate() {
            let (a, b) = (w[0], w[1]);
            let b_force = &end_force[i + 1];
            let span = b.t_s - a.t_s;
            for i in 0..sub {
                let s = i as f64 / sub as f64;
                // q and qd as cubic Hermite polynomials of the interval (from q, qd and qd,
                // qdd at its ends), the torque as the transcription assumes it: quadratic through
                // the Hermite-Simpson midpoint, else linear
                let tau_nm = std::array::from_fn(|j| match mid {
                    Some(m) => {
                        2.0 * (s - 0.5) * (s - 1.0) * a.tau_nm[j]
                            - 4.0 * s * (s - 1.0) * m.tau_nm[j]
                            + 2.0 * s * (s - 0.5) * b.tau_nm[j]
                    }
                    None => a.tau_nm[j] + s * (b.tau_nm[j] - a.tau_nm[j]),
                });
                let k = PlanarKnot {
                    t_s: a.t_s + s * span,
                    phase: a.phase,
                    midpoint: false,
                    q: std::array::from_fn(|j| hermite(a.q[j], a.qd[j], b.q[j], b.qd[j], span, s)),
                    qd: std::array::from_fn(|j| {
                        hermite(a.qd[j], a.qdd[j], b.qd[j], b.qdd[j], span, s)
                    }),
                    qdd: lerp(&a.qdd, &b.qdd, s),
                    tau_nm,
                    force_n: std::array::from_fn(|p| {
                        interpolate_force(
                            a.force_n[p],
                            mid.and_then(|m| m.force_n[p]),
                            b_force[p],
                            s,
                        )
                    }),
                };
                fine.push(sample_of(robot, &k));
            }
        }
        if let Some(last) = coarse.last() {
            fine.push(Sample {
                ..clone_sample(last)
            });
        }
        let t_end = knots.last().map_or(0.0, |k| k.t_s);
        let end_dc = sol
            .knots
            .iter()
            .filter(|k| k.phase == Phase::DoubleContact)
            .map(|k| k.t_s)
            .fold(0.0, f64::max);
        let end_rc = sol
            .knots
            .iter()
            .filter(|k| k.phase == Phase::RearContact)
            .map(|k| k.t_s)
            .fold(0.0, f64::max);
        let first = &sol.knots[0];
        let last = &sol.knots[sol.knots.len() - 1];
        Ok(Self {
            schema_version: SCHEMA_VERSION,
            goal: sol.goal,
            status: sol.status,
            stats: sol.stats.clone(),
            peak_voltage_v: sol.peak_voltage_v,
            peak_power_w: sol.peak_power_w,
            joint_names: JointId::ALL
                .iter()
                .map(|&id| robot.joint(id).name.clone())
                .collect(),
            phase_end_s: [end_dc, end_rc, t_end],
            initial_trunk: [first.q[0], first.q[1], first.q[2]],
            landing_trunk: [last.q[0], last.q[1], last.q[2]],
            coarse: collect(dt, &coarse),
            fine: collect(fine_dt_s, &fine),
        })
    }

    /// Write as JSON, atomically (a temporary file beside `path`, then a rename).
    ///
    /// # Errors
    /// [`Error::Io`] / [`Error::Json`].
    pub fn save(&self, path: impl AsRef<Path>) -> Result<()> {
        let path = path.as_ref();
        let text = serde_json::to_string(self).map_err(|source| Error::Json {
            path: path.to_path_buf(),
            source,
        })?;
        // atomically: a stopped `jumpctl trajopt --all` never leaves half a file in the library
        atomic_file::write_atomic(path, text.as_bytes()).map_err(|source| Error::Io {
            path: path.to_path_buf(),
            source,
        })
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
        let text = std::fs::read_to_string(path).map_err(|source| Error::Io {
            path: path.to_path_buf(),
            source,
        })?;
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

    /// Checks the file against the robot it is used with: `joint_names` must be `robot`'s
    /// joints in [`JointId::ALL`] order (another robot's names or a permuted order are refused,
    /// since every 12-vector of the file is read in that order), and every joint angle of
    /// `coarse` and `fine` must lie inside the robot's limits widened by
    /// [`JOINT_LIMIT_TOLERANCE_RAD`]. `context` names the file in errors.
    ///
    /// # Errors
    /// [`Error::JointNames`] naming the first wrong entry, [`Error::JointOutOfLimits`] naming
    /// the samples' field, the sample and the joint.
    pub fn check_robot(&self, robot: &Robot, context: &str) -> Result<()> {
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
    pub fn initial_planar_q(&self) -> [f64; NQ] {
        let q = &self.coarse.q_rad[0];
        let tr = &self.coarse.trunk[0];
        [tr[0], tr[1], tr[2], q[1], q[2], q[7], q[8]]
    }
}

fn clone_sample(s: &Sample) -> Sample {
    Sample {
        t: s.t,
        phase: s.phase,
        contact: s.contact,
        q: s.q,
        qd: s.qd,
        tau: s.tau,
        feet: s.feet,
        feet_v: s.feet_v,
        trunk: s.trunk,
    }
}
