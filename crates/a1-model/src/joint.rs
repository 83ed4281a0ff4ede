//! Typed leg and joint identifiers in Unitree order (FR, FL, RR, RL x hip, thigh, calf).

use serde::{Deserialize, Serialize};

/// Number of actuated joints (4 legs x 3).
pub const NUM_JOINTS: usize = 12;
/// Number of legs.
pub const NUM_LEGS: usize = 4;

/// The Unitree/A1 joint names in [`JointId::ALL`] order (`"FR_hip_joint"`, `"FR_thigh_joint"`,
/// ..., `"RL_calf_joint"`): [`JointId::unitree_name`] of each joint, and the default joint names
/// of a [`crate::JointNameMap`]. Another robot's URDF names are its [`crate::Robot`]'s.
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

/// One of the four legs, in Unitree order.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Leg {
    /// Front right (index 0, prefix `FR`).
    FrontRight,
    /// Front left (index 1, prefix `FL`).
    FrontLeft,
    /// Rear right (index 2, prefix `RR`).
    RearRight,
    /// Rear left (index 3, prefix `RL`).
    RearLeft,
}

impl Leg {
    /// All legs in Unitree order FR, FL, RR, RL.
    pub const ALL: [Leg; NUM_LEGS] = [
        Leg::FrontRight,
        Leg::FrontLeft,
        Leg::RearRight,
        Leg::RearLeft,
    ];

    /// Position in [`Leg::ALL`] (0..4).
    pub const fn index(self) -> usize {
        match self {
            Leg::FrontRight => 0,
            Leg::FrontLeft => 1,
            Leg::RearRight => 2,
            Leg::RearLeft => 3,
        }
    }

    /// The leg with this index in [`Leg::ALL`], if `i < 4`.
    pub const fn from_index(i: usize) -> Option<Leg> {
        if i < NUM_LEGS {
            Some(Leg::ALL[i])
        } else {
            None
        }
    }

    /// Unitree name prefix: `"FR"`, `"FL"`, `"RR"` or `"RL"`.
    pub const fn prefix(self) -> &'static str {
        match self {
            Leg::FrontRight => "FR",
            Leg::FrontLeft => "FL",
            Leg::RearRight => "RR",
            Leg::RearLeft => "RL",
        }
    }

    /// `true` for the two front legs.
    pub const fn is_front(self) -> bool {
        matches!(self, Leg::FrontRight | Leg::FrontLeft)
    }

    /// `true` for the two left legs (positive y in the trunk frame).
    pub const fn is_left(self) -> bool {
        matches!(self, Leg::FrontLeft | Leg::RearLeft)
    }

    /// The leg's three joints: hip, thigh, calf.
    pub const fn joints(self) -> [JointId; 3] {
        [
            JointId::new(self, JointKind::Hip),
            JointId::new(self, JointKind::Thigh),
            JointId::new(self, JointKind::Calf),
        ]
    }

    /// This leg's `[hip, thigh, calf]` entries of a 12-vector in [`JointId::ALL`] order.
    pub fn of(self, q: &[f64; NUM_JOINTS]) -> [f64; 3] {
        let i = 3 * self.index();
        [q[i], q[i + 1], q[i + 2]]
    }
}

/// Which of a leg's three joints.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum JointKind {
    /// Hip abduction/adduction, about the trunk's x axis (index 0).
    Hip,
    /// Thigh (hip flexion), about y (index 1).
    Thigh,
    /// Calf (knee), about y (index 2).
    Calf,
}

impl JointKind {
    /// All kinds in leg order hip, thigh, calf.
    pub const ALL: [JointKind; 3] = [JointKind::Hip, JointKind::Thigh, JointKind::Calf];

    /// Position in [`JointKind::ALL`] (0..3).
    pub const fn index(self) -> usize {
        match self {
            JointKind::Hip => 0,
            JointKind::Thigh => 1,
            JointKind::Calf => 2,
        }
    }

    /// Unitree name part: `"hip"`, `"thigh"` or `"calf"`.
    pub const fn name(self) -> &'static str {
        match self {
            JointKind::Hip => "hip",
            JointKind::Thigh => "thigh",
            JointKind::Calf => "calf",
        }
    }
}

/// One actuated joint: a leg and a kind.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub struct JointId {
    /// The leg.
    pub leg: Leg,
    /// Which joint of the leg.
    pub kind: JointKind,
}

impl JointId {
    /// All 12 joints in Unitree order (FR hip, FR thigh, FR calf, FL hip, ..., RL calf).
    pub const ALL: [JointId; NUM_JOINTS] = {
        let mut all = [JointId::new(Leg::FrontRight, JointKind::Hip); NUM_JOINTS];
        let mut i = 0;
        while i < NUM_JOINTS {
            all[i] = JointId::new(Leg::ALL[i / 3], JointKind::ALL[i % 3]);
            i += 1;
        }
        all
    };

    /// The joint `kind` of `leg`.
    pub const fn new(leg: Leg, kind: JointKind) -> JointId {
        JointId { leg, kind }
    }

    /// Position in [`JointId::ALL`]: `3 * leg.index() + kind.index()`.
    pub const fn index(self) -> usize {
        3 * self.leg.index() + self.kind.index()
    }

    /// The joint with this index in [`JointId::ALL`], if `i < 12`.
    pub const fn from_index(i: usize) -> Option<JointId> {
        if i < NUM_JOINTS {
            Some(JointId::ALL[i])
        } else {
            None
        }
    }

    /// Unitree/A1 joint name, e.g. `"FR_hip_joint"` (its entry of [`JOINT_NAMES`]).
    pub fn unitree_name(self) -> String {
        JOINT_NAMES[self.index()].to_owned()
    }

    /// [`JointId::unitree_name`] without its `_joint` suffix, e.g. `"FR_hip"` (the joint part
    /// of the trace files' column names).
    pub fn short_name(self) -> &'static str {
        let name = JOINT_NAMES[self.index()];
        name.strip_suffix("_joint").unwrap_or(name)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn indices_round_trip() {
        for (i, id) in JointId::ALL.iter().enumerate() {
            assert_eq!(id.index(), i);
            assert_eq!(JointId::from_index(i), Some(*id));
        }
        assert_eq!(JointId::from_index(12), None);
        assert_eq!(
            JointId::ALL[4],
            JointId::new(Leg::FrontLeft, JointKind::Thigh)
        );
        assert_eq!(JointId::ALL[4].unitree_name(), "FL_thigh_joint");
        assert_eq!(JointId::ALL[4].short_name(), "FL_thigh");
        // the names are the leg prefix and the kind's name
        for id in JointId::ALL {
            let want = format!("{}_{}_joint", id.leg.prefix(), id.kind.name());
            assert_eq!(JOINT_NAMES[id.index()], want);
        }
        for (i, leg) in Leg::ALL.iter().enumerate() {
            assert_eq!(leg.index(), i);
            assert_eq!(Leg::from_index(i), Some(*leg));
        }
        assert!(Leg::FrontLeft.is_front() && Leg::FrontLeft.is_left());
        assert!(!Leg::RearRight.is_front() && !Leg::RearRight.is_left());
        let q: [f64; 12] = std::array::from_fn(|i| i as f64);
        assert_eq!(Leg::RearRight.of(&q), [6.0, 7.0, 8.0]);
    }
}
