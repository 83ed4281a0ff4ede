//! Building the trajectory file ([`JumpTrajectory`], the format of jump-data) from a solution:
//! the planar knots mapped onto the 12 A1 joints and feet, and interpolated to the 1 ms grid the
//! env tracks.

use a1_model::{JointId, Leg, NUM_JOINTS, Robot};
use jump_data::{JumpTrajectory, Phase, SCHEMA_VERSION, Samples};

use crate::error::{Error, Result};
use crate::replay::hermite;
use crate::solution::{PlanarKnot, Solution};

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

impl Solution {
    /// The trajectory file of this solution, interpolated to `fine_dt_s` (1 ms in the paper),
    /// with the motor limits and platform margin it was planned with. Joint order and foot
    /// kinematics come from `robot` (`a1_model::Robot::a1()` for the A1): hip angles 0, left
    /// legs equal to the right ones, torques split equally.
    ///
    /// # Errors
    /// [`Error::InvalidSetting`] if `fine_dt_s` does not divide the grid step.
    pub fn to_trajectory(&self, robot: &Robot, fine_dt_s: f64) -> Result<JumpTrajectory> {
        let sol = self;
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
        Ok(JumpTrajectory {
            schema_version: SCHEMA_VERSION,
            goal: sol.goal,
            status: sol.status,
            stats: sol.stats.clone(),
            peak_voltage_v: sol.peak_voltage_v,
            peak_power_w: sol.peak_power_w,
            planned_with: Some(sol.planned_with),
            robot: Some(robot.name().to_owned()),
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
