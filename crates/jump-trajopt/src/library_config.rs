//! The library's per-goal exceptions as data: [`LibraryConfig`], read from a TOML file (the
//! committed one, `assets/trajectories/library.toml`, is compiled in as
//! [`LibraryConfig::builtin`]).

use std::path::Path;
use std::sync::LazyLock;

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::settings::{NlpMethod, TrajoptSettings};
use jump_data::JumpGoal;

/// The committed library file.
const BUILTIN_TOML: &str = include_str!("../../../assets/trajectories/library.toml");

/// Two goals are the same when both coordinates agree within this, m.
const GOAL_MATCH_TOLERANCE_M: f64 = 1e-9;

/// What one goal of the library changes over the base settings (a `[[goal]]` of the file).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GoalOverrides {
    /// The goal's forward distance, m.
    pub x_m: f64,
    /// The goal's platform height, m.
    pub z_m: f64,
    /// The NLP method (replaces `sqp.method`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub method: Option<NlpMethod>,
    /// Duration of the rear-leg push, s (replaces `phases.rear_contact_s`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rear_contact_s: Option<f64>,
    /// Plan this far below the battery's power limit, W (`motor.battery_power_w` of the base
    /// minus this).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub power_headroom_w: Option<f64>,
    /// Bound on each motor's torque rate, N m/s, where the base leaves
    /// `torque_rate_limit_nm_per_s` unset.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub torque_rate_limit_nm_per_s: Option<f64>,
    /// Unloading rate before lift-off, N/s, where the base leaves `liftoff_unload_n_per_s`
    /// unset.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub liftoff_unload_n_per_s: Option<f64>,
}

impl GoalOverrides {
    /// Whether these overrides are for `goal`.
    pub fn matches(&self, goal: JumpGoal) -> bool {
        (goal.x_m - self.x_m).abs() < GOAL_MATCH_TOLERANCE_M
            && (goal.z_m - self.z_m).abs() < GOAL_MATCH_TOLERANCE_M
    }

    /// Applies the overrides to `s`, a copy of `base` (which the "where the base leaves it
    /// unset" rules and the power headroom read).
    fn apply(&self, base: &TrajoptSettings, s: &mut TrajoptSettings) {
        if let Some(m) = self.method {
            s.sqp.method = m;
        }
        if let Some(t) = self.rear_contact_s {
            s.phases.rear_contact_s = t;
        }
        if let Some(h) = self.power_headroom_w {
            s.motor.battery_power_w = base.motor.battery_power_w - h;
        }
        if let Some(r) = self.torque_rate_limit_nm_per_s {
            s.torque_rate_limit_nm_per_s = base.torque_rate_limit_nm_per_s.or(Some(r));
        }
        if let Some(r) = self.liftoff_unload_n_per_s {
            s.liftoff_unload_n_per_s = base.liftoff_unload_n_per_s.or(Some(r));
        }
    }

    /// The numbers with their names, for the checks.
    fn values(&self) -> [(&'static str, Option<f64>); 6] {
        [
            ("x_m", Some(self.x_m)),
            ("z_m", Some(self.z_m)),
            ("rear_contact_s", self.rear_contact_s),
            ("power_headroom_w", self.power_headroom_w),
            (
                "torque_rate_limit_nm_per_s",
                self.torque_rate_limit_nm_per_s,
            ),
            ("liftoff_unload_n_per_s", self.liftoff_unload_n_per_s),
        ]
    }
}

/// What the library changes when the base settings plan with the NLP interior point (the
/// file's `[interior_point]`), on top of [`LibraryConfig::goals`].
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct InteriorPointOverrides {
    /// Weight of the integrated squared joint accelerations of every jump, s^3/rad^2, where the
    /// base's weight is 0 (off).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub joint_accel_sq: Option<f64>,
    /// Per-goal overrides (`[[interior_point.goal]]`).
    #[serde(rename = "goal")]
    pub goals: Vec<GoalOverrides>,
}

/// The per-goal settings of a jump library: which goals are planned with settings of their own,
/// and how they differ from the base settings (see [`crate::library_settings`] for why the
/// committed library's exceptions exist).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct LibraryConfig {
    /// Per-goal overrides (`[[goal]]`), whatever the method.
    #[serde(rename = "goal")]
    pub goals: Vec<GoalOverrides>,
    /// Extra overrides when the base settings plan with the NLP interior point.
    pub interior_point: InteriorPointOverrides,
}

static BUILTIN: LazyLock<LibraryConfig> = LazyLock::new(|| {
    LibraryConfig::from_toml_str(BUILTIN_TOML, "assets/trajectories/library.toml")
        // a unit test parses the committed file: it cannot fail here
        .unwrap_or_else(|e| panic!("the compiled-in library config: {e}"))
});

impl LibraryConfig {
    /// The committed library file, `assets/trajectories/library.toml`, compiled in.
    pub fn builtin() -> &'static LibraryConfig {
        &BUILTIN
    }

    /// Parses and checks a library config; `origin` names it in errors.
    ///
    /// # Errors
    /// [`Error::LibraryConfig`] for TOML that does not parse into the format (unknown keys
    /// included), a non-finite or negative number, or a goal listed twice in one section.
    pub fn from_toml_str(text: &str, origin: &str) -> Result<Self> {
        let bad = |reason: String| Error::LibraryConfig {
            origin: origin.to_owned(),
            reason,
        };
        let config: LibraryConfig = toml::from_str(text).map_err(|e| bad(e.to_string()))?;
        for (section, goals) in [
            ("goal", &config.goals),
            ("interior_point.goal", &config.interior_point.goals),
        ] {
            for (i, g) in goals.iter().enumerate() {
                for (name, v) in g.values() {
                    if let Some(v) = v.filter(|v| !(v.is_finite() && *v >= 0.0)) {
                        return Err(bad(format!(
                            "[[{section}]] {}: {name} = {v} must be finite and >= 0",
                            i + 1
                        )));
                    }
                }
                if goals[..i].iter().any(|h| {
                    h.matches(JumpGoal {
                        x_m: g.x_m,
                        z_m: g.z_m,
                    })
                }) {
                    return Err(bad(format!(
                        "[[{section}]]: goal x_m = {}, z_m = {} is listed twice",
                        g.x_m, g.z_m
                    )));
                }
            }
        }
        if let Some(w) = config
            .interior_point
            .joint_accel_sq
            .filter(|w| !(w.is_finite() && *w >= 0.0))
        {
            return Err(bad(format!(
                "[interior_point] joint_accel_sq = {w} must be finite and >= 0"
            )));
        }
        Ok(config)
    }

    /// Reads and checks a library config file.
    ///
    /// # Errors
    /// [`Error::LibraryConfig`] when the file cannot be read, or as [`Self::from_toml_str`].
    pub fn load(path: &Path) -> Result<Self> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::LibraryConfig {
            origin: path.display().to_string(),
            reason: e.to_string(),
        })?;
        Self::from_toml_str(&text, &path.display().to_string())
    }

    /// The settings `goal` is solved with: `base` with the goal's overrides, then, when `base`
    /// plans with the NLP interior point, the interior point's.
    pub fn settings(&self, base: &TrajoptSettings, goal: JumpGoal) -> TrajoptSettings {
        let mut s = base.clone();
        for o in self.goals.iter().filter(|o| o.matches(goal)) {
            o.apply(base, &mut s);
        }
        if base.sqp.method == NlpMethod::InteriorPoint {
            let ip = &self.interior_point;
            if let Some(w) = ip.joint_accel_sq
                && base.weights.joint_accel_sq == 0.0
            {
                s.weights.joint_accel_sq = w;
            }
            for o in ip.goals.iter().filter(|o| o.matches(goal)) {
                o.apply(base, &mut s);
            }
        }
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::library::library_goals;
    use crate::settings::SqpSettings;

    /// The per-goal settings as they were written in code before they moved into the file
    /// (the oracle of the test below; do not edit).
    fn settings_as_coded(base: &TrajoptSettings, goal: JumpGoal) -> TrajoptSettings {
        let mut s = base.clone();
        let is = |x: f64, z: f64| (goal.x_m - x).abs() < 1e-9 && (goal.z_m - z).abs() < 1e-9;
        if is(0.7, 0.3) {
            s.sqp.method = NlpMethod::InteriorPoint;
        }
        if is(0.6, 0.3) || is(0.8, 0.2) {
            s.liftoff_unload_n_per_s = base.liftoff_unload_n_per_s.or(Some(20_000.0));
        }
        if is(0.7, 0.4) {
            s.phases.rear_contact_s = 0.4;
            s.motor.battery_power_w = base.motor.battery_power_w - 100.0;
            s.torque_rate_limit_nm_per_s = base.torque_rate_limit_nm_per_s.or(Some(2500.0));
            s.liftoff_unload_n_per_s = base.liftoff_unload_n_per_s.or(Some(20_000.0));
        }
        if base.sqp.method == NlpMethod::InteriorPoint {
            if base.weights.joint_accel_sq == 0.0 {
                s.weights.joint_accel_sq = 1e-7;
            }
            if is(0.8, 0.2) && base.liftoff_unload_n_per_s.is_none() {
                s.liftoff_unload_n_per_s = Some(10_000.0);
            }
        }
        s
    }

    /// The committed file gives every one of the 13 goals exactly the settings it had, on the
    /// default base, the interior point's, and bases that set the overridden fields themselves.
    #[test]
    fn the_committed_file_reproduces_the_settings_of_every_library_goal() {
        let config = LibraryConfig::builtin();
        let sqp = TrajoptSettings::default();
        let interior = TrajoptSettings {
            sqp: SqpSettings {
                method: NlpMethod::InteriorPoint,
                ..SqpSettings::default()
            },
            ..TrajoptSettings::default()
        };
        let mut bases = vec![sqp.clone(), interior.clone()];
        for b in [&sqp, &interior] {
            let mut own = b.clone();
            own.liftoff_unload_n_per_s = Some(15_000.0);
            own.torque_rate_limit_nm_per_s = Some(4000.0);
            own.weights.joint_accel_sq = 1e-6;
            own.motor.battery_power_w = 1000.0;
            own.phases.rear_contact_s = 0.25;
            bases.push(own);
        }
        assert_eq!(library_goals(&a1_model::RobotFolder::a1()).len(), 13);
        for (k, base) in bases.iter().enumerate() {
            for goal in library_goals(&a1_model::RobotFolder::a1()) {
                assert_eq!(
                    config.settings(base, goal),
                    settings_as_coded(base, goal),
                    "base {k}, {goal:?}"
                );
            }
        }
        // a goal outside the library keeps the base (plus the interior point's weight)
        let off = JumpGoal {
            x_m: 0.65,
            z_m: 0.1,
        };
        assert_eq!(config.settings(&sqp, off), sqp);
    }

    #[test]
    fn bad_files_are_refused_with_the_reason() {
        let err = |text: &str| {
            LibraryConfig::from_toml_str(text, "test.toml")
                .unwrap_err()
                .to_string()
        };
        let unknown = err("[[goal]]\nx_m = 0.7\nz_m = 0.3\nmethd = \"sqp\"\n");
        assert!(
            unknown.contains("test.toml") && unknown.contains("methd"),
            "{unknown}"
        );
        let method = err("[[goal]]\nx_m = 0.7\nz_m = 0.3\nmethod = \"ipopt\"\n");
        assert!(method.contains("ipopt"), "{method}");
        let negative = err("[[goal]]\nx_m = 0.7\nz_m = 0.3\npower_headroom_w = -5.0\n");
        assert!(negative.contains("power_headroom_w = -5"), "{negative}");
        let twice = err("[[goal]]\nx_m = 0.7\nz_m = 0.3\n[[goal]]\nx_m = 0.7\nz_m = 0.3\n");
        assert!(twice.contains("listed twice"), "{twice}");
        let weight = err("[interior_point]\njoint_accel_sq = nan\n");
        assert!(weight.contains("joint_accel_sq"), "{weight}");
        assert_eq!(
            LibraryConfig::from_toml_str("", "empty").unwrap(),
            LibraryConfig::default()
        );
        assert!(LibraryConfig::load(Path::new("/nonexistent/library.toml")).is_err());
    }

    #[test]
    fn a_config_round_trips_through_toml() {
        let config = LibraryConfig::builtin();
        let text = toml::to_string(config).unwrap();
        assert_eq!(
            &LibraryConfig::from_toml_str(&text, "again").unwrap(),
            config
        );
    }
}
