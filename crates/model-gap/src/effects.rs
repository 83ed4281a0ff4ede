//! The physical effects the nominal model may lack: their names, units, nominal values, bounds
//! and meaning ([`EffectKind`]), and a set of them with values ([`Effects`]).
//!
//! The same [`Effects`] describes the hidden plant of `jumpctl record --plant-effect` and the
//! corrected model found by `jumpctl gap`, so both run through the same [`crate::plant::Plant`].

use std::collections::BTreeMap;
use std::fmt;
use std::str::FromStr;

use a1_model::{JointId, NUM_JOINTS};
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};

/// One physical effect with a single scalar parameter.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum EffectKind {
    /// `joint-friction`: Coulomb friction of every joint (N m), MuJoCo `frictionloss`.
    JointFriction,
    /// `joint-damping`: viscous damping of every joint (N m s/rad).
    JointDamping,
    /// `armature`: rotor inertia reflected to every joint (kg m^2).
    Armature,
    /// `actuation-delay`: transport delay between command and torque (s), linearly interpolated
    /// between ticks.
    ActuationDelay,
    /// `motor-strength`: torque-constant error, applied torque = scale x command (1).
    MotorStrength,
    /// `voltage-limit`: battery voltage (V) of the back-EMF limit `|alpha tau + beta qdot| <= V`
    /// (motor-limits, stage i of Algorithm 1, A1 motor constants).
    VoltageLimit,
    /// `power-limit`: battery power (W) shared by the 12 motors (motor-limits, stage ii; no
    /// voltage limit).
    PowerLimit,
    /// `payload`: extra mass (kg) rigidly attached to the trunk, at the position given by its
    /// companions [`EffectKind::PayloadX`], [`EffectKind::PayloadY`], [`EffectKind::PayloadZ`]
    /// (trunk origin when absent). Modelled as a point mass: its own inertia is that of a 2 cm
    /// solid sphere (`0.4 m r^2`, negligible), the offset's parallel-axis inertia `m d^2` is
    /// MuJoCo's (the body is welded to the trunk). A distributed payload's own inertia is not
    /// modelled.
    Payload,
    /// `payload-x`: the payload's position along the trunk's x axis (forward, m). Not a
    /// candidate of its own: fitted with `payload` ([`EffectKind::companions`]).
    PayloadX,
    /// `payload-y`: the payload's position along the trunk's y axis (left, m).
    PayloadY,
    /// `payload-z`: the payload's position along the trunk's z axis (up, m).
    PayloadZ,
    /// `foot-friction`: foot/ground sliding friction coefficient (1).
    FootFriction,
    /// `ground-softness`: MuJoCo `solref` time constant of the ground (s); larger is softer.
    GroundSoftness,
    /// Sensor side: the joint encoder reads the true angle plus this offset (rad). One effect
    /// per joint (an encoder calibration error is per joint); see [`EffectKind::encoder_joint`].
    /// `encoder-offset-fr-hip`: calibration offset of the FR hip encoder (rad).
    EncoderOffsetFrHip,
    /// `encoder-offset-fr-thigh`: calibration offset of the FR thigh encoder (rad).
    EncoderOffsetFrThigh,
    /// `encoder-offset-fr-calf`: calibration offset of the FR calf encoder (rad).
    EncoderOffsetFrCalf,
    /// `encoder-offset-fl-hip`: calibration offset of the FL hip encoder (rad).
    EncoderOffsetFlHip,
    /// `encoder-offset-fl-thigh`: calibration offset of the FL thigh encoder (rad).
    EncoderOffsetFlThigh,
    /// `encoder-offset-fl-calf`: calibration offset of the FL calf encoder (rad).
    EncoderOffsetFlCalf,
    /// `encoder-offset-rr-hip`: calibration offset of the RR hip encoder (rad).
    EncoderOffsetRrHip,
    /// `encoder-offset-rr-thigh`: calibration offset of the RR thigh encoder (rad).
    EncoderOffsetRrThigh,
    /// `encoder-offset-rr-calf`: calibration offset of the RR calf encoder (rad).
    EncoderOffsetRrCalf,
    /// `encoder-offset-rl-hip`: calibration offset of the RL hip encoder (rad).
    EncoderOffsetRlHip,
    /// `encoder-offset-rl-thigh`: calibration offset of the RL thigh encoder (rad).
    EncoderOffsetRlThigh,
    /// `encoder-offset-rl-calf`: calibration offset of the RL calf encoder (rad).
    EncoderOffsetRlCalf,
    /// `fr-calf-torque-offset`: a constant torque added on the FR calf (N m). Plant only: it is
    /// **not** in the candidate library and serves to test the "unexplained residual" outcome.
    FrCalfTorqueOffset,
}

/// Static description of an effect.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EffectInfo {
    /// The kebab-case name.
    pub name: &'static str,
    /// Unit of the parameter.
    pub unit: &'static str,
    /// The nominal model's value (`None` = the effect is absent, e.g. no voltage limit).
    pub nominal: Option<f64>,
    /// Bounds of the fit, and the range a value must lie in wherever effects are given
    /// ([`Effects::parse`], [`Effects::check`]).
    pub bounds: [f64; 2],
    /// Whether to search the bounds on a log scale.
    pub log_scale: bool,
    /// A typical value used in the tests (realistic magnitude of a deviation).
    pub typical: f64,
    /// The physical meaning, for the report.
    pub meaning: &'static str,
}

impl EffectKind {
    /// Every effect, candidates first.
    pub const ALL: [EffectKind; 26] = [
        EffectKind::JointFriction,
        EffectKind::JointDamping,
        EffectKind::Armature,
        EffectKind::ActuationDelay,
        EffectKind::MotorStrength,
        EffectKind::VoltageLimit,
        EffectKind::PowerLimit,
        EffectKind::Payload,
        EffectKind::PayloadX,
        EffectKind::PayloadY,
        EffectKind::PayloadZ,
        EffectKind::FootFriction,
        EffectKind::GroundSoftness,
        EffectKind::EncoderOffsetFrHip,
        EffectKind::EncoderOffsetFrThigh,
        EffectKind::EncoderOffsetFrCalf,
        EffectKind::EncoderOffsetFlHip,
        EffectKind::EncoderOffsetFlThigh,
        EffectKind::EncoderOffsetFlCalf,
        EffectKind::EncoderOffsetRrHip,
        EffectKind::EncoderOffsetRrThigh,
        EffectKind::EncoderOffsetRrCalf,
        EffectKind::EncoderOffsetRlHip,
        EffectKind::EncoderOffsetRlThigh,
        EffectKind::EncoderOffsetRlCalf,
        EffectKind::FrCalfTorqueOffset,
    ];

    /// The candidate library searched by the workflow (all but the plant-only test effects).
    pub const LIBRARY: [EffectKind; 22] = [
        EffectKind::JointFriction,
        EffectKind::JointDamping,
        EffectKind::Armature,
        EffectKind::ActuationDelay,
        EffectKind::MotorStrength,
        EffectKind::VoltageLimit,
        EffectKind::PowerLimit,
        EffectKind::Payload,
        EffectKind::FootFriction,
        EffectKind::GroundSoftness,
        EffectKind::EncoderOffsetFrHip,
        EffectKind::EncoderOffsetFrThigh,
        EffectKind::EncoderOffsetFrCalf,
        EffectKind::EncoderOffsetFlHip,
        EffectKind::EncoderOffsetFlThigh,
        EffectKind::EncoderOffsetFlCalf,
        EffectKind::EncoderOffsetRrHip,
        EffectKind::EncoderOffsetRrThigh,
        EffectKind::EncoderOffsetRrCalf,
        EffectKind::EncoderOffsetRlHip,
        EffectKind::EncoderOffsetRlThigh,
        EffectKind::EncoderOffsetRlCalf,
    ];

    /// The twelve encoder offsets (sensor-side effects), in a1-model joint order.
    pub const ENCODER_OFFSETS: [EffectKind; NUM_JOINTS] = [
        EffectKind::EncoderOffsetFrHip,
        EffectKind::EncoderOffsetFrThigh,
        EffectKind::EncoderOffsetFrCalf,
        EffectKind::EncoderOffsetFlHip,
        EffectKind::EncoderOffsetFlThigh,
        EffectKind::EncoderOffsetFlCalf,
        EffectKind::EncoderOffsetRrHip,
        EffectKind::EncoderOffsetRrThigh,
        EffectKind::EncoderOffsetRrCalf,
        EffectKind::EncoderOffsetRlHip,
        EffectKind::EncoderOffsetRlThigh,
        EffectKind::EncoderOffsetRlCalf,
    ];

    /// Parameters fitted together with this candidate (the payload's position with its mass):
    /// they mean nothing alone, so they are not candidates of their own and not in
    /// [`EffectKind::LIBRARY`].
    pub fn companions(self) -> &'static [EffectKind] {
        match self {
            Self::Payload => &[Self::PayloadX, Self::PayloadY, Self::PayloadZ],
            _ => &[],
        }
    }

    /// Whether this is a companion parameter of another effect (see
    /// [`EffectKind::companions`]).
    pub fn is_companion(self) -> bool {
        matches!(self, Self::PayloadX | Self::PayloadY | Self::PayloadZ)
    }

    /// The joint whose encoder this effect offsets, if it is an encoder offset.
    pub fn encoder_joint(self) -> Option<JointId> {
        Self::ENCODER_OFFSETS
            .iter()
            .position(|&k| k == self)
            .map(|i| JointId::ALL[i])
    }

    /// Whether the effect is on the sensor side (the robot moves as modelled, but is measured
    /// wrongly) rather than in the robot's physics.
    pub fn is_sensor_side(self) -> bool {
        self.encoder_joint().is_some()
    }

    /// Name, unit, nominal value, bounds and meaning.
    pub fn info(self) -> EffectInfo {
        let e = |name, unit, nominal, bounds, log_scale, typical, meaning| EffectInfo {
            name,
            unit,
            nominal,
            bounds,
            log_scale,
            typical,
            meaning,
        };
        match self {
            Self::JointFriction => e(
                "joint-friction",
                "N m",
                Some(NOMINAL_JOINT_FRICTION_NM),
                [0.0, 4.0],
                false,
                1.0,
                "Coulomb (dry) friction in every joint's gearbox and bearings: a torque of constant \
                 size opposing motion",
            ),
            Self::JointDamping => e(
                "joint-damping",
                "N m s/rad",
                Some(NOMINAL_JOINT_DAMPING),
                [0.0, 4.0],
                false,
                0.5,
                "viscous friction in every joint: a torque proportional to joint speed",
            ),
            Self::Armature => e(
                "armature",
                "kg m^2",
                Some(0.0),
                [0.0, 0.1],
                false,
                0.01,
                "rotor inertia reflected through the gearbox (gear ratio squared x rotor inertia)",
            ),
            Self::ActuationDelay => e(
                "actuation-delay",
                "s",
                Some(0.0),
                [0.0, 0.03],
                false,
                0.005,
                "transport delay between the torque command and the motor (bus, driver)",
            ),
            Self::MotorStrength => e(
                "motor-strength",
                "1",
                Some(1.0),
                [0.4, 1.6],
                false,
                0.8,
                "torque-constant error: the motors deliver this fraction of the commanded torque",
            ),
            Self::VoltageLimit => e(
                "voltage-limit",
                "V",
                None,
                [8.0, 40.0],
                false,
                21.5,
                "back-EMF voltage limit: the battery voltage caps |R tau/(K_tau g) + K_v g qdot| \
                 (high torque at high speed is unavailable)",
            ),
            Self::PowerLimit => e(
                "power-limit",
                "W",
                None,
                [50.0, 5000.0],
                true,
                1290.0,
                "battery power limit: when the 12 motors together demand more electrical power, \
                 all torques are scaled down",
            ),
            Self::Payload => e(
                "payload",
                "kg",
                Some(0.0),
                [0.0, 10.0],
                false,
                1.5,
                "unmodelled mass on the trunk (payload, battery, cables, trunk-mass error), a point \
                 mass at payload-x/y/z in the trunk frame",
            ),
            Self::PayloadX => e(
                "payload-x",
                "m",
                Some(0.0),
                [-0.2, 0.2],
                false,
                0.05,
                "the payload's position along the trunk's forward axis (fitted with payload)",
            ),
            Self::PayloadY => e(
                "payload-y",
                "m",
                Some(0.0),
                [-0.1, 0.1],
                false,
                0.02,
                "the payload's position along the trunk's left axis (fitted with payload)",
            ),
            Self::PayloadZ => e(
                "payload-z",
                "m",
                Some(0.0),
                [-0.1, 0.1],
                false,
                0.02,
                "the payload's height above the trunk origin (fitted with payload)",
            ),
            Self::FootFriction => e(
                "foot-friction",
                "1",
                Some(sim_mujoco::SceneSettings::default().foot_friction),
                [0.05, 1.5],
                true,
                0.3,
                "foot/ground sliding friction coefficient (feet slip when |f_t| > mu f_n)",
            ),
            Self::GroundSoftness => e(
                "ground-softness",
                "s",
                Some(sim_mujoco::SceneSettings::default().ground_solref[0]),
                [0.002, 0.2],
                true,
                0.06,
                "ground compliance: the contact's solref time constant (larger = softer ground, \
                 more sinking and bounce)",
            ),
            Self::EncoderOffsetFrHip
            | Self::EncoderOffsetFrThigh
            | Self::EncoderOffsetFrCalf
            | Self::EncoderOffsetFlHip
            | Self::EncoderOffsetFlThigh
            | Self::EncoderOffsetFlCalf
            | Self::EncoderOffsetRrHip
            | Self::EncoderOffsetRrThigh
            | Self::EncoderOffsetRrCalf
            | Self::EncoderOffsetRlHip
            | Self::EncoderOffsetRlThigh
            | Self::EncoderOffsetRlCalf => e(
                ENCODER_OFFSET_NAMES[self.encoder_joint().map_or(0, JointId::index)],
                "rad",
                Some(0.0),
                [-0.1, 0.1],
                false,
                0.03,
                "joint encoder calibration offset (sensor side): the robot moves as modelled, but \
                 this joint's measured angle is the true one plus the offset",
            ),
            Self::FrCalfTorqueOffset => e(
                "fr-calf-torque-offset",
                "N m",
                Some(0.0),
                [-10.0, 10.0],
                false,
                2.0,
                "a constant torque bias on the FR calf only (test effect outside the library)",
            ),
        }
    }

    /// The kebab-case name.
    pub fn name(self) -> &'static str {
        self.info().name
    }

    /// Whether the effect is part of the candidate library.
    pub fn in_library(self) -> bool {
        Self::LIBRARY.contains(&self)
    }

    /// Why this effect is no part of a corrected robot model, if it is not: a simulator given
    /// the overlay (jump-env's `EnvSettings::with_overlay`) leaves it out. The encoder offsets
    /// are sensor calibration errors, the FR calf torque offset is a plant-only test effect;
    /// every other effect is in the scene or the actuators.
    pub fn outside_robot_model(self) -> Option<&'static str> {
        if self.is_sensor_side() {
            Some(
                "a sensor calibration error: correct the robot's encoder zero (or its logs), the \
                 simulated robot itself is unchanged",
            )
        } else if self == Self::FrCalfTorqueOffset {
            Some("a plant-only test effect, never part of a corrected model")
        } else {
            None
        }
    }
}

/// Names of the encoder offsets, in a1-model joint order.
const ENCODER_OFFSET_NAMES: [&str; NUM_JOINTS] = [
    "encoder-offset-fr-hip",
    "encoder-offset-fr-thigh",
    "encoder-offset-fr-calf",
    "encoder-offset-fl-hip",
    "encoder-offset-fl-thigh",
    "encoder-offset-fl-calf",
    "encoder-offset-rr-hip",
    "encoder-offset-rr-thigh",
    "encoder-offset-rr-calf",
    "encoder-offset-rl-hip",
    "encoder-offset-rl-thigh",
    "encoder-offset-rl-calf",
];

/// Nominal joint Coulomb friction of the A1 URDF (N m).
pub const NOMINAL_JOINT_FRICTION_NM: f64 = 0.2;
/// Nominal joint damping of the A1 URDF (N m s/rad).
pub const NOMINAL_JOINT_DAMPING: f64 = 0.01;

impl fmt::Display for EffectKind {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

impl FromStr for EffectKind {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        let s = s.trim();
        Self::ALL
            .into_iter()
            .find(|k| k.name() == s)
            .ok_or_else(|| Error::EffectSpec {
                spec: s.to_owned(),
                reason: format!(
                    "unknown effect; known: {}",
                    Self::ALL.map(|k| k.name()).join(", ")
                ),
            })
    }
}

/// A set of effects with their values; an absent effect keeps the nominal model.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(transparent)]
pub struct Effects(pub BTreeMap<EffectKind, f64>);

impl Effects {
    /// No effect: the nominal model.
    pub fn nominal() -> Self {
        Self::default()
    }

    /// A single effect.
    pub fn single(kind: EffectKind, value: f64) -> Self {
        let mut e = Self::default();
        e.0.insert(kind, value);
        e
    }

    /// The value of `kind`, if set.
    pub fn get(&self, kind: EffectKind) -> Option<f64> {
        self.0.get(&kind).copied()
    }

    /// Sets `kind` to `value`.
    pub fn set(&mut self, kind: EffectKind, value: f64) {
        self.0.insert(kind, value);
    }

    /// The encoder offsets (rad) per joint, a1-model order (0 where not set).
    pub fn encoder_offsets_rad(&self) -> [f64; NUM_JOINTS] {
        std::array::from_fn(|j| self.get(EffectKind::ENCODER_OFFSETS[j]).unwrap_or(0.0))
    }

    /// Whether no effect is set.
    pub fn is_empty(&self) -> bool {
        self.0.is_empty()
    }

    /// Parses `name=value,name=value` (the `--plant-effect` syntax). An empty string is nominal.
    ///
    /// # Errors
    /// [`Error::EffectSpec`] for an unknown name, a missing `=`, a non-number, a value outside
    /// the effect's physical range, or a repeated name.
    pub fn parse(spec: &str) -> Result<Self> {
        let mut e = Self::default();
        for part in spec.split(',').map(str::trim).filter(|p| !p.is_empty()) {
            let bad = |reason: String| Error::EffectSpec {
                spec: part.to_owned(),
                reason,
            };
            let (k, v) = part
                .split_once('=')
                .ok_or_else(|| bad("expected name=value".into()))?;
            let kind: EffectKind = k.parse()?;
            let value: f64 = v
                .trim()
                .parse()
                .map_err(|_| bad(format!("{v:?} is not a number")))?;
            if let Err(reason) = in_range(kind, value) {
                return Err(bad(reason));
            }
            if e.0.insert(kind, value).is_some() {
                return Err(bad("effect given twice".into()));
            }
        }
        Ok(e)
    }

    /// Checks every value against its effect's physical range ([`EffectInfo::bounds`], e.g.
    /// `payload` from 0 to 10 kg, `voltage-limit` from 8 to 40 V), as [`Effects::parse`] does.
    ///
    /// # Errors
    /// [`Error::EffectSpec`] naming the first effect whose value is not finite or outside its
    /// range, with the range and unit.
    pub fn check(&self) -> Result<()> {
        for (&kind, &value) in &self.0 {
            in_range(kind, value).map_err(|reason| Error::EffectSpec {
                spec: format!("{kind}={value}"),
                reason,
            })?;
        }
        Ok(())
    }

    /// The `name=value,...` form, parseable by [`Effects::parse`].
    pub fn to_spec(&self) -> String {
        self.0
            .iter()
            .map(|(k, v)| format!("{k}={v}"))
            .collect::<Vec<_>>()
            .join(",")
    }
}

/// `Ok` if `value` is finite and inside `kind`'s bounds, else why not.
fn in_range(kind: EffectKind, value: f64) -> std::result::Result<(), String> {
    let [lo, hi] = kind.info().bounds;
    if value.is_finite() && (lo..=hi).contains(&value) {
        Ok(())
    } else {
        Err(format!(
            "{value} is outside the range [{lo}, {hi}] {}",
            kind.info().unit
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every effect's name is one string: serde name (also the overlay's key), `Display` and
    /// `FromStr`; an unknown name lists the known ones.
    #[test]
    fn effect_names_round_trip_through_from_str_display_and_serde() {
        for kind in EffectKind::ALL {
            let name = kind.to_string();
            assert_eq!(name, kind.name());
            assert_eq!(name.parse::<EffectKind>().unwrap(), kind);
            let json = serde_json::to_value(kind).unwrap();
            assert_eq!(json, serde_json::Value::String(name.clone()));
            assert_eq!(serde_json::from_value::<EffectKind>(json).unwrap(), kind);
        }
        let err = "joint-dampin"
            .parse::<EffectKind>()
            .unwrap_err()
            .to_string();
        assert!(
            err.contains("joint-dampin") && err.contains("joint-damping, armature"),
            "{err}"
        );
    }
}
