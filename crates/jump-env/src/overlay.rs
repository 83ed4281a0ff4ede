//! A model overlay of `jumpctl gap` (model-gap's [`Overlay`]) on top of [`EnvSettings`]: the
//! corrected robot in the env that `jumpctl eval` and training run.

use model_gap::{EffectKind, Overlay, UnsupportedEffect};
use motor_limits::LimitMode;
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::settings::EnvSettings;

/// Options of [`EnvSettings::with_overlay`].
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct EnvOverlayOptions {
    /// The plant limits use the controller's motor constants. With this set, an identified
    /// battery voltage or power becomes both the plant's limit (`plant_limits`) **and** what
    /// the controller believes (`controller.motor`), which is what an engineer who measured the
    /// battery would configure. Off: only the plant gets them.
    pub limits_into_controller: bool,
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

impl EnvSettings {
    /// These settings with `overlay`'s effects on top (e.g. on `EnvSettings::default()` or the
    /// settings `jumpctl eval` built). Only the **effects** are applied, to `self.scene` (its
    /// time step, blocks and platform stay): joint friction, damping, armature, payload, foot
    /// friction and ground softness go into the scene; actuation delay and motor strength into
    /// `plant_actuation`; an identified battery voltage or power becomes the plant's limit
    /// (`plant_limits`, with `plant_actuation.motor`), and also the controller's belief with
    /// [`EnvOverlayOptions::limits_into_controller`]. The effects no robot model takes
    /// (model-gap's [`Overlay::robot_effects`]: encoder offsets, the plant-only test effect
    /// `fr-calf-torque-offset`) are left out, with their reason.
    ///
    /// # Errors
    /// [`Error::Overlay`] for an unknown effect name or a value out of range.
    pub fn with_overlay(
        &self,
        overlay: &Overlay,
        options: EnvOverlayOptions,
    ) -> Result<EnvOverlay> {
        let (effects, unsupported) = overlay.robot_effects().map_err(Error::Overlay)?;
        let mut settings = self.clone();
        settings.scene = model_gap::plant::scene_settings(&self.scene, &effects);
        let mut applied = Vec::new();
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
                // no part of a robot model: `robot_effects` lists them in `unsupported`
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
                | EffectKind::EncoderOffsetRlCalf
                | EffectKind::FrCalfTorqueOffset => {}
            }
        }
        let (v, p) = (
            effects.get(EffectKind::VoltageLimit),
            effects.get(EffectKind::PowerLimit),
        );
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
}
