//! The table that maps URDF names to typed joints and links.

use serde::{Deserialize, Serialize};

use crate::joint::{JointId, Leg, NUM_JOINTS, NUM_LEGS};

/// Which URDF joint is which [`JointId`], which link is the trunk and which links are the feet.
///
/// The default holds the A1/Unitree names: joints `"{FR,FL,RR,RL}_{hip,thigh,calf}_joint"`, feet
/// `"{FR,FL,RR,RL}_foot"`, trunk `"trunk"`. In TOML:
///
/// ```toml
/// trunk = "base"
/// joints = ["fr_abad", "fr_hip", "fr_knee", "fl_abad", "fl_hip", "fl_knee",
///           "rr_abad", "rr_hip", "rr_knee", "rl_abad", "rl_hip", "rl_knee"]
/// feet = ["fr_toe", "fl_toe", "rr_toe", "rl_toe"]
/// ```
#[derive(Clone, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct JointNameMap {
    /// Name of the trunk (base) link; leg kinematics are expressed in its frame.
    pub trunk: String,
    /// Joint names in [`JointId::ALL`] order (FR hip, FR thigh, FR calf, FL hip, ...).
    pub joints: [String; NUM_JOINTS],
    /// Foot link names in [`Leg::ALL`] order; each foot link carries the foot collision sphere.
    pub feet: [String; NUM_LEGS],
}

impl Default for JointNameMap {
    fn default() -> Self {
        JointNameMap::from_fn(
            "trunk",
            |id| id.unitree_name(),
            |leg| format!("{}_foot", leg.prefix()),
        )
    }
}

impl JointNameMap {
    /// Builds a map from a trunk name and two naming functions.
    ///
    /// ```
    /// use a1_model::{JointNameMap, JointKind};
    /// let names = JointNameMap::from_fn(
    ///     "base",
    ///     |id| format!("{}_{}", id.leg.prefix().to_lowercase(), match id.kind {
    ///         JointKind::Hip => "abad", JointKind::Thigh => "hip", JointKind::Calf => "knee" }),
    ///     |leg| format!("{}_toe", leg.prefix().to_lowercase()),
    /// );
    /// assert_eq!(names.joint(a1_model::JointId::ALL[5]), "fl_knee");
    /// ```
    pub fn from_fn(
        trunk: impl Into<String>,
        joint: impl Fn(JointId) -> String,
        foot: impl Fn(Leg) -> String,
    ) -> Self {
        JointNameMap {
            trunk: trunk.into(),
            joints: std::array::from_fn(|i| joint(JointId::ALL[i])),
            feet: std::array::from_fn(|i| foot(Leg::ALL[i])),
        }
    }

    /// The URDF name of joint `id`.
    pub fn joint(&self, id: JointId) -> &str {
        &self.joints[id.index()]
    }

    /// The URDF name of `leg`'s foot link.
    pub fn foot(&self, leg: Leg) -> &str {
        &self.feet[leg.index()]
    }

    /// The URDF name of the trunk link.
    pub fn trunk(&self) -> &str {
        &self.trunk
    }

    /// The joint called `name`, if the map has it.
    pub fn joint_id(&self, name: &str) -> Option<JointId> {
        self.joints
            .iter()
            .position(|n| n == name)
            .and_then(JointId::from_index)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_holds_unitree_names() {
        let m = JointNameMap::default();
        assert_eq!(m.trunk(), "trunk");
        assert_eq!(m.joints[0], "FR_hip_joint");
        assert_eq!(m.joints[11], "RL_calf_joint");
        assert_eq!(m.foot(Leg::RearLeft), "RL_foot");
        assert_eq!(m.joint_id("RR_thigh_joint"), Some(JointId::ALL[7]));
        assert_eq!(m.joint_id("nope"), None);
    }
}
