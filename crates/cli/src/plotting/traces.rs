//! Episode traces written by `jumpctl eval --traces N` (`docs/trace-format.md`): the columns a
//! Figs. 7-9 style plot needs, and the sidecar's limits and phase times (jump-data's
//! [`TraceMeta`]).

use std::path::{Path, PathBuf};

use anyhow::Context;
use jump_data::TraceMeta;

use crate::commands::plot::plotting::table::Table;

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
    pub(crate) meta: TraceMeta,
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

/// Reads a trace CSV and its sidecar for `leg` (`FR`, `FL`, `RR`, `RL`). The sidecar may be of
/// any schema version jump-data reads (`TRACE_SCHEMA_VERSIONS_READ`: version 2 added CSV
/// columns this reader does not use, so version-1 traces still plot).
pub(crate) fn read_trace(csv: &Path, leg: &str, torque: TorqueSignal) -> anyhow::Result<Trace> {
    let json = TraceMeta::path_of(csv);
    let text = std::fs::read_to_string(&json).with_context(|| {
        format!(
            "reading {} (the sidecar of {}, with the limits and phase times)",
            json.display(),
            csv.display()
        )
    })?;
    let meta = TraceMeta::from_json_str(&text, &json)?;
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

#[cfg(test)]
mod tests {
    use super::*;

    /// A sidecar as `jumpctl eval` writes it, without the `policy` key (which the reader has
    /// always let default to empty).
    fn sidecar(version: u32) -> String {
        format!(
            r#"{{"schema_version": {version}, "reference": "jump_x0.60_z0.20", "seed": 3,
            "noise": {{"block_heights_m": [0, 0, 0, 0], "mass_scale": 1, "inertia_scale": 1}},
            "blocks": [], "platform": null, "goal": {{"x_m": 0.6, "z_m": 0.2, "pitch_rad": 0}},
            "flight_start_s": 0.002, "landing_start_s": 0.003,
            "limits": {{"mode": "voltage", "plant_mode": "voltage-and-power",
                        "torque_limit_nm": 33.5, "battery_voltage_v": 21.5,
                        "battery_power_w": 1290.0}}, "report": null}}"#
        )
    }

    #[test]
    fn sidecars_of_schema_1_and_2_read_and_others_are_refused() {
        let dir = tempfile::tempdir().unwrap();
        let csv = dir.path().join("episode_0.csv");
        // the columns of a version-1 trace this plot reads (no foot or force columns)
        std::fs::write(
            &csv,
            "t_s,volt_FR_thigh_v,tau_cmd_FR_thigh_nm,volt_FR_calf_v,tau_cmd_FR_calf_nm,power_cmd_w\n\
             0.001,1,2,3,4,5\n0.002,1,2,3,4,5\n",
        )
        .unwrap();
        let json = TraceMeta::path_of(&csv);
        for version in [1, 2] {
            std::fs::write(&json, sidecar(version)).unwrap();
            let t = read_trace(&csv, "FR", TorqueSignal::Commanded).unwrap();
            assert_eq!(t.meta.schema_version, version);
            assert_eq!(t.meta.policy, "");
            assert_eq!(
                t.default_label(),
                "voltage, plant voltage-and-power, jump_x0.60_z0.20"
            );
            assert_eq!(t.thigh_nm, [2.0, 2.0]);
            assert_eq!(t.phases.len(), 2, "{:?}", t.phases);
        }
        std::fs::write(&json, sidecar(3)).unwrap();
        let err = read_trace(&csv, "FR", TorqueSignal::Commanded)
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("episode_0.json") && err.contains("schema_version 3"),
            "{err}"
        );
        assert!(err.contains("[1, 2]"), "{err}");
        std::fs::write(&json, sidecar(2).replace("\"mode\": \"voltage\",", "")).unwrap();
        let err = read_trace(&csv, "FR", TorqueSignal::Commanded)
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("episode_0.json") && err.contains("missing field `mode`"),
            "{err}"
        );
    }
}
