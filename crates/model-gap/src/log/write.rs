//! Writing schema-1 logs atomically.

use std::fmt::Write as _;
use std::path::Path;

use super::MeasuredLog;
use super::schema::{SCHEMA_MAGIC, SCHEMA_VERSION, header};
use crate::error::{Error, Result};

/// The log as schema-1 text. Optional columns (contacts, battery) are written when every sample
/// has them.
pub fn log_to_string(log: &MeasuredLog) -> String {
    let with_contacts = log.has_contacts();
    let with_battery = !log.samples.is_empty()
        && log
            .samples
            .iter()
            .all(|s| s.battery_v.is_some() && s.battery_a.is_some());
    let mut out = String::with_capacity(64 + log.len() * 700);
    let _ = writeln!(out, "{SCHEMA_MAGIC} schema_version={SCHEMA_VERSION}");
    for (k, v) in &log.meta {
        let k = k.replace(['=', '\n'], "_");
        let v = v.replace('\n', " ");
        let _ = writeln!(out, "# {k}={v}");
    }
    out.push_str(&header(with_contacts, with_battery).join(","));
    out.push('\n');
    for s in &log.samples {
        let _ = write!(out, "{}", s.time_s);
        for arr in [&s.q_rad, &s.qd_rad_s, &s.tau_cmd_nm] {
            for v in arr {
                let _ = write!(out, ",{v}");
            }
        }
        for v in s
            .base_pos_m
            .iter()
            .chain(&s.base_quat_wxyz)
            .chain(&s.base_lin_vel_m_s)
            .chain(&s.base_ang_vel_rad_s)
        {
            let _ = write!(out, ",{v}");
        }
        if with_contacts && let Some(c) = s.foot_contact {
            for b in c {
                out.push_str(if b { ",1" } else { ",0" });
            }
        }
        if with_battery {
            let _ = write!(
                out,
                ",{},{}",
                s.battery_v.unwrap_or_default(),
                s.battery_a.unwrap_or_default()
            );
        }
        out.push('\n');
    }
    out
}

/// Writes `log` to `path` atomically: into a temporary file in the same directory, flushed and
/// synced, then renamed over `path`, so a reader never sees a half-written log.
///
/// # Errors
/// [`Error::Io`].
pub fn write_log(log: &MeasuredLog, path: impl AsRef<Path>) -> Result<()> {
    write_atomic(path.as_ref(), log_to_string(log).as_bytes())
}

/// Atomic write of any file (the workspace's `atomic_file::write_atomic`), with the path in
/// the error.
pub(crate) fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    atomic_file::write_atomic(path, bytes).map_err(|e| Error::io(path, e))
}
