//! Building the environment's settings and references from the constructor's arguments.

use std::path::{Path, PathBuf};

use a1_model::{Robot, RobotFolder};
use jump_data::JumpTrajectory;
use jump_env::{EnvSettings, JumpReference, NoisePreset};
use motor_limits::{LimitMode, MotorParams};
use serde::Serialize;
use serde::de::DeserializeOwned;

use crate::errors::{Error, Result};

/// Motor parameters: a preset name ("a1", "a1-lab-gear") or a JSON object of
/// [`MotorParams`] fields (missing fields keep the A1's values).
pub(crate) fn motor_params(preset: Option<&str>, json: Option<&str>) -> Result<MotorParams> {
    let mut params = match preset {
        None | Some("a1") => MotorParams::a1(),
        Some("a1-lab-gear") => MotorParams::a1_lab_gear(),
        Some(other) => {
            return Err(Error::UnknownName {
                kind: "motor parameters",
                name: other.to_owned(),
                known: "a1, a1-lab-gear".into(),
            });
        }
    };
    if let Some(json) = json {
        params = overlay(&params, json, "motor parameters")?;
    }
    Ok(params)
}

/// `base` with the JSON object `json` overlaid (see [`merge`]). An error names the field
/// that does not fit (e.g. `landing.settle_s`).
pub(crate) fn overlay<T: Serialize + DeserializeOwned>(
    base: &T,
    json: &str,
    what: &'static str,
) -> Result<T> {
    let settings_error = |path: String, source| Error::Settings { what, path, source };
    let value = serde_json::to_value(base).map_err(|e| settings_error(String::new(), e))?;
    let patch: serde_json::Value =
        serde_json::from_str(json).map_err(|e| settings_error(String::new(), e))?;
    let mut merged = value.clone();
    merge(&mut merged, patch.clone());
    serde_json::from_value(merged).map_err(|e| settings_error(culprit::<T>(&value, &patch), e))
}

/// The dotted path of the first field of `patch` that alone makes `base` fail to parse as `T`.
fn culprit<T: DeserializeOwned>(base: &serde_json::Value, patch: &serde_json::Value) -> String {
    let fails = |p: &serde_json::Value| {
        let mut v = base.clone();
        merge(&mut v, p.clone());
        serde_json::from_value::<T>(v).is_err()
    };
    let mut path = Vec::new();
    let mut current = patch.clone();
    // Narrow down one object level at a time: keep the single key whose sub-patch still fails.
    while let serde_json::Value::Object(map) = &current {
        let found = map.iter().find_map(|(k, v)| {
            let mut single = serde_json::Value::Object(serde_json::Map::new());
            let mut leaf = &mut single;
            for p in &path {
                leaf[p] = serde_json::Value::Object(serde_json::Map::new());
                leaf = &mut leaf[p];
            }
            leaf[k] = v.clone();
            fails(&single).then(|| (k.clone(), v.clone()))
        });
        match found {
            Some((k, v)) => {
                path.push(k);
                current = v;
            }
            None => break,
        }
    }
    path.join(".")
}

/// Overlays `patch` on `base` (objects merge key by key, anything else replaces).
fn merge(base: &mut serde_json::Value, patch: serde_json::Value) {
    match (base, patch) {
        (serde_json::Value::Object(b), serde_json::Value::Object(p)) => {
            for (k, v) in p {
                match b.get_mut(&k) {
                    Some(slot) => merge(slot, v),
                    None => {
                        b.insert(k, v);
                    }
                }
            }
        }
        (b, p) => *b = p,
    }
}

/// What the environment constructors accept.
#[derive(Debug, Default)]
pub(crate) struct EnvArgs<'a> {
    /// The robot folder (URDF + `robot.toml`); `None`: the bundled A1.
    pub(crate) robot: Option<&'a Path>,
    /// A JSON object overlaid on the robot's defaults ([`EnvSettings::for_robot`]; unknown
    /// fields are refused).
    pub(crate) settings_json: Option<&'a str>,
    /// A noise preset name; replaces `settings.noise`.
    pub(crate) noise: Option<&'a str>,
    /// The controller's limit mode; replaces `settings.controller.limit_mode`.
    pub(crate) limit_mode: Option<&'a str>,
    /// The plant's limit mode ("none" for no plant limits); replaces `settings.plant_limits`.
    pub(crate) plant_limits: Option<&'a str>,
}

impl EnvArgs<'_> {
    /// The robot folder.
    pub(crate) fn folder(&self) -> Result<RobotFolder> {
        Ok(match self.robot {
            Some(dir) => RobotFolder::load(dir)?,
            None => RobotFolder::a1(),
        })
    }

    /// The resolved settings for `folder` (validated by `JumpEnv::with_robot`).
    pub(crate) fn settings(&self, folder: &RobotFolder) -> Result<EnvSettings> {
        let mut settings = EnvSettings::for_robot(folder);
        if let Some(json) = self.settings_json {
            settings = overlay(&settings, json, "env settings")?;
        }
        if let Some(name) = self.noise {
            settings.noise = name.parse::<NoisePreset>()?.settings();
        }
        if let Some(name) = self.limit_mode {
            settings.controller.limit_mode = name.parse::<LimitMode>()?;
        }
        if let Some(name) = self.plant_limits {
            settings.plant_limits = match name {
                "none" => None,
                other => Some(other.parse::<LimitMode>()?),
            };
        }
        settings.validate()?;
        Ok(settings)
    }
}

/// A hold of the robot's home pose for `hold_seconds`: the reference when no trajectory is
/// given.
pub(crate) fn hold_references(robot: &Robot, hold_seconds: f64) -> Result<Vec<JumpReference>> {
    if !(hold_seconds.is_finite() && hold_seconds > 0.0 && hold_seconds <= 60.0) {
        return Err(Error::Argument {
            name: "hold_seconds",
            reason: format!("{hold_seconds} is not in (0, 60]"),
        });
    }
    Ok(vec![JumpReference::hold(
        robot,
        robot.home_pose(),
        hold_seconds,
    )])
}

/// References from jump-trajopt trajectory files: each path is a file (one reference, named
/// after the file) or a folder (its library, `*.json` files in name order).
/// A trajectory the optimizer did not prove converged is accepted when its constraint
/// violation (max norm) is at most `max_violation`.
pub(crate) fn trajectory_references(
    robot: &Robot,
    paths: &[PathBuf],
    max_violation: f64,
) -> Result<Vec<JumpReference>> {
    if !(max_violation.is_finite() && max_violation >= 0.0) {
        return Err(Error::Argument {
            name: "max_violation",
            reason: format!("{max_violation} must be finite and >= 0"),
        });
    }
    let mut references = Vec::new();
    for path in paths {
        if path.is_dir() {
            references.extend(jump_env::load_library(robot, path, max_violation)?);
        } else {
            let trajectory = JumpTrajectory::load(path)?;
            let name = path.file_stem().map_or_else(
                || path.display().to_string(),
                |s| s.to_string_lossy().into_owned(),
            );
            references.push(jump_env::from_trajectory(
                robot,
                &name,
                &trajectory,
                max_violation,
            )?);
        }
    }
    if references.is_empty() {
        return Err(Error::Argument {
            name: "trajectories",
            reason: "no trajectory files given".into(),
        });
    }
    Ok(references)
}
