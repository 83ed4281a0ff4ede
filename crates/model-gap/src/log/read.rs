//! Reading schema-1 logs, strictly by default.

use std::collections::HashMap;
use std::path::Path;

use a1_model::{JointId, Leg, NUM_JOINTS, NUM_LEGS};
use serde::{Deserialize, Serialize};

use super::schema::{
    BASE_COLUMNS, BATTERY_A, BATTERY_V, EXTRA_PREFIX, JOINT_QUANTITIES, SCHEMA_MAGIC,
    SUPPORTED_SCHEMA_VERSIONS, WRONG_UNITS, contact_column, joint_column, joint_label,
};
use super::{BASE_META_KEY, BaseMount, MeasuredLog, Sample};
use crate::error::{Error, Result};

/// How strictly to read a log.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ReadOptions {
    /// Skip rows that cannot be used (unparsable or non-finite fields, wrong field count,
    /// implausible values, time not increasing) instead of failing. Every skipped row is listed
    /// in [`LoadedLog::skipped`]. Header problems are always errors. Default: false.
    pub skip_corrupt_rows: bool,
    /// With `skip_corrupt_rows`, fail anyway when more rows than this are corrupt. Default 100.
    pub max_skipped_rows: usize,
    /// Largest log text read, plain or after gzip decompression (so a small compressed file
    /// cannot expand without bound). Default [`MAX_LOG_BYTES`].
    pub max_bytes: u64,
}

/// Default [`ReadOptions::max_bytes`]: 4 GiB, about two hours of the recorder's 1 kHz rows.
pub const MAX_LOG_BYTES: u64 = 4 << 30;

impl Default for ReadOptions {
    fn default() -> Self {
        Self {
            skip_corrupt_rows: false,
            max_skipped_rows: 100,
            max_bytes: MAX_LOG_BYTES,
        }
    }
}

/// A row the reader skipped, with the error it would otherwise have returned.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct SkippedRow {
    /// Line number in the file (1-based).
    pub line: usize,
    /// The error, as text.
    pub reason: String,
}

/// The result of reading a log.
#[derive(Clone, Debug, PartialEq)]
pub struct LoadedLog {
    /// The data.
    pub log: MeasuredLog,
    /// The schema version declared by the file.
    pub schema_version: u32,
    /// Rows skipped under [`ReadOptions::skip_corrupt_rows`] (empty otherwise).
    pub skipped: Vec<SkippedRow>,
}

/// The two bytes every gzip stream starts with (RFC 1952).
const GZIP_MAGIC: [u8; 2] = [0x1f, 0x8b];

/// Reads the log at `path`: plain text, or gzip-compressed (recognised by its first two bytes,
/// whatever the file is called, e.g. `run.csv.gz`).
///
/// # Errors
/// [`Error::Io`] (also for a corrupt or truncated gzip stream), [`Error::Csv`] for text that
/// is not UTF-8 (naming the line), and every format error of [`parse_log`].
pub fn read_log(path: impl AsRef<Path>, options: &ReadOptions) -> Result<LoadedLog> {
    let path = path.as_ref();
    let too_large = |what| Error::LogTooLarge {
        path: path.to_owned(),
        what,
        limit_bytes: options.max_bytes,
    };
    let size = std::fs::metadata(path)
        .map_err(|e| Error::io(path, e))?
        .len();
    if size > options.max_bytes {
        return Err(too_large("is"));
    }
    let raw = std::fs::read(path).map_err(|e| Error::io(path, e))?;
    let bytes = if raw.starts_with(&GZIP_MAGIC) {
        let mut out = Vec::new();
        let decoder = flate2::read::MultiGzDecoder::new(&raw[..]);
        std::io::Read::read_to_end(
            &mut std::io::Read::take(decoder, options.max_bytes.saturating_add(1)),
            &mut out,
        )
        .map_err(|e| {
            Error::io(
                path,
                std::io::Error::new(e.kind(), format!("decompressing gzip: {e}")),
            )
        })?;
        if out.len() as u64 > options.max_bytes {
            return Err(too_large("decompresses to"));
        }
        out
    } else {
        raw
    };
    let text = String::from_utf8(bytes).map_err(|e| {
        let at = e.utf8_error().valid_up_to();
        let bytes = e.as_bytes();
        Error::Csv {
            line: 1 + bytes[..at].iter().filter(|&&b| b == b'\n').count(),
            message: format!(
                "not valid UTF-8 text (byte {at}); a measured log is CSV text, plain or \
                 gzip-compressed"
            ),
        }
    })?;
    parse_log(&text, options)
}

/// Where each field of a [`Sample`] lives in a row.
struct Columns {
    names: Vec<String>,
    time: usize,
    joint: [[usize; NUM_JOINTS]; 3],
    base: [usize; BASE_COLUMNS.len()],
    contact: Option<[usize; NUM_LEGS]>,
    battery_v: Option<usize>,
    battery_a: Option<usize>,
}

/// Parses log text.
///
/// # Errors
/// [`Error::MissingSchemaLine`], [`Error::UnknownSchemaVersion`], [`Error::MissingColumn`],
/// [`Error::DuplicateColumn`], [`Error::WrongUnit`], [`Error::JointCount`],
/// [`Error::UnknownColumn`]; per row (unless skipped): [`Error::RowLength`], [`Error::Parse`],
/// [`Error::NonFinite`], [`Error::Implausible`], [`Error::NonMonotonicTime`]; and
/// [`Error::TooManyCorruptRows`], [`Error::NotEnoughData`] for a log without rows.
pub fn parse_log(text: &str, options: &ReadOptions) -> Result<LoadedLog> {
    let mut lines = text.lines().enumerate().map(|(i, l)| (i + 1, l.trim_end()));
    let (_, first) = lines.next().unwrap_or((1, ""));
    let schema_version = parse_schema_line(first)?;
    let mut log = MeasuredLog::default();
    // Metadata lines, then the header.
    let mut header = None;
    for (line, l) in lines.by_ref() {
        if let Some(rest) = l.strip_prefix('#') {
            if let Some((k, v)) = rest.split_once('=') {
                let (k, v) = (k.trim(), v.trim());
                if k == BASE_META_KEY {
                    BaseMount::parse(v).map_err(|reason| Error::BadMetadata {
                        line,
                        key: k.to_owned(),
                        value: v.to_owned(),
                        reason,
                    })?;
                }
                log.meta.insert(k.to_owned(), v.to_owned());
            }
            continue;
        }
        if l.trim().is_empty() {
            continue;
        }
        header = Some((line, l));
        break;
    }
    let Some((header_line, header_text)) = header else {
        return Err(Error::MissingColumn {
            line: 2,
            column: "time_s (no header line)".into(),
        });
    };
    let cols = parse_header(header_line, header_text)?;

    let mut skipped = Vec::new();
    for (line, l) in lines {
        if l.trim().is_empty() {
            continue;
        }
        let prev = log.samples.last().map(|s| s.time_s);
        match parse_row(&cols, line, l, prev) {
            Ok(s) => log.samples.push(s),
            Err(e) if options.skip_corrupt_rows => {
                skipped.push(SkippedRow {
                    line,
                    reason: e.to_string(),
                });
                if skipped.len() > options.max_skipped_rows {
                    return Err(Error::TooManyCorruptRows {
                        skipped: skipped.len(),
                        max: options.max_skipped_rows,
                        first: skipped[0].reason.clone(),
                    });
                }
            }
            Err(e) => return Err(e),
        }
    }
    if log.samples.is_empty() {
        return Err(Error::NotEnoughData {
            what: "the log has a header but no usable data rows".into(),
        });
    }
    if !skipped.is_empty() {
        tracing::warn!(count = skipped.len(), "skipped corrupt rows");
    }
    Ok(LoadedLog {
        log,
        schema_version,
        skipped,
    })
}

fn parse_schema_line(first: &str) -> Result<u32> {
    let Some(rest) = first.strip_prefix(SCHEMA_MAGIC) else {
        return Err(Error::MissingSchemaLine {
            found: first.chars().take(80).collect(),
        });
    };
    let Some(v) = rest.trim().strip_prefix("schema_version=") else {
        return Err(Error::MissingSchemaLine {
            found: first.chars().take(80).collect(),
        });
    };
    let v = v.trim();
    match v.parse::<u32>() {
        Ok(n) if SUPPORTED_SCHEMA_VERSIONS.contains(&n) => Ok(n),
        _ => Err(Error::UnknownSchemaVersion {
            line: 1,
            found: v.to_owned(),
            supported: SUPPORTED_SCHEMA_VERSIONS.to_vec(),
        }),
    }
}

fn parse_header(line: usize, text: &str) -> Result<Columns> {
    let names: Vec<String> = text.split(',').map(|s| s.trim().to_owned()).collect();
    let mut index: HashMap<&str, usize> = HashMap::new();
    for (i, n) in names.iter().enumerate() {
        if index.insert(n.as_str(), i).is_some() {
            return Err(Error::DuplicateColumn {
                line,
                column: n.clone(),
            });
        }
    }
    // Every column must be known, an extra, or it is reported.
    let mut known: Vec<String> = vec!["time_s".into()];
    for qi in 0..3 {
        known.extend(JointId::ALL.iter().map(|&id| joint_column(qi, id)));
    }
    known.extend(BASE_COLUMNS.iter().map(|s| (*s).to_owned()));
    known.extend(Leg::ALL.iter().map(|&l| contact_column(l)));
    known.push(BATTERY_V.into());
    known.push(BATTERY_A.into());
    let labels: Vec<String> = JointId::ALL.iter().map(|&id| joint_label(id)).collect();
    let mut joint_like: [Vec<String>; 3] = Default::default();
    for n in &names {
        if n.starts_with(EXTRA_PREFIX) || known.contains(n) {
            continue;
        }
        // Right quantity, wrong unit?
        for (qi, q) in JOINT_QUANTITIES.iter().enumerate() {
            if let Some(rest) = n.strip_prefix(q.prefix) {
                if let Some(label) = labels.iter().find(|l| {
                    rest.strip_prefix(l.as_str())
                        .is_some_and(|u| u.starts_with('_') || u.is_empty())
                }) {
                    return Err(Error::WrongUnit {
                        line,
                        column: n.clone(),
                        expected: format!("{}{label}{}", q.prefix, q.unit),
                    });
                }
                if rest.ends_with(q.unit) {
                    joint_like[qi].push(n.clone());
                }
            }
        }
        for base in BASE_COLUMNS {
            let stem = base
                .strip_suffix("_m_s")
                .or_else(|| base.strip_suffix("_rad_s"))
                .or_else(|| base.strip_suffix("_m"))
                .unwrap_or(base);
            if stem.starts_with("quat") {
                continue;
            }
            if WRONG_UNITS.iter().any(|u| n.strip_prefix(stem) == Some(*u)) {
                return Err(Error::WrongUnit {
                    line,
                    column: n.clone(),
                    expected: base.to_owned(),
                });
            }
        }
        if n == "time_ms" || n == "time_us" || n == "time" {
            return Err(Error::WrongUnit {
                line,
                column: n.clone(),
                expected: "time_s".into(),
            });
        }
    }
    let find = |c: &str| index.get(c).copied();
    let mut joint = [[0; NUM_JOINTS]; 3];
    for (qi, q) in JOINT_QUANTITIES.iter().enumerate() {
        let present: Vec<String> = JointId::ALL
            .iter()
            .map(|&id| joint_column(qi, id))
            .filter(|c| index.contains_key(c.as_str()))
            .collect();
        if present.len() != NUM_JOINTS || !joint_like[qi].is_empty() {
            let mut columns = present.clone();
            columns.extend(joint_like[qi].iter().cloned());
            return Err(Error::JointCount {
                line,
                quantity: q.name,
                found: columns.len(),
                columns,
            });
        }
        for id in JointId::ALL {
            joint[qi][id.index()] = find(&joint_column(qi, id)).unwrap_or_default();
        }
    }
    let required = |c: &str| {
        find(c).ok_or_else(|| Error::MissingColumn {
            line,
            column: c.to_owned(),
        })
    };
    let time = required("time_s")?;
    let mut base = [0; BASE_COLUMNS.len()];
    for (i, c) in BASE_COLUMNS.iter().enumerate() {
        base[i] = required(c)?;
    }
    for n in &names {
        if !n.starts_with(EXTRA_PREFIX) && !known.contains(n) {
            return Err(Error::UnknownColumn {
                line,
                column: n.clone(),
            });
        }
    }
    let contact_cols: Vec<Option<usize>> =
        Leg::ALL.iter().map(|&l| find(&contact_column(l))).collect();
    let contact = match contact_cols.iter().filter(|c| c.is_some()).count() {
        0 => None,
        NUM_LEGS => Some([0, 1, 2, 3].map(|i| contact_cols[i].unwrap_or_default())),
        _ => {
            let missing = Leg::ALL
                .iter()
                .zip(&contact_cols)
                .find(|(_, c)| c.is_none())
                .map(|(&l, _)| contact_column(l))
                .unwrap_or_default();
            return Err(Error::MissingColumn {
                line,
                column: format!("{missing} (contact columns come as all four or none)"),
            });
        }
    };
    let battery_v = find(BATTERY_V);
    let battery_a = find(BATTERY_A);
    drop(index);
    Ok(Columns {
        names,
        time,
        joint,
        base,
        contact,
        battery_v,
        battery_a,
    })
}

fn parse_row(cols: &Columns, line: usize, text: &str, prev_time: Option<f64>) -> Result<Sample> {
    let fields: Vec<&str> = text.split(',').map(str::trim).collect();
    if fields.len() != cols.names.len() {
        return Err(Error::RowLength {
            line,
            expected: cols.names.len(),
            found: fields.len(),
        });
    }
    let num = |i: usize| -> Result<f64> {
        let t = fields[i];
        let v: f64 = t.parse().map_err(|_| Error::Parse {
            line,
            column: cols.names[i].clone(),
            text: t.to_owned(),
        })?;
        if !v.is_finite() {
            return Err(Error::NonFinite {
                line,
                column: cols.names[i].clone(),
                text: t.to_owned(),
            });
        }
        Ok(v)
    };
    let bounded = |i: usize, max: f64, reason: &'static str| -> Result<f64> {
        let v = num(i)?;
        if v.abs() > max {
            return Err(Error::Implausible {
                line,
                column: cols.names[i].clone(),
                value: v,
                reason,
            });
        }
        Ok(v)
    };
    let time_s = num(cols.time)?;
    if let Some(p) = prev_time
        && time_s <= p
    {
        return Err(Error::NonMonotonicTime {
            line,
            time_s,
            previous_s: p,
        });
    }
    let mut s = Sample::at_rest(time_s, [0.0; 3], [0.0; NUM_JOINTS]);
    for j in 0..NUM_JOINTS {
        s.q_rad[j] = bounded(
            cols.joint[0][j],
            4.0 * std::f64::consts::PI,
            "joint angle beyond 4 pi rad; degrees in a radian column?",
        )?;
        s.qd_rad_s[j] = bounded(
            cols.joint[1][j],
            200.0,
            "joint speed beyond 200 rad/s; deg/s or rpm in a rad/s column?",
        )?;
        s.tau_cmd_nm[j] = bounded(
            cols.joint[2][j],
            1000.0,
            "torque beyond 1000 N m; wrong unit?",
        )?;
    }
    for k in 0..3 {
        s.base_pos_m[k] = bounded(cols.base[k], 1.0e4, "position beyond 10 km; mm?")?;
        s.base_lin_vel_m_s[k] = bounded(cols.base[7 + k], 100.0, "speed beyond 100 m/s")?;
        s.base_ang_vel_rad_s[k] = bounded(
            cols.base[10 + k],
            200.0,
            "angular speed beyond 200 rad/s; deg/s?",
        )?;
    }
    for k in 0..4 {
        s.base_quat_wxyz[k] = num(cols.base[3 + k])?;
    }
    let norm = s.base_quat_wxyz.iter().map(|x| x * x).sum::<f64>().sqrt();
    if !(0.9..=1.1).contains(&norm) {
        return Err(Error::Implausible {
            line,
            column: cols.names[cols.base[3]].clone(),
            value: norm,
            reason: "the quaternion (quat_w, quat_x, quat_y, quat_z) is not of unit norm",
        });
    }
    for q in &mut s.base_quat_wxyz {
        *q /= norm;
    }
    if let Some(cc) = cols.contact {
        let mut c = [false; NUM_LEGS];
        for (leg, &i) in cc.iter().enumerate() {
            c[leg] = match fields[i] {
                "1" | "true" => true,
                "0" | "false" => false,
                t => {
                    return Err(Error::Parse {
                        line,
                        column: cols.names[i].clone(),
                        text: format!("{t} (contacts are 0 or 1)"),
                    });
                }
            };
        }
        s.foot_contact = Some(c);
    }
    if let Some(i) = cols.battery_v {
        s.battery_v = Some(num(i)?);
    }
    if let Some(i) = cols.battery_a {
        s.battery_a = Some(num(i)?);
    }
    Ok(s)
}
