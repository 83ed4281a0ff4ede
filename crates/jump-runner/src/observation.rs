//! The observation: the robot's state at the episode start, the goal state, and the last 10
//! states at 50 Hz (paper Section III-B), each state a fixed list of fields, normalized by fixed
//! documented constants (not running statistics, so a saved policy needs nothing else).
//!
//! | field | length | frame | scale (value is multiplied by it) |
//! |---|---|---|---|
//! | `base_pos` | 3 | world, relative to the episode's start x | 1 /m |
//! | `base_quat` | 4 | world <- body, (w, x, y, z), w >= 0 | 1 |
//! | `base_lin_vel` | 3 | world | 1/3 s/m |
//! | `base_ang_vel` | 3 | body | 1/10 s/rad |
//! | `q` | 12 | joint order of a1-model | 1 /rad |
//! | `qdot` | 12 | | 1/20 s/rad |
//! | `foot_pos` | 12 | trunk frame, relative to the trunk origin | 5 /m |
//! | `foot_vel` | 12 | trunk axes, relative to the trunk origin's velocity | 1/5 s/m |
//! | `foot_contact` | 4 | | 1 (0 or 1) |
//!
//! One state is [`STATE_DIM`] = 65 numbers; the observation is `[start, goal, h_{t-9}, ..., h_t]`,
//! [`OBSERVATION_DIM`] = 12 x 65 = 780. The goal state is the reference's final pose at rest with
//! its landing joint angles, feet from forward kinematics and all contacts on.

use a1_model::{Leg, NUM_JOINTS, NUM_LEGS, PlanarPose, Robot, RobotState};
use nalgebra::{UnitQuaternion, Vector3};

/// One field of a state: its name, length and normalization scale.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Field {
    /// Field name, as in the module table.
    pub name: &'static str,
    /// Number of values.
    pub len: usize,
    /// Multiplier applied to the raw value.
    pub scale: f64,
}

/// The fields of one state, in order.
pub const STATE_FIELDS: [Field; 9] = [
    Field {
        name: "base_pos",
        len: 3,
        scale: 1.0,
    },
    Field {
        name: "base_quat",
        len: 4,
        scale: 1.0,
    },
    Field {
        name: "base_lin_vel",
        len: 3,
        scale: 1.0 / 3.0,
    },
    Field {
        name: "base_ang_vel",
        len: 3,
        scale: 0.1,
    },
    Field {
        name: "q",
        len: NUM_JOINTS,
        scale: 1.0,
    },
    Field {
        name: "qdot",
        len: NUM_JOINTS,
        scale: 1.0 / 20.0,
    },
    Field {
        name: "foot_pos",
        len: 3 * NUM_LEGS,
        scale: 5.0,
    },
    Field {
        name: "foot_vel",
        len: 3 * NUM_LEGS,
        scale: 0.2,
    },
    Field {
        name: "foot_contact",
        len: NUM_LEGS,
        scale: 1.0,
    },
];

/// Length of one state.
pub const STATE_DIM: usize = 65;
/// Number of history states (10 at 50 Hz = 0.2 s).
pub const HISTORY_LEN: usize = 10;
/// Length of the observation: start + goal + history.
pub const OBSERVATION_DIM: usize = (2 + HISTORY_LEN) * STATE_DIM;

/// Offset of `field` inside one state.
pub fn field_offset(name: &str) -> Option<usize> {
    let mut off = 0;
    for f in STATE_FIELDS {
        if f.name == name {
            return Some(off);
        }
        off += f.len;
    }
    None
}

/// Raw (unnormalized) values of one state, before scaling.
#[derive(Clone, Copy, Debug, PartialEq)]
#[allow(missing_docs)]
pub struct StateValues {
    pub base_pos: Vector3<f64>,
    pub base_quat: UnitQuaternion<f64>,
    pub base_lin_vel: Vector3<f64>,
    pub base_ang_vel: Vector3<f64>,
    pub q: [f64; NUM_JOINTS],
    pub qdot: [f64; NUM_JOINTS],
    pub foot_pos: [Vector3<f64>; NUM_LEGS],
    pub foot_vel: [Vector3<f64>; NUM_LEGS],
    pub foot_contact: [bool; NUM_LEGS],
}

impl StateValues {
    /// From a measured state; `x0` is the episode's start x.
    pub fn from_state(s: &RobotState, x0: f64) -> Self {
        let r_inv = s.base_quat.inverse();
        Self {
            base_pos: s.base_pos_world - Vector3::new(x0, 0.0, 0.0),
            base_quat: s.base_quat,
            base_lin_vel: s.base_lin_vel_world,
            base_ang_vel: s.base_ang_vel_body,
            q: s.q,
            qdot: s.qdot,
            foot_pos: std::array::from_fn(|l| r_inv * (s.foot_pos_world[l] - s.base_pos_world)),
            foot_vel: std::array::from_fn(|l| r_inv * (s.foot_vel_world[l] - s.base_lin_vel_world)),
            foot_contact: s.foot_contact,
        }
    }

    /// The goal: `pose` at rest, joints at `q`, feet from forward kinematics, all in contact.
    pub fn goal(robot: &Robot, pose: &PlanarPose, x0: f64, q: &[f64; NUM_JOINTS]) -> Self {
        Self {
            base_pos: Vector3::new(pose.x_m - x0, 0.0, pose.z_m),
            base_quat: UnitQuaternion::from_euler_angles(0.0, pose.pitch_rad, 0.0),
            base_lin_vel: Vector3::zeros(),
            base_ang_vel: Vector3::zeros(),
            q: *q,
            qdot: [0.0; NUM_JOINTS],
            foot_pos: Leg::ALL.map(|leg| robot.foot_position(leg, &leg.of(q))),
            foot_vel: [Vector3::zeros(); NUM_LEGS],
            foot_contact: [true; NUM_LEGS],
        }
    }

    /// Writes the normalized state into `out` (`STATE_DIM` values).
    pub fn write(&self, out: &mut [f64]) {
        debug_assert_eq!(out.len(), STATE_DIM);
        let mut quat = *self.base_quat.quaternion();
        if quat.w < 0.0 {
            quat = -quat;
        }
        let mut i = 0;
        let mut put = |v: f64, scale: f64| {
            out[i] = v * scale;
            i += 1;
        };
        let [p, qt, lv, av, qf, qd, fp, fv, fc] = STATE_FIELDS.map(|f| f.scale);
        self.base_pos.iter().for_each(|&v| put(v, p));
        [quat.w, quat.i, quat.j, quat.k]
            .iter()
            .for_each(|&v| put(v, qt));
        self.base_lin_vel.iter().for_each(|&v| put(v, lv));
        self.base_ang_vel.iter().for_each(|&v| put(v, av));
        self.q.iter().for_each(|&v| put(v, qf));
        self.qdot.iter().for_each(|&v| put(v, qd));
        self.foot_pos
            .iter()
            .flat_map(|v| v.iter())
            .for_each(|&v| put(v, fp));
        self.foot_vel
            .iter()
            .flat_map(|v| v.iter())
            .for_each(|&v| put(v, fv));
        self.foot_contact
            .iter()
            .for_each(|&c| put(if c { 1.0 } else { 0.0 }, fc));
    }
}

/// The observation of one run, kept without allocation: the normalized start and goal states
/// and the last [`HISTORY_LEN`] states at the policy's rate (initially all the start state).
#[derive(Clone, Debug, PartialEq)]
pub struct Observation {
    x0: f64,
    start: [f64; STATE_DIM],
    goal: [f64; STATE_DIM],
    /// Oldest first.
    history: [[f64; STATE_DIM]; HISTORY_LEN],
}

impl Observation {
    /// The observation at the start of a run: `start` is the measured state after settling,
    /// `goal` the pose to end in at rest with joints at `landing_q_rad`; positions are measured
    /// from `x0` along x (the reference's start x).
    pub fn new(
        robot: &Robot,
        start: &RobotState,
        goal: &PlanarPose,
        landing_q_rad: &[f64; NUM_JOINTS],
        x0: f64,
    ) -> Self {
        let mut s = [0.0; STATE_DIM];
        StateValues::from_state(start, x0).write(&mut s);
        let mut g = [0.0; STATE_DIM];
        StateValues::goal(robot, goal, x0, landing_q_rad).write(&mut g);
        Self {
            x0,
            start: s,
            goal: g,
            history: [s; HISTORY_LEN],
        }
    }

    /// Appends `state` as the newest history entry (the oldest drops out).
    pub fn push(&mut self, state: &RobotState) {
        self.history.rotate_left(1);
        StateValues::from_state(state, self.x0).write(&mut self.history[HISTORY_LEN - 1]);
    }

    /// Writes the [`OBSERVATION_DIM`] values `[start, goal, h_{t-9}, ..., h_t]` into `out`.
    ///
    /// # Panics
    /// If `out` is not [`OBSERVATION_DIM`] long.
    pub fn write(&self, out: &mut [f64]) {
        assert_eq!(out.len(), OBSERVATION_DIM, "observation buffer length");
        let (s, rest) = out.split_at_mut(STATE_DIM);
        let (g, h) = rest.split_at_mut(STATE_DIM);
        s.copy_from_slice(&self.start);
        g.copy_from_slice(&self.goal);
        for (chunk, state) in h.chunks_exact_mut(STATE_DIM).zip(&self.history) {
            chunk.copy_from_slice(state);
        }
    }

    /// The observation as a new vector.
    pub fn to_vec(&self) -> Vec<f64> {
        let mut v = vec![0.0; OBSERVATION_DIM];
        self.write(&mut v);
        v
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> StateValues {
        let robot = Robot::a1();
        let home = robot.home_pose();
        let mut v = StateValues::goal(
            &robot,
            &PlanarPose {
                x_m: 0.3,
                z_m: 0.27,
                pitch_rad: 0.1,
            },
            0.0,
            &home,
        );
        v.base_lin_vel = Vector3::new(0.1, 0.2, 0.3);
        v.base_ang_vel = Vector3::new(0.4, 0.5, 0.6);
        v.qdot = [0.7; NUM_JOINTS];
        v.foot_vel = [Vector3::new(0.1, -0.1, 0.2); NUM_LEGS];
        v.foot_contact = [true, false, true, false];
        v
    }

    /// Each field's slots change when (and only when) the state it names changes.
    #[test]
    fn every_field_changes_with_its_state_and_nothing_else_does() {
        let base = sample();
        let mut a = [0.0; STATE_DIM];
        base.write(&mut a);
        type Edit = fn(&mut StateValues);
        let edits: [(&str, Edit); 9] = [
            ("base_pos", |v| v.base_pos.z += 0.01),
            ("base_quat", |v| {
                v.base_quat = UnitQuaternion::from_euler_angles(0.05, 0.1, 0.0)
            }),
            ("base_lin_vel", |v| v.base_lin_vel.x += 0.5),
            ("base_ang_vel", |v| v.base_ang_vel.y -= 0.5),
            ("q", |v| v.q[7] += 0.1),
            ("qdot", |v| v.qdot[11] += 1.0),
            ("foot_pos", |v| v.foot_pos[2].x += 0.01),
            ("foot_vel", |v| v.foot_vel[3].z += 0.3),
            ("foot_contact", |v| v.foot_contact[1] = true),
        ];
        for (name, edit) in edits {
            let mut changed = base;
            edit(&mut changed);
            let mut b = [0.0; STATE_DIM];
            changed.write(&mut b);
            let off = field_offset(name).unwrap();
            let len = STATE_FIELDS.iter().find(|f| f.name == name).unwrap().len;
            for i in 0..STATE_DIM {
                let inside = (off..off + len).contains(&i);
                if !inside {
                    assert_eq!(a[i], b[i], "editing {name} changed slot {i}");
                }
            }
            assert!(
                (off..off + len).any(|i| a[i] != b[i]),
                "editing {name} changed none of its slots"
            );
        }
    }

    #[test]
    fn the_layout_adds_up() {
        assert_eq!(STATE_FIELDS.iter().map(|f| f.len).sum::<usize>(), STATE_DIM);
        assert_eq!(OBSERVATION_DIM, 780);
        assert_eq!(field_offset("base_pos"), Some(0));
        assert_eq!(field_offset("foot_contact"), Some(STATE_DIM - 4));
        assert_eq!(field_offset("nope"), None);
    }
}
