//! The model overlay: the identified effects written as a TOML file that simulators load on top
//! of the nominal model. Its `[scene]` table is a complete `sim_mujoco::SceneSettings` (so any
//! SceneSettings-based simulator can deserialize it directly); the actuator-level effects (delay,
//! strength, voltage and power limits), which SceneSettings cannot hold, are in `[effects]`
//! together with the scene-level ones, and [`Overlay::plant`] applies all of them.
//!
//! [`Overlay::robot_effects`] splits the effects into those of the corrected robot and those no
//! robot model takes (sensor calibration, test effects); jump-env's `EnvSettings::with_overlay`
//! maps the former onto the env's settings (what `jumpctl eval` and training use).

use std::collections::BTreeMap;
use std::path::Path;

use serde::{Deserialize, Serialize};
use sim_mujoco::SceneSettings;

use crate::effects::{EffectKind, Effects};
use crate::error::{Error, Result};
use crate::log::write::write_atomic;
use crate::plant::{Plant, scene_settings};

/// An effect of an overlay that is no part of a corrected robot model, with the reason
/// ([`EffectKind::outside_robot_model`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct UnsupportedEffect {
    /// The effect.
    pub kind: EffectKind,
    /// Its value (the effect's unit).
    pub value: f64,
    /// Why it is left out.
    pub reason: String,
}

/// Overlay schema version written by this build.
pub const OVERLAY_SCHEMA_VERSION: u32 = 1;

/// The identified model correction.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Overlay {
    /// Schema version (1).
    pub schema_version: u32,
    /// The robot whose nominal model the effects correct (its `robot.toml` name; an overlay
    /// without the key is the A1's, the only robot before robots were folders). Applying it to
    /// another robot is refused ([`Overlay::check_robot`]).
    #[serde(default = "a1_name")]
    pub robot: String,
    /// Where it came from (e.g. the log path).
    #[serde(default)]
    pub source: String,
    /// Every effect by name (`joint-friction = 0.8`, `actuation-delay = 0.005`, ...).
    pub effects: BTreeMap<String, f64>,
    /// The corrected scene (nominal settings with the scene-level effects applied).
    pub scene: SceneSettings,
}

/// The robot of an overlay that does not name one.
fn a1_name() -> String {
    "a1".to_owned()
}

impl Overlay {
    /// The overlay of `effects` on top of `robot`'s `base` scene.
    pub fn new(
        robot: &str,
        base: &SceneSettings,
        effects: &Effects,
        source: impl Into<String>,
    ) -> Self {
        Self {
            schema_version: OVERLAY_SCHEMA_VERSION,
            robot: robot.to_owned(),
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

    /// Refuses the overlay for a robot other than its own.
    ///
    /// # Errors
    /// [`Error::InvalidSetting`] (`robot`) naming both robots.
    pub fn check_robot(&self, robot: &str) -> Result<()> {
        if self.robot == robot {
            return Ok(());
        }
        Err(Error::InvalidSetting {
            field: "robot",
            reason: format!(
                "the model overlay corrects robot `{}`, not robot `{robot}`",
                self.robot
            ),
        })
    }

    /// `robot` with every effect (scene and actuator level): its URDF and motor constants
    /// ([`Plant::for_robot`]). The scene comes from the effects on top of `self.scene` with the
    /// same values, so both agree.
    ///
    /// # Errors
    /// [`Overlay::check_robot`], effect names, simulator errors.
    pub fn plant(&self, robot: &a1_model::RobotFolder) -> Result<Plant> {
        self.check_robot(robot.name())?;
        Plant::for_robot(robot, &self.scene, &self.effects()?)
    }

    /// The effects of the corrected robot (scene and actuators), and the ones that are no part
    /// of a robot model with the reason ([`EffectKind::outside_robot_model`]): what a simulator
    /// given this overlay applies, and what it leaves out (jump-env's
    /// `EnvSettings::with_overlay`).
    ///
    /// # Errors
    /// [`Error::EffectSpec`] for an unknown effect name or a value out of range.
    pub fn robot_effects(&self) -> Result<(Effects, Vec<UnsupportedEffect>)> {
        let mut robot = Effects::nominal();
        let mut left_out = Vec::new();
        for (&kind, &value) in &self.effects()?.0 {
            match kind.outside_robot_model() {
                Some(reason) => left_out.push(UnsupportedEffect {
                    kind,
                    value,
                    reason: reason.to_owned(),
                }),
                None => robot.set(kind, value),
            }
        }
        Ok((robot, left_out))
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
            "# jumpctl model overlay: the nominal `{}` plus the effects identified by `jumpctl gap`.\n\
             # [scene] is a complete sim_mujoco::SceneSettings; [effects] lists every effect, including\n\
             # the actuator-level ones (delay, strength, voltage/power limits) that the scene cannot hold.\n{body}",
            self.robot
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

#[cfg(test)]
mod tests {
    use super::*;

    /// The scene and actuator effects are the corrected robot's; the encoder offsets and the
    /// plant-only test effect are left out, each with its reason.
    #[test]
    fn robot_effects_leave_out_sensor_and_test_effects_with_their_reason() {
        let effects = Effects::parse(
            "joint-damping=0.3,actuation-delay=0.005,power-limit=1000,\
             encoder-offset-fr-hip=0.01,fr-calf-torque-offset=1",
        )
        .unwrap();
        let overlay = Overlay::new("a1", &SceneSettings::default(), &effects, "test");
        let (robot, left_out) = overlay.robot_effects().unwrap();
        assert_eq!(
            robot.0.keys().copied().collect::<Vec<_>>(),
            [
                EffectKind::JointDamping,
                EffectKind::ActuationDelay,
                EffectKind::PowerLimit
            ]
        );
        let kinds: Vec<EffectKind> = left_out.iter().map(|u| u.kind).collect();
        assert_eq!(
            kinds,
            [
                EffectKind::EncoderOffsetFrHip,
                EffectKind::FrCalfTorqueOffset
            ]
        );
        assert_eq!(left_out[0].value, 0.01);
        assert!(left_out[0].reason.contains("sensor calibration"));
        assert!(left_out[1].reason.contains("plant-only test effect"));
        for kind in EffectKind::ALL {
            let outside = kind.outside_robot_model().is_some();
            assert_eq!(
                outside,
                kind.is_sensor_side() || kind == EffectKind::FrCalfTorqueOffset,
                "{kind}"
            );
        }
    }
}
