//! The physical effects the nominal model may lack: their names, units, nominal values, bounds
//! and meaning ([`EffectKind`]), and a set of them with values ([`Effects`]).
//!
//! The same [`Effects`] describes the hidden plant of `jumpctl record --plant-effect` and the
//! corrected model found by `jumpctl gap`, so both run through the same [`crate::plant::Plant`].

use std::collections::BTreeMap;
use std::fmt;
use std::str::FromStr;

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
    /// `payload`: extra mass (kg) rigidly attached at the trunk origin.
    Payload,
    /// `foot-friction`: foot/ground sliding friction coefficient (1).
    FootFriction,
    /// `ground-softness`: MuJoCo `solref` time constant of the ground (s); larger is softer.
    GroundSoftness,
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
    /// Bounds of the fit.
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
    pub const ALL: [EffectKind; 11] = [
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
        EffectKind::FrCalfTorqueOffset,
    ];

    /// The candidate library searched by the workflow (all but the plant-only test effects).
    pub const LIBRARY: [EffectKind; 10] = [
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
    ];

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
                "unmodelled mass on the trunk (payload, battery, cables, trunk-mass error)",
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
}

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
            let [lo, hi] = kind.info().bounds;
            if !value.is_finite() || value < lo || value > hi {
                return Err(bad(format!(
                    "{value} is outside the range [{lo}, {hi}] {}",
                    kind.info().unit
                )));
            }
            if e.0.insert(kind, value).is_some() {
                return Err(bad("effect given twice".into()));
            }
        }
        Ok(e)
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
