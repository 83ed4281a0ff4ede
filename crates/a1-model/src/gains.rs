//! Joint PD gains: a robot's numbers (its description holds a `high` and a `low` set).

use serde::{Deserialize, Serialize};

/// Diagonal joint PD gains, the same for all 12 joints (the paper's `K_p,joint`, `K_d,joint`).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct JointGains {
    /// Proportional gain (N m / rad).
    pub kp_nm_per_rad: f64,
    /// Derivative gain (N m s / rad).
    pub kd_nm_s_per_rad: f64,
}

impl JointGains {
    /// The paper's "high" joint gains: Kp 300, Kd 3.
    pub const HIGH: JointGains = JointGains {
        kp_nm_per_rad: 300.0,
        kd_nm_s_per_rad: 3.0,
    };
    /// The paper's "low" joint gains: Kp 100, Kd 2.
    pub const LOW: JointGains = JointGains {
        kp_nm_per_rad: 100.0,
        kd_nm_s_per_rad: 2.0,
    };
    /// The lab code's landing gains: Kp 5, Kd 1.
    pub const LANDING: JointGains = JointGains {
        kp_nm_per_rad: 5.0,
        kd_nm_s_per_rad: 1.0,
    };
}

impl Default for JointGains {
    fn default() -> Self {
        Self::HIGH
    }
}
