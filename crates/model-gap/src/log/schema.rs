//! Column names of schema version 1.

use a1_model::{JointId, JointKind, Leg};

/// The first line of every log starts with this, followed by ` schema_version=N`.
pub const SCHEMA_MAGIC: &str = "# jumpctl-measured-log";
/// The schema version this build writes.
pub const SCHEMA_VERSION: u32 = 1;
/// The schema versions this build reads.
pub const SUPPORTED_SCHEMA_VERSIONS: [u32; 1] = [1];
/// Columns starting with this prefix are user extras: kept out of the data, never an error.
pub const EXTRA_PREFIX: &str = "x_";

/// The short joint label used in column names, e.g. `FR_hip`.
pub fn joint_label(id: JointId) -> String {
    let kind = match id.kind {
        JointKind::Hip => "hip",
        JointKind::Thigh => "thigh",
        JointKind::Calf => "calf",
    };
    format!("{}_{kind}", id.leg.prefix())
}

/// A per-joint quantity: its column prefix, its SI unit suffix and the name used in errors.
pub(crate) struct JointQuantity {
    pub(crate) prefix: &'static str,
    pub(crate) unit: &'static str,
    pub(crate) name: &'static str,
}

pub(crate) const JOINT_QUANTITIES: [JointQuantity; 3] = [
    JointQuantity {
        prefix: "q_",
        unit: "_rad",
        name: "q",
    },
    JointQuantity {
        prefix: "qd_",
        unit: "_rad_s",
        name: "qd",
    },
    JointQuantity {
        prefix: "tau_cmd_",
        unit: "_nm",
        name: "tau_cmd",
    },
];

pub(crate) fn joint_column(qi: usize, id: JointId) -> String {
    let q = &JOINT_QUANTITIES[qi];
    format!("{}{}{}", q.prefix, joint_label(id), q.unit)
}

/// Base columns, in file order, each with the alternative (wrong) units we recognise.
pub(crate) const BASE_COLUMNS: [&str; 13] = [
    "base_x_m",
    "base_y_m",
    "base_z_m",
    "quat_w",
    "quat_x",
    "quat_y",
    "quat_z",
    "vel_x_m_s",
    "vel_y_m_s",
    "vel_z_m_s",
    "gyro_x_rad_s",
    "gyro_y_rad_s",
    "gyro_z_rad_s",
];

pub(crate) fn contact_column(leg: Leg) -> String {
    format!("contact_{}", leg.prefix())
}

/// Optional battery columns.
pub(crate) const BATTERY_V: &str = "battery_v";
/// Optional battery current column.
pub(crate) const BATTERY_A: &str = "battery_a";

/// Unit suffixes that mean "right quantity, wrong unit".
pub(crate) const WRONG_UNITS: [&str; 10] = [
    "_deg", "_deg_s", "_rpm", "_mm", "_cm", "_mm_s", "_cm_s", "_deg_s", "_knm", "_ncm",
];

/// The full header of schema version 1 (required columns, then the optional ones when asked).
pub fn header(with_contacts: bool, with_battery: bool) -> Vec<String> {
    let mut h = vec!["time_s".to_owned()];
    for qi in 0..JOINT_QUANTITIES.len() {
        for id in JointId::ALL {
            h.push(joint_column(qi, id));
        }
    }
    h.extend(BASE_COLUMNS.iter().map(|s| (*s).to_owned()));
    if with_contacts {
        h.extend(Leg::ALL.iter().map(|&l| contact_column(l)));
    }
    if with_battery {
        h.push(BATTERY_V.to_owned());
        h.push(BATTERY_A.to_owned());
    }
    h
}
