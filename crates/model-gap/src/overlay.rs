//! The model overlay: the identified effects written as a TOML file that simulators load on top
//! of the nominal model. Its `[scene]` table is a complete `sim_mujoco::SceneSettings` (so any
//! SceneSettings-based simulator can deserialize it directly); the actuator-level effects (delay,
//! strength, voltage and power limits), which SceneSettings cannot hold, are in `[effects]`
//! together with the scene-level ones, and [`Overlay::plant`] applies all of them.
//!
//! [`Overlay::env_settings`] maps an overlay onto jump-env's [`EnvSettings`] (what `jumpctl
//! eval` and training use) and says which effects the env cannot represent yet.

use std::collections::BTreeMap;
use std::path::Path;

use jump_env::EnvSettings;
use motor_limits::LimitMode;
use serde::{Deserialize, Serialize};
use sim_mujoco::SceneSettings;

use crate::effects::{EffectKind, Effects};
use crate::error::{Error, Result};
use crate::log::write::write_atomic;
use crate::plant::{Plant, scene_settings};

/// Options of [`Overlay::env_settings`].
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct EnvOverlayOptions {
    /// jump-env's plant limits use the controller's motor constants. With this set, an
    /// identified battery voltage or power becomes both the plant's limit (`plant_limits`)
    /// **and** what the controller believes (`controller.motor`), which is what an engineer who
    /// measured the battery would configure. Off: only the plant gets them.
    pub limits_into_controller: bool,
}

/// An effect the env cannot represent.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct UnsupportedEffect {
    /// The effect.
    pub kind: EffectKind,
    /// Its value (the effect's unit).
    pub value: f64,
    /// Why, and what jump-env would need.
    pub reason: String,
}

/// The env settings for an overlay, and what could not be carried over.
#[derive(Clone, Debug, PartialEq)]
pub struct EnvOverlay {
    /// The base settings with every representable effect applied.
    pub settings: EnvSettings,
    /// Effects applied.
    pub applied: Vec<EffectKind>,
    /// Effects left out, with the reason.
    pub unsupported: Vec<UnsupportedEffect>,
}

impl EnvOverlay {
    /// The settings if every effect was applied.
    ///
    /// # Errors
    /// [`Error::UnsupportedByEnv`] naming each effect left out and why.
    pub fn require_complete(self) -> Result<EnvSettings> {
        if self.unsupported.is_empty() {
            return Ok(self.settings);
        }
        Err(Error::UnsupportedByEnv {
            effects: self
                .unsupported
                .iter()
                .map(|u| {
                    format!(
                        "{} = {} {} ({})",
                        u.kind,
                        u.value,
                        u.kind.info().unit,
                        u.reason
                    )
                })
                .collect::<Vec<_>>()
                .join("; "),
        })
    }
}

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
    /// [`Error::EffectSpec`] for an unknown name or a value outside the effect's range
    /// ([`Effects::check`]).
    pub fn effects(&self) -> Result<Effects> {
        let mut e = Effects::nominal();
        for (k, v) in &self.effects {
            e.set(k.parse::<EffectKind>()?, *v);
        }
        e.check()?;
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

    /// jump-env settings with this overlay's effects on top of `base` (e.g.
    /// `EnvSettings::default()` or the settings `jumpctl eval` built). Only the **effects** are
    /// applied, to `base.scene` (its time step, blocks and platform stay): joint friction,
    /// damping, armature, payload, foot friction and ground softness go into the scene;
    /// actuation delay and motor strength into `plant_actuation`; an identified battery
    /// voltage or power becomes the plant's limit (`plant_limits`, with
    /// `plant_actuation.motor`), and also the controller's belief with
    /// [`EnvOverlayOptions::limits_into_controller`]. Only the plant-only test effect
    /// `fr-calf-torque-offset` is not representable.
    ///
    /// # Errors
    /// [`Error::EffectSpec`] for an unknown effect name.
    pub fn env_settings(
        &self,
        base: &EnvSettings,
        options: EnvOverlayOptions,
    ) -> Result<EnvOverlay> {
        let effects = self.effects()?;
        let mut settings = base.clone();
        settings.scene = scene_settings(&base.scene, &effects);
        let mut applied = Vec::new();
        let mut unsupported = Vec::new();
        let mut skip = |kind: EffectKind, value: f64, reason: &str| {
            unsupported.push(UnsupportedEffect {
                kind,
                value,
                reason: reason.to_owned(),
            });
        };
        let (v, p) = (
            effects.get(EffectKind::VoltageLimit),
            effects.get(EffectKind::PowerLimit),
        );
        for (&kind, &value) in &effects.0 {
            match kind {
                EffectKind::JointFriction
                | EffectKind::JointDamping
                | EffectKind::Armature
                | EffectKind::Payload
                | EffectKind::PayloadX
                | EffectKind::PayloadY
                | EffectKind::PayloadZ
                | EffectKind::FootFriction
                | EffectKind::GroundSoftness => applied.push(kind),
                EffectKind::VoltageLimit | EffectKind::PowerLimit => applied.push(kind),
                EffectKind::ActuationDelay => {
                    settings.plant_actuation.delay_s = value;
                    applied.push(kind);
                }
                EffectKind::MotorStrength => {
                    settings.plant_actuation.strength = value;
                    applied.push(kind);
                }
                EffectKind::EncoderOffsetFrHip
                | EffectKind::EncoderOffsetFrThigh
                | EffectKind::EncoderOffsetFrCalf
                | EffectKind::EncoderOffsetFlHip
                | EffectKind::EncoderOffsetFlThigh
                | EffectKind::EncoderOffsetFlCalf
                | EffectKind::EncoderOffsetRrHip
                | EffectKind::EncoderOffsetRrThigh
                | EffectKind::EncoderOffsetRrCalf
                | EffectKind::EncoderOffsetRlHip
                | EffectKind::EncoderOffsetRlThigh
                | EffectKind::EncoderOffsetRlCalf => skip(
                    kind,
                    value,
                    "a sensor calibration error: correct the robot's encoder zero (or its logs), \
                     the simulated robot itself is unchanged",
                ),
                EffectKind::FrCalfTorqueOffset => skip(
                    kind,
                    value,
                    "a plant-only test effect, never part of a corrected model",
                ),
            }
        }
        if v.is_some() || p.is_some() {
            // The identified battery: the plant's limits always; what the controller believes
            // too with `limits_into_controller`.
            let mut m = settings.controller.motor;
            if let Some(v) = v {
                m.battery_voltage_v = v;
            }
            if let Some(p) = p {
                m.battery_power_w = p;
            }
            if options.limits_into_controller {
                settings.controller.motor = m;
            } else {
                settings.plant_actuation.motor = Some(m);
            }
            let mode = if p.is_some() {
                LimitMode::VoltageAndPower
            } else {
                LimitMode::Voltage
            };
            settings.plant_limits = Some(match settings.plant_limits {
                Some(LimitMode::VoltageAndPower) => LimitMode::VoltageAndPower,
                _ => mode,
            });
        }
        Ok(EnvOverlay {
            settings,
            applied,
            unsupported,
        })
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
