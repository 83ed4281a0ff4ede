//! The model overlay: the identified effects written as a TOML file that simulators load on top
//! of the nominal model. Its `[scene]` table is a complete `sim_mujoco::SceneSettings` (so any
//! SceneSettings-based simulator can deserialize it directly); the actuator-level effects (delay,
//! strength, voltage and power limits), which SceneSettings cannot hold, are in `[effects]`
//! together with the scene-level ones, and [`Overlay::plant`] applies all of them.

use std::collections::BTreeMap;
use std::path::Path;

use serde::{Deserialize, Serialize};
use sim_mujoco::SceneSettings;

use crate::effects::{EffectKind, Effects};
use crate::error::{Error, Result};
use crate::log::write::write_atomic;
use crate::plant::{Plant, scene_settings};

/// Overlay schema version written by this build.
pub const OVERLAY_SCHEMA_VERSION: u32 = 1;

/// The identified model correction.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Overlay {
    /// Schema version (1).
    pub schema_version: u32,
    /// Where it came from (e.g. the log path).
    #[serde(default)]
    pub source: String,
    /// Every effect by name (`joint-friction = 0.8`, `actuation-delay = 0.005`, ...).
    pub effects: BTreeMap<String, f64>,
    /// The corrected scene (nominal settings with the scene-level effects applied).
    pub scene: SceneSettings,
}

impl Overlay {
    /// The overlay of `effects` on top of the `base` scene.
    pub fn new(base: &SceneSettings, effects: &Effects, source: impl Into<String>) -> Self {
        Self {
            schema_version: OVERLAY_SCHEMA_VERSION,
            source: source.into(),
            effects: effects
                .0
                .iter()
                .map(|(k, v)| (k.name().to_owned(), *v))
                .collect(),
            scene: scene_settings(base, effects),
        }
    }

    /// The effects, parsed.
    ///
    /// # Errors
    /// [`Error::EffectSpec`] for an unknown name.
    pub fn effects(&self) -> Result<Effects> {
        let mut e = Effects::nominal();
        for (k, v) in &self.effects {
            e.set(k.parse::<EffectKind>()?, *v);
        }
        Ok(e)
    }

    /// A plant with every effect (scene and actuator level). The scene comes from the effects on
    /// top of `self.scene` with the same values, so both agree.
    ///
    /// # Errors
    /// Effect names, simulator errors.
    pub fn plant(&self) -> Result<Plant> {
        Plant::new(&self.scene, &self.effects()?)
    }

    /// TOML text.
    ///
    /// # Errors
    /// [`Error::Format`] if serialization fails.
    pub fn to_toml(&self) -> Result<String> {
        let body = toml::to_string_pretty(self).map_err(|e| Error::Format {
            path: "overlay".into(),
            message: e.to_string(),
        })?;
        Ok(format!(
            "# jumpctl model overlay: the nominal A1 plus the effects identified by `jumpctl gap`.\n\
             # [scene] is a complete sim_mujoco::SceneSettings; [effects] lists every effect, including\n\
             # the actuator-level ones (delay, strength, voltage/power limits) that the scene cannot hold.\n{body}"
        ))
    }

    /// Writes the overlay atomically.
    ///
    /// # Errors
    /// [`Error::Io`], [`Error::Format`].
    pub fn write(&self, path: impl AsRef<Path>) -> Result<()> {
        write_atomic(path.as_ref(), self.to_toml()?.as_bytes())
    }

    /// Loads an overlay file.
    ///
    /// # Errors
    /// [`Error::Io`], [`Error::Format`] (bad TOML or an unknown schema version).
    pub fn load(path: impl AsRef<Path>) -> Result<Self> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
        let o: Self = toml::from_str(&text).map_err(|e| Error::Format {
            path: path.to_path_buf(),
            message: e.to_string(),
        })?;
        if o.schema_version != OVERLAY_SCHEMA_VERSION {
            return Err(Error::Format {
                path: path.to_path_buf(),
                message: format!(
                    "overlay schema_version {} is not {OVERLAY_SCHEMA_VERSION}",
                    o.schema_version
                ),
            });
        }
        o.effects()?;
        Ok(o)
    }
}
