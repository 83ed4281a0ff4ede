//! Per-tick episode traces: what the controller asked for, what the limits let through, what
//! the robot did, at 1 kHz. jump-env records them; [`EpisodeTrace::write`] produces the files
//! documented in `docs/trace-format.md` at the repository root (CSV rows + a JSON sidecar,
//! [`TraceMeta`]), and [`TraceMeta::load`] reads a sidecar back (`jumpctl plot trace`,
//! `jumpctl render --trace`).

use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use a1_model::{JointId, Leg, NUM_JOINTS, NUM_LEGS, PlanarPose};
use motor_limits::LimitMode;
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result, read_text, write_atomic};
use crate::report::{EpisodeReport, NoiseSample};
use crate::scene::{Block, Platform};

/// What the errors call a trace's files.
const WHAT: &str = "trace file";

/// Trace file schema version written by this build (`docs/trace-format.md`).
pub const TRACE_SCHEMA_VERSION: u32 = 2;

/// The trace schema versions [`TraceMeta::load`] reads: version 2 added the CSV's foot positions
/// and forces; the sidecar is the same in both.
pub const TRACE_SCHEMA_VERSIONS_READ: [u32; 2] = [1, 2];

/// Which part of the episode a tick belongs to.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum TracePhase {
    /// Contact phases of the trajectory: the learned offsets may act.
    Contact,
    /// Flight: `tau_opt`, no offsets.
    Flight,
    /// After the trajectory: the landing controller holds the landing pose.
    Landing,
}

impl TracePhase {
    /// The name written in the CSV.
    pub fn name(self) -> &'static str {
        match self {
            TracePhase::Contact => "contact",
            TracePhase::Flight => "flight",
            TracePhase::Landing => "landing",
        }
    }
}

/// One 1 kHz tick.
#[derive(Clone, Debug, PartialEq)]
pub struct TraceRow {
    /// Time since the start of the trajectory (s); the first tick is 0.001.
    pub t_s: f64,
    /// Episode part.
    pub phase: TracePhase,
    /// Trunk origin in the world after the tick (m).
    pub base_pos_m: [f64; 3],
    /// Trunk orientation (w, x, y, z), world <- body.
    pub base_quat_wxyz: [f64; 4],
    /// The same as roll, pitch, yaw (rad).
    pub base_rpy_rad: [f64; 3],
    /// Joint angles after the tick (rad).
    pub q_rad: [f64; NUM_JOINTS],
    /// Joint speeds after the tick (rad/s).
    pub qdot_rad_s: [f64; NUM_JOINTS],
    /// Controller torque before any limit (N m).
    pub tau_requested_nm: [f64; NUM_JOINTS],
    /// Commanded torque: after the controller's limit mode (N m).
    pub tau_commanded_nm: [f64; NUM_JOINTS],
    /// Applied torque: after the plant limits, if any (N m).
    pub tau_applied_nm: [f64; NUM_JOINTS],
    /// Voltage demand of the commanded torque at the measured speed (V).
    pub voltage_v: [f64; NUM_JOINTS],
    /// Total electrical power of the commanded torques (W).
    pub power_commanded_w: f64,
    /// Total electrical power of the applied torques (W).
    pub power_applied_w: f64,
    /// Foot contacts after the tick.
    pub contact: [bool; NUM_LEGS],
    /// Learned foot offsets in use (trunk frame, m), zero outside contact.
    pub offsets_m: [f64; 3 * NUM_LEGS],
    /// Foot-sphere centres in the world after the tick (m), legs in a1-model's order.
    pub foot_pos_m: [[f64; 3]; NUM_LEGS],
    /// Force on each foot from the ground, blocks and platform, world frame (N), from the
    /// contact solution of the tick.
    pub foot_force_n: [[f64; 3]; NUM_LEGS],
}

/// The limits a trace was recorded under (for plots: the dotted lines).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TraceLimits {
    /// The controller's limit mode.
    pub mode: LimitMode,
    /// The plant's limit mode (`None`: the plant applies whatever is commanded).
    pub plant_mode: Option<LimitMode>,
    /// Per-joint torque limit (N m).
    pub torque_limit_nm: f64,
    /// Battery voltage, the bound of each motor's voltage demand (V).
    pub battery_voltage_v: f64,
    /// Battery power limit (W).
    pub battery_power_w: f64,
}

/// What the rows need to be read: the JSON sidecar.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TraceMeta {
    /// [`TRACE_SCHEMA_VERSION`] when written by this build; one of
    /// [`TRACE_SCHEMA_VERSIONS_READ`] when read.
    pub schema_version: u32,
    /// The robot (its `robot.toml` name); empty in traces that do not record it.
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub robot: String,
    /// Reference name.
    pub reference: String,
    /// Reset seed.
    pub seed: u64,
    /// What chose the actions (e.g. "feedforward" or a policy path); set by the caller. Empty
    /// when the sidecar does not say.
    #[serde(default)]
    pub policy: String,
    /// Noise drawn.
    pub noise: NoiseSample,
    /// Blocks under the feet.
    pub blocks: Vec<Block>,
    /// Landing platform, if any.
    pub platform: Option<Platform>,
    /// Goal pose.
    pub goal: PlanarPose,
    /// Time the flight phase starts (s, same clock as the rows).
    pub flight_start_s: f64,
    /// Time the landing controller takes over (s).
    pub landing_start_s: f64,
    /// Limits.
    pub limits: TraceLimits,
    /// The episode's report (filled when the episode ends).
    pub report: Option<EpisodeReport>,
}

/// A whole episode's trace.
#[derive(Clone, Debug, PartialEq)]
pub struct EpisodeTrace {
    /// Sidecar data.
    pub meta: TraceMeta,
    /// One row per tick.
    pub rows: Vec<TraceRow>,
}

/// The CSV header, in column order.
pub fn trace_csv_header() -> Vec<String> {
    let mut h: Vec<String> = ["t_s", "phase", "base_x_m", "base_y_m", "base_z_m"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    for s in ["base_qw", "base_qx", "base_qy", "base_qz"] {
        h.push(s.into());
    }
    for s in ["base_roll_rad", "base_pitch_rad", "base_yaw_rad"] {
        h.push(s.into());
    }
    let joints: Vec<&str> = JointId::ALL.iter().map(|j| j.short_name()).collect();
    for (prefix, suffix) in [
        ("q", "rad"),
        ("qdot", "rad_s"),
        ("tau_req", "nm"),
        ("tau_cmd", "nm"),
        ("tau_app", "nm"),
        ("volt", "v"),
    ] {
        for j in &joints {
            h.push(format!("{prefix}_{j}_{suffix}"));
        }
    }
    h.push("power_cmd_w".into());
    h.push("power_app_w".into());
    for leg in Leg::ALL {
        h.push(format!("contact_{}", leg.prefix()));
    }
    for (prefix, suffix) in [("offset", "m"), ("foot", "m"), ("grf", "n")] {
        for leg in Leg::ALL {
            for a in ["x", "y", "z"] {
                h.push(format!("{prefix}_{}_{a}_{suffix}", leg.prefix()));
            }
        }
    }
    h
}

impl EpisodeTrace {
    /// The rows as CSV text (header first).
    pub fn to_csv(&self) -> String {
        let mut s = trace_csv_header().join(",");
        s.push('\n');
        for r in &self.rows {
            // `write!` into a String cannot fail.
            let _ = write!(s, "{},{}", r.t_s, r.phase.name());
            let nums = r
                .base_pos_m
                .iter()
                .chain(&r.base_quat_wxyz)
                .chain(&r.base_rpy_rad)
                .chain(&r.q_rad)
                .chain(&r.qdot_rad_s)
                .chain(&r.tau_requested_nm)
                .chain(&r.tau_commanded_nm)
                .chain(&r.tau_applied_nm)
                .chain(&r.voltage_v)
                .chain([&r.power_commanded_w, &r.power_applied_w]);
            for v in nums {
                let _ = write!(s, ",{v}");
            }
            for c in r.contact {
                s.push_str(if c { ",1" } else { ",0" });
            }
            for v in r
                .offsets_m
                .iter()
                .chain(r.foot_pos_m.iter().flatten())
                .chain(r.foot_force_n.iter().flatten())
            {
                let _ = write!(s, ",{v}");
            }
            s.push('\n');
        }
        s
    }

    /// Writes `dir/episode_<k>.csv` and `dir/episode_<k>.json` atomically (each to a temporary
    /// file, then renamed), creating `dir`. Returns the CSV path.
    ///
    /// # Errors
    /// [`Error::Io`] / [`Error::Json`] naming the path.
    pub fn write(&self, dir: &Path, k: usize) -> Result<PathBuf> {
        std::fs::create_dir_all(dir).map_err(|source| Error::Io {
            what: WHAT,
            path: dir.to_path_buf(),
            source,
        })?;
        let csv = dir.join(format!("episode_{k}.csv"));
        let json = dir.join(format!("episode_{k}.json"));
        let meta = serde_json::to_string_pretty(&self.meta).map_err(|source| Error::Json {
            what: WHAT,
            path: json.clone(),
            source,
        })?;
        write_atomic(WHAT, &csv, self.to_csv().as_bytes())?;
        write_atomic(WHAT, &json, meta.as_bytes())?;
        Ok(csv)
    }
}

impl TraceMeta {
    /// The sidecar of a trace's CSV file: `episode_<k>.csv` -> `episode_<k>.json`.
    pub fn path_of(csv: &Path) -> PathBuf {
        csv.with_extension("json")
    }

    /// Reads and checks a JSON sidecar (`episode_<k>.json`).
    ///
    /// # Errors
    /// [`Error::Io`], and as [`TraceMeta::from_json_str`].
    pub fn load(path: &Path) -> Result<Self> {
        Self::from_json_str(&read_text(WHAT, path)?, path)
    }

    /// Parses and checks the text of a sidecar (`path` is only used in errors): the schema
    /// version must be one of [`TRACE_SCHEMA_VERSIONS_READ`] (checked before the rest is
    /// parsed). Keys this build does not know are ignored; every number is finite (JSON has no
    /// NaN, a NaN limit written as `null` is an error).
    ///
    /// # Errors
    /// [`Error::Json`] naming the missing or mistyped field, [`Error::UnknownTraceVersion`].
    pub fn from_json_str(text: &str, path: &Path) -> Result<Self> {
        #[derive(Deserialize)]
        struct Version {
            schema_version: u32,
        }
        let json = |source| Error::Json {
            what: "trace sidecar",
            path: path.to_path_buf(),
            source,
        };
        let v: Version = serde_json::from_str(text).map_err(json)?;
        if !TRACE_SCHEMA_VERSIONS_READ.contains(&v.schema_version) {
            return Err(Error::UnknownTraceVersion {
                path: path.to_path_buf(),
                found: v.schema_version,
                readable: &TRACE_SCHEMA_VERSIONS_READ,
            });
        }
        serde_json::from_str(text).map_err(json)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn header_names_every_column_once() {
        let h = trace_csv_header();
        assert_eq!(h.len(), 2 + 3 + 4 + 3 + 6 * 12 + 2 + 4 + 3 * 12);
        let mut sorted = h.clone();
        sorted.sort();
        sorted.dedup();
        assert_eq!(sorted.len(), h.len());
        assert!(h.contains(&"volt_RR_thigh_v".to_string()));
        assert!(h.contains(&"tau_cmd_RR_calf_nm".to_string()));
        assert!(h.contains(&"offset_RL_z_m".to_string()));
        assert!(h.contains(&"foot_FR_x_m".to_string()));
        assert!(h.contains(&"grf_RL_z_n".to_string()));
    }
}
