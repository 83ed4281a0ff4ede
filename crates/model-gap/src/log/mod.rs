//! The measured-log format (schema version 1, documented in `docs/measured-log-format.md`):
//! a CSV file, one row per control tick, SI units, the A1 joint order.
//!
//! - [`MeasuredLog`] / [`Sample`]: the data in memory.
//! - [`read_log`] / [`parse_log`] with [`ReadOptions`]: strict by default; corrupt rows can be
//!   skipped (and are counted in [`LoadedLog::skipped`]) only when asked.
//! - [`write_log`]: atomic (temporary file in the same directory, then rename).

mod read;
mod schema;
pub(crate) mod write;

use std::collections::BTreeMap;

use a1_model::{NUM_JOINTS, NUM_LEGS};
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};

pub use read::{LoadedLog, MAX_LOG_BYTES, ReadOptions, SkippedRow, parse_log, read_log};
pub use schema::{
    EXTRA_PREFIX, SCHEMA_MAGIC, SCHEMA_VERSION, SUPPORTED_SCHEMA_VERSIONS, header, joint_label,
};
pub use write::{log_to_string, write_log};

/// One tick of measured data. Frames: "world" is z up; "body" is the trunk frame.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Sample {
    /// Time (s), strictly increasing.
    pub time_s: f64,
    /// Joint positions (rad), a1-model order.
    pub q_rad: [f64; NUM_JOINTS],
    /// Joint velocities (rad/s).
    pub qd_rad_s: [f64; NUM_JOINTS],
    /// Commanded joint torques (N m): what the controller sent, before any motor effect.
    pub tau_cmd_nm: [f64; NUM_JOINTS],
    /// Trunk-frame origin in the world (m).
    pub base_pos_m: [f64; 3],
    /// Trunk orientation, world from body, as (w, x, y, z).
    pub base_quat_wxyz: [f64; 4],
    /// Linear velocity of the trunk origin, world frame (m/s).
    pub base_lin_vel_m_s: [f64; 3],
    /// Angular velocity of the trunk, body frame (rad/s).
    pub base_ang_vel_rad_s: [f64; 3],
    /// Foot contacts (FR, FL, RR, RL), if logged.
    pub foot_contact: Option<[bool; NUM_LEGS]>,
    /// Battery voltage (V), if logged.
    pub battery_v: Option<f64>,
    /// Battery current (A), if logged.
    pub battery_a: Option<f64>,
}

impl Sample {
    /// A sample at rest: zero velocities and torques, identity orientation.
    pub fn at_rest(time_s: f64, base_pos_m: [f64; 3], q_rad: [f64; NUM_JOINTS]) -> Self {
        Self {
            time_s,
            q_rad,
            qd_rad_s: [0.0; NUM_JOINTS],
            tau_cmd_nm: [0.0; NUM_JOINTS],
            base_pos_m,
            base_quat_wxyz: [1.0, 0.0, 0.0, 0.0],
            base_lin_vel_m_s: [0.0; 3],
            base_ang_vel_rad_s: [0.0; 3],
            foot_contact: None,
            battery_v: None,
            battery_a: None,
        }
    }
}

/// The metadata key saying how the trunk was held: `# base=floating` (the default when absent)
/// or `# base=fixed` (hung on a stand).
pub const BASE_META_KEY: &str = "base";

/// The metadata key naming the robot a log was recorded on (`# robot=a1`): `jumpctl gap`
/// refuses the log for a robot of another name.
pub const ROBOT_META_KEY: &str = "robot";

/// How the robot's trunk was held while the log was recorded (the `# base=...` metadata line).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum BaseMount {
    /// Free: standing, walking, jumping (the default).
    #[default]
    Floating,
    /// Fixed in the air (a robot hung on a stand): the comparison and the replay hold the trunk
    /// at its logged pose (`sim_mujoco::SceneSettings::fixed_base`).
    Fixed,
}

impl BaseMount {
    /// The metadata value, `floating` or `fixed`.
    pub fn name(self) -> &'static str {
        match self {
            Self::Floating => "floating",
            Self::Fixed => "fixed",
        }
    }

    pub(crate) fn parse(v: &str) -> std::result::Result<Self, String> {
        match v {
            "floating" => Ok(Self::Floating),
            "fixed" => Ok(Self::Fixed),
            _ => Err("expected base=floating or base=fixed".into()),
        }
    }
}

/// A measured log: metadata (the `# key=value` lines) and the samples.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct MeasuredLog {
    /// Free-form metadata (`# key=value` lines after the schema line), e.g. `source`.
    pub meta: BTreeMap<String, String>,
    /// The samples, in time order.
    pub samples: Vec<Sample>,
}

impl MeasuredLog {
    /// Number of samples.
    pub fn len(&self) -> usize {
        self.samples.len()
    }

    /// Whether the log has no samples.
    pub fn is_empty(&self) -> bool {
        self.samples.is_empty()
    }

    /// Duration from the first to the last sample (s).
    pub fn duration_s(&self) -> f64 {
        match (self.samples.first(), self.samples.last()) {
            (Some(a), Some(b)) => b.time_s - a.time_s,
            _ => 0.0,
        }
    }

    /// Median time between consecutive samples (s), `None` with fewer than 2 samples.
    pub fn median_dt_s(&self) -> Option<f64> {
        let mut dts: Vec<f64> = self
            .samples
            .windows(2)
            .map(|w| w[1].time_s - w[0].time_s)
            .collect();
        if dts.is_empty() {
            return None;
        }
        dts.sort_by(f64::total_cmp);
        Some(dts[dts.len() / 2])
    }

    /// Concatenates logs (e.g. several recordings of one robot) into one, shifting each one's
    /// time so that a gap of 1 s separates them: the comparison never puts a window across a
    /// gap. Metadata keys are prefixed with `log<i>.`.
    pub fn concat(logs: Vec<MeasuredLog>) -> MeasuredLog {
        let mut out = MeasuredLog::default();
        let mut offset = 0.0;
        // If any part says how its base was held, every part does (absent = floating), so
        // `base_mount` sees a floating part joined to a fixed one.
        let any_mount = logs.iter().any(|l| l.meta.contains_key(BASE_META_KEY));
        for (i, mut l) in logs.into_iter().enumerate() {
            if any_mount {
                l.meta
                    .entry(BASE_META_KEY.to_owned())
                    .or_insert_with(|| BaseMount::Floating.name().to_owned());
            }
            let first = l.samples.first().map_or(0.0, |s| s.time_s);
            let shift = if i == 0 { 0.0 } else { offset + 1.0 - first };
            for (k, v) in l.meta {
                out.meta.entry(format!("log{i}.{k}")).or_insert(v);
            }
            for mut s in l.samples {
                s.time_s += shift;
                offset = s.time_s;
                out.samples.push(s);
            }
        }
        out
    }

    /// [`MeasuredLog::concat`] in a canonical order: the logs sorted by a digest of their rows
    /// (every value, FNV-1a over the bits), so the joined log, and every verdict drawn from it,
    /// is the same whatever order the logs are given in (`jumpctl gap --measured a b c` and
    /// `--measured c a b`). Identical logs keep their relative order (it cannot matter).
    pub fn concat_canonical(logs: Vec<MeasuredLog>) -> MeasuredLog {
        let mut keyed: Vec<(u64, MeasuredLog)> =
            logs.into_iter().map(|l| (l.digest(), l)).collect();
        keyed.sort_by_key(|(d, _)| *d);
        Self::concat(keyed.into_iter().map(|(_, l)| l).collect())
    }

    /// A digest of every sample value (FNV-1a over the bits; metadata not included).
    pub fn digest(&self) -> u64 {
        let mut h: u64 = 0xcbf2_9ce4_8422_2325;
        let mut eat = |x: f64| {
            for b in x.to_bits().to_le_bytes() {
                h ^= u64::from(b);
                h = h.wrapping_mul(0x0000_0100_0000_01b3);
            }
        };
        for s in &self.samples {
            eat(s.time_s);
            s.q_rad
                .iter()
                .chain(&s.qd_rad_s)
                .chain(&s.tau_cmd_nm)
                .chain(&s.base_pos_m)
                .chain(&s.base_quat_wxyz)
                .chain(&s.base_lin_vel_m_s)
                .chain(&s.base_ang_vel_rad_s)
                .for_each(|&x| eat(x));
            if let Some(c) = s.foot_contact {
                c.iter().for_each(|&b| eat(f64::from(u8::from(b))));
            }
            eat(s.battery_v.unwrap_or(f64::NAN));
            eat(s.battery_a.unwrap_or(f64::NAN));
        }
        h
    }

    /// How the trunk was held: the `base` metadata line and, for logs joined by
    /// [`MeasuredLog::concat`], the parts' `log<i>.base` lines (none = floating).
    ///
    /// # Errors
    /// [`Error::BadMetadata`] for an unknown value, or joined logs that disagree (a fixed-base
    /// and a floating-base recording cannot be compared in one model).
    pub fn base_mount(&self) -> Result<BaseMount> {
        let bad = |key: &str, value: &str, reason: String| Error::BadMetadata {
            line: 0,
            key: key.to_owned(),
            value: value.to_owned(),
            reason,
        };
        let suffix = format!(".{BASE_META_KEY}");
        let keys: Vec<&String> = self
            .meta
            .keys()
            .filter(|k| k.as_str() == BASE_META_KEY || k.ends_with(&suffix))
            .collect();
        let mut mount: Option<BaseMount> = None;
        for k in keys {
            let v = &self.meta[k];
            let m = BaseMount::parse(v).map_err(|r| bad(k, v, r))?;
            if let Some(prev) = mount
                && prev != m
            {
                return Err(bad(
                    k,
                    m.name(),
                    format!(
                        "the joined logs disagree ({} and {}): analyse fixed-base and \
                         floating-base recordings separately",
                        prev.name(),
                        m.name()
                    ),
                ));
            }
            mount = Some(m);
        }
        Ok(mount.unwrap_or_default())
    }

    /// Whether every sample has foot contacts.
    pub fn has_contacts(&self) -> bool {
        !self.samples.is_empty() && self.samples.iter().all(|s| s.foot_contact.is_some())
    }
}
