//! The model-gap workflow: record a simulated "measured" log with hidden effects, and analyse a
//! measured log (find, name and fit the effect the nominal model misses).

use std::path::PathBuf;

use model_gap::log::ReadOptions;
use model_gap::{Effects, GapSettings, RecordSettings, analyze, record, write_report};
use pyo3::prelude::*;

use crate::errors::{Error, Result};
use crate::settings::overlay;

fn to_json<T: serde::Serialize>(value: &T) -> Result<String> {
    serde_json::to_string(value).map_err(|source| Error::Settings {
        what: "gap result",
        path: String::new(),
        source,
    })
}

/// Records `settings.duration_s` of the excitation protocol on the simulated A1 with the hidden
/// `effects` (e.g. "joint-damping=0.5, payload=1.5") and writes the log (CSV, schema 1) to
/// `path`. Returns the number of samples.
#[pyfunction]
#[pyo3(signature = (path, effects="", settings_json=None))]
pub(crate) fn record_gap_log(
    py: Python<'_>,
    path: PathBuf,
    effects: &str,
    settings_json: Option<&str>,
) -> PyResult<usize> {
    let settings = match settings_json {
        Some(json) => overlay(&RecordSettings::default(), json, "record settings")?,
        None => RecordSettings::default(),
    };
    let effects = Effects::parse(effects).map_err(Error::Gap)?;
    let n = py.detach(|| -> Result<usize> {
        let log = record(&settings, &effects).map_err(Error::Gap)?;
        model_gap::log::write_log(&log, &path).map_err(Error::Gap)?;
        Ok(log.samples.len())
    })?;
    Ok(n)
}

/// Analyses the measured log at `path` (GIL released) and returns the `GapAnalysis` as JSON;
/// with `report_dir`, also writes the Markdown report, the model overlay, the JSON and the plots
/// there (their paths are added under `"files"`).
#[pyfunction]
#[pyo3(signature = (path, settings_json=None, report_dir=None, skip_corrupt_rows=false))]
pub(crate) fn analyze_gap_json(
    py: Python<'_>,
    path: PathBuf,
    settings_json: Option<&str>,
    report_dir: Option<PathBuf>,
    skip_corrupt_rows: bool,
) -> PyResult<String> {
    let settings = match settings_json {
        Some(json) => overlay(&GapSettings::default(), json, "gap settings")?,
        None => GapSettings::default(),
    };
    let options = ReadOptions {
        skip_corrupt_rows,
        ..ReadOptions::default()
    };
    let json = py.detach(|| -> Result<String> {
        let loaded = model_gap::log::read_log(&path, &options).map_err(Error::Gap)?;
        let analysis = analyze(&loaded.log, &settings).map_err(Error::Gap)?;
        let mut value = serde_json::to_value(&analysis).map_err(|source| Error::Settings {
            what: "gap result",
            path: String::new(),
            source,
        })?;
        value["skipped_rows"] = loaded.skipped.len().into();
        if let Some(dir) = &report_dir {
            let files = write_report(
                dir,
                &path.display().to_string(),
                &loaded.log,
                &loaded.skipped,
                &analysis,
                &settings.scene,
            )
            .map_err(Error::Gap)?;
            value["files"] = serde_json::json!({
                "report": files.report,
                "overlay": files.overlay,
                "json": files.json,
                "plots": files.plots,
            });
        }
        to_json(&value)
    })?;
    Ok(json)
}
