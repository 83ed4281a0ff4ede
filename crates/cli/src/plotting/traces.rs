//! Episode traces written by `jumpctl eval --traces N` (`docs/trace-format.md`): the columns a
//! Figs. 7-9 style plot needs, and the sidecar's limits and phase times.

use std::path::{Path, PathBuf};

use anyhow::{Context, bail};
use serde::Deserialize;

use crate::commands::plot::plotting::table::Table;

/// The trace schema versions this reader understands: 2 added the foot positions and forces,
/// columns this reader does not use, so version-1 traces still plot.
pub(crate) const SCHEMA_VERSIONS: [u32; 2] = [1, 2];

/// The limits block of the sidecar.
#[derive(Clone, Debug, Deserialize)]
pub(crate) struct SidecarLimits {
    /// The controller's limit mode (kebab-case).
    pub(crate) mode: String,
    /// The plant's limit mode, if the plant obeyed limits.
    pub(crate) plant_mode: Option<String>,
    /// Per-joint torque limit (N m).
    pub(crate) torque_limit_nm: f64,
    /// Battery voltage (V).
    pub(crate) battery_voltage_v: f64,
    /// Battery power limit (W).
    pub(crate) battery_power_w: f64,
}

/// The parts of the JSON sidecar the plots use (other keys are ignored).
#[derive(Clone, Debug, Deserialize)]
pub(crate) struct Sidecar {
    /// One of [`SCHEMA_VERSIONS`].
    pub(crate) schema_version: u32,
    /// Reference (jump) name.
    pub(crate) reference: String,
    /// What chose the actions.
    #[serde(default)]
    pub(crate) policy: String,
    /// Flight start (s).
    pub(crate) flight_start_s: f64,
    /// Landing controller start (s).
    pub(crate) landing_start_s: f64,
    /// Limits.
    pub(crate) limits: SidecarLimits,
}

/// A vertical line: a phase that starts at `t_s`.
#[derive(Clone, Debug, PartialEq)]
pub(crate) struct PhaseStart {
    /// Name shown in the legend.
    pub(crate) name: &'static str,
    /// Time (s).
    pub(crate) t_s: f64,
}

/// The signals of one leg's thigh and calf motors and the total power.
#[derive(Clone, Debug)]
pub(crate) struct Trace {
    /// The CSV file.
    pub(crate) path: PathBuf,
    /// The sidecar.
    pub(crate) meta: Sidecar,
    /// Time (s).
    pub(crate) t_s: Vec<f64>,
    /// Thigh voltage demand (V).
    pub(crate) thigh_v: Vec<f64>,
    /// Thigh torque (N m).
    pub(crate) thigh_nm: Vec<f64>,
    /// Calf voltage demand (V).
    pub(crate) calf_v: Vec<f64>,
    /// Calf torque (N m).
    pub(crate) calf_nm: Vec<f64>,
    /// Total electrical power (W).
    pub(crate) power_w: Vec<f64>,
    /// Phase starts: rear-only contact (front feet off the ground, if it happens before the
    /// flight), flight, landing.
    pub(crate) phases: Vec<PhaseStart>,
}

/// Which torque (and power) columns a trace plot shows.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub(crate) enum TorqueSignal {
    /// `tau_req`: the controller's torque before any limit (power: of the commanded torque).
    Requested,
    /// `tau_cmd` and `power_cmd_w`: after the controller's limit mode.
    Commanded,
    /// `tau_app` and `power_app_w`: what the simulated motors applied.
    Applied,
}

/// The sidecar of `csv` (`episode_<k>.csv` -> `episode_<k>.json`).
pub(crate) fn sidecar_path(csv: &Path) -> PathBuf {
    csv.with_extension("json")
}

/// Reads a trace CSV and its sidecar for `leg` (`FR`, `FL`, `RR`, `RL`).
pub(crate) fn read_trace(csv: &Path, leg: &str, torque: TorqueSignal) -> anyhow::Result<Trace> {
    let json = sidecar_path(csv);
    let text = std::fs::read_to_string(&json).with_context(|| {
        format!(
            "reading {} (the sidecar of {}, with the limits and phase times)",
            json.display(),
            csv.display()
        )
    })?;
    let meta: Sidecar = serde_json::from_str(&text)
        .with_context(|| format!("{}: not a trace sidecar", json.display()))?;
    if !SCHEMA_VERSIONS.contains(&meta.schema_version) {
        bail!(
            "{}: schema_version {} (this jumpctl reads versions {SCHEMA_VERSIONS:?})",
            json.display(),
            meta.schema_version
        );
    }
    let l = &meta.limits;
    for (name, v) in [
        ("limits.torque_limit_nm", l.torque_limit_nm),
        ("limits.battery_voltage_v", l.battery_voltage_v),
        ("limits.battery_power_w", l.battery_power_w),
        ("flight_start_s", meta.flight_start_s),
        ("landing_start_s", meta.landing_start_s),
    ] {
        if !v.is_finite() {
            bail!("{}: {name} = {v} is not finite", json.display());
        }
    }
    let table = Table::read(csv)?;
    table.require_rows()?;
    let t_s = table.numbers("t_s")?;
    table.require_non_decreasing("t_s", &t_s)?;
    let (tau, power) = match torque {
        TorqueSignal::Requested => ("tau_req", "power_cmd_w"),
        TorqueSignal::Commanded => ("tau_cmd", "power_cmd_w"),
        TorqueSignal::Applied => ("tau_app", "power_app_w"),
    };
    let thigh_v = table.numbers(&format!("volt_{leg}_thigh_v"))?;
    let thigh_nm = table.numbers(&format!("{tau}_{leg}_thigh_nm"))?;
    let calf_v = table.numbers(&format!("volt_{leg}_calf_v"))?;
    let calf_nm = table.numbers(&format!("{tau}_{leg}_calf_nm"))?;
    let power_w = table.numbers(power)?;
    let mut phases = Vec::new();
    if let Some(t) = rear_only_contact_start(&table, &t_s, meta.flight_start_s)? {
        phases.push(PhaseStart {
            name: "rear-only contact",
            t_s: t,
        });
    }
    phases.push(PhaseStart {
        name: "flight",
        t_s: meta.flight_start_s,
    });
    phases.push(PhaseStart {
        name: "landing",
        t_s: meta.landing_start_s,
    });
    Ok(Trace {
        path: csv.to_path_buf(),
        meta,
        t_s,
        thigh_v,
        thigh_nm,
        calf_v,
        calf_nm,
        power_w,
        phases,
    })
}

/// The first tick before the flight at which both front feet are off the ground, after they
/// have touched it (the paper's "single-leg contact", about 520 ms in its Fig. 7).
fn rear_only_contact_start(
    table: &Table,
    t_s: &[f64],
    flight_start_s: f64,
) -> anyhow::Result<Option<f64>> {
    if !(table.has("contact_FR") && table.has("contact_FL")) {
        return Ok(None);
    }
    let fr = table.numbers("contact_FR")?;
    let fl = table.numbers("contact_FL")?;
    let mut touched = false;
    for ((&t, &r), &l) in t_s.iter().zip(&fr).zip(&fl) {
        if t >= flight_start_s {
            break;
        }
        let front_down = r > 0.5 || l > 0.5;
        if front_down {
            touched = true;
        } else if touched {
            return Ok(Some(t));
        }
    }
    Ok(None)
}

impl Trace {
    /// The legend text: the controller's limit mode, the plant's, and the jump.
    pub(crate) fn default_label(&self) -> String {
        let l = &self.meta.limits;
        let plant = l
            .plant_mode
            .as_deref()
            .map_or(String::new(), |p| format!(", plant {p}"));
        let policy = match self.meta.policy.as_str() {
            "" => String::new(),
            "feedforward" => " (feed-forward)".to_owned(),
            p => format!(
                " ({})",
                Path::new(p)
                    .parent()
                    .and_then(|d| d.file_name())
                    .map_or(p.into(), |d| d.to_string_lossy())
            ),
        };
        format!("{}{plant}, {}{policy}", l.mode, self.meta.reference)
    }
}
