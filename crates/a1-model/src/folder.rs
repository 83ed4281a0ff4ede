//! A robot is a folder: its URDF and `robot.toml`, the numbers a URDF does not hold (motor
//! and battery constants, the joint gain sets, the stand pose, the jump library's goals).
//!
//! ```text
//! assets/a1/
//!   a1.urdf      the links, joints, limits and collision primitives
//!   robot.toml   name = "a1", urdf = "a1.urdf", stand_pose_rad, foot_radius_m,
//!                [motor], [gains.high], [gains.low], [gains.landing], [library]
//! ```
//!
//! [`RobotFolder::load`] reads both and checks them against each other: the description's
//! `name` is the URDF's `<robot name>`, `foot_radius_m` its foot spheres' radius, the motor's
//! torque limit no more than any joint's `<limit effort>`, the stand pose inside the joint
//! limits and every library goal inside `x_range_m` x `z_range_m`. Every field is required
//! (a missing motor constant is an error, not the A1's value), unknown keys are errors, and
//! each error names the file and the field.

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use motor_limits::MotorParams;
use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::gains::JointGains;
use crate::joint::JointId;
use crate::names::JointNameMap;
use crate::robot::{A1_URDF, Robot};

/// The description's file name inside a robot folder.
pub const DESCRIPTION_FILE: &str = "robot.toml";

/// The bundled A1 description (`assets/a1/robot.toml`), as text.
pub const A1_DESCRIPTION: &str = include_str!("../../../assets/a1/robot.toml");

/// Absolute path of the bundled A1 folder in this checkout.
pub const A1_DIR: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../assets/a1");

/// Most goals a library may list.
pub const MAX_LIBRARY_GOALS: usize = 1000;

/// A robot's `robot.toml`: what the jump stack needs beyond the URDF.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RobotDescription {
    /// The robot's name; must be the URDF's `<robot name>`. Trajectory files, checkpoints and
    /// logs record it, and refuse to be used with a robot of another name.
    pub name: String,
    /// The URDF's file name, relative to the folder.
    pub urdf: String,
    /// Standing pose of every leg, `[hip, thigh, calf]`, rad.
    pub stand_pose_rad: [f64; 3],
    /// Foot collision-sphere radius, m; must be the URDF's.
    pub foot_radius_m: f64,
    /// Motor, gearbox and battery constants (every field of [`MotorParams`]).
    pub motor: MotorParams,
    /// The two joint gain sets the controller is run with.
    pub gains: GainSets,
    /// The jump library: the goal range and the goals `jumpctl trajopt --all` plans.
    pub library: LibraryGoals,
}

/// The robot's joint gain sets: `high` and `low` for tracking, `landing` for the hold after
/// touchdown.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GainSets {
    /// Stiff tracking (the A1: the paper's Kp 300, Kd 3).
    pub high: JointGains,
    /// Compliant tracking (the A1: the paper's Kp 100, Kd 2).
    pub low: JointGains,
    /// The landing controller's joint PD gains (the A1: Kp 100, Kd 4). The damping acts
    /// explicitly at the 1 kHz control rate, so it must stay below about `2 I / dt` for the
    /// lightest joint inertia `I` it acts on (an unloaded calf in the air).
    pub landing: JointGains,
}

/// The jump goals of a robot: the range on-demand jumps may ask for and the library's goals.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LibraryGoals {
    /// Forward distance of a jump, `[min, max]`, m.
    pub x_range_m: [f64; 2],
    /// Height of the landing surface over the take-off ground, `[min, max]`, m.
    pub z_range_m: [f64; 2],
    /// The library's goals, `[x, z]` in m, each inside the range.
    pub goals_m: Vec<[f64; 2]>,
    /// The folder of the library's trajectory files, relative to the robot folder (the
    /// default `--out` of `jumpctl trajopt` and `trajectories` of the commands that read them).
    pub trajectories: String,
    /// The library's per-goal solver settings (the format of `jump_trajopt::LibraryConfig`),
    /// relative to the robot folder; none: every goal is planned with the base settings.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub config: Option<String>,
}

impl LibraryGoals {
    /// `true` if `(x_m, z_m)` lies inside the goal range.
    pub fn contains(&self, x_m: f64, z_m: f64) -> bool {
        let inside = |v: f64, [lo, hi]: [f64; 2]| v >= lo && v <= hi;
        inside(x_m, self.x_range_m) && inside(z_m, self.z_range_m)
    }

    /// The range as text, e.g. `0.5 <= x <= 0.8 m, 0 <= z <= 0.4 m`.
    pub fn range_text(&self) -> String {
        let [x0, x1] = self.x_range_m;
        let [z0, z1] = self.z_range_m;
        format!("{x0} <= x <= {x1} m, {z0} <= z <= {z1} m")
    }
}

/// A loaded and checked robot folder: the robot (with the description's stand pose), its
/// description and the URDF text (MuJoCo builds its scene from the same text).
///
/// Cheap to clone (a few kB plus the URDF text).
#[derive(Clone, Debug)]
pub struct RobotFolder {
    dir: Option<PathBuf>,
    description: RobotDescription,
    robot: Robot,
    urdf_xml: String,
}

impl RobotFolder {
    /// The bundled A1 (`assets/a1`'s description and URDF, compiled in). Parsed once per
    /// process.
    ///
    /// # Panics
    /// Only if the bundled files are broken, which the crate's tests rule out.
    pub fn a1() -> RobotFolder {
        static A1: OnceLock<RobotFolder> = OnceLock::new();
        A1.get_or_init(|| {
            let path = Path::new(A1_DIR).join(DESCRIPTION_FILE);
            match RobotFolder::from_texts(A1_DESCRIPTION, A1_URDF, &path) {
                Ok(f) => f,
                Err(e) => panic!("the bundled assets/a1 does not load: {e}"),
            }
        })
        .clone()
    }

    /// Reads `<dir>/robot.toml` and the URDF it names, and checks them against each other.
    ///
    /// # Errors
    /// [`Error::DescriptionFile`] if `robot.toml` cannot be read or parsed (a missing or
    /// unknown key included), [`Error::InvalidDescription`] naming the field, and the URDF's
    /// errors ([`Robot::from_urdf_str`]; [`Error::Io`] if it cannot be read).
    pub fn load(dir: impl AsRef<Path>) -> Result<RobotFolder> {
        let dir = dir.as_ref();
        let path = dir.join(DESCRIPTION_FILE);
        let text = std::fs::read_to_string(&path).map_err(|e| Error::DescriptionFile {
            path: path.clone(),
            message: if dir.is_dir() {
                format!("cannot read it: {e}")
            } else {
                format!("`{}` is not a robot folder: {e}", dir.display())
            },
        })?;
        let description = parse_description(&text, &path)?;
        let urdf_path = dir.join(&description.urdf);
        let urdf_xml = std::fs::read_to_string(&urdf_path).map_err(|source| Error::Io {
            path: urdf_path,
            source,
        })?;
        let mut folder = Self::checked(description, urdf_xml, &path)?;
        folder.dir = Some(dir.to_path_buf());
        Ok(folder)
    }

    /// A robot from the texts of its `robot.toml` and URDF; `path` names the description in
    /// errors.
    ///
    /// # Errors
    /// As [`RobotFolder::load`], without the I/O errors.
    pub fn from_texts(description_toml: &str, urdf_xml: &str, path: &Path) -> Result<RobotFolder> {
        let description = parse_description(description_toml, path)?;
        Self::checked(description, urdf_xml.to_owned(), path)
    }

    fn checked(description: RobotDescription, urdf_xml: String, path: &Path) -> Result<Self> {
        let mut robot = Robot::from_urdf_str(&urdf_xml, &JointNameMap::default())?;
        description.check(&robot, path)?;
        robot.stand_leg_rad = description.stand_pose_rad;
        Ok(Self {
            dir: None,
            description,
            robot,
            urdf_xml,
        })
    }

    /// The robot's name (the description's and the URDF's).
    pub fn name(&self) -> &str {
        &self.description.name
    }

    /// The robot, its stand pose the description's.
    pub fn robot(&self) -> &Robot {
        &self.robot
    }

    /// The description.
    pub fn description(&self) -> &RobotDescription {
        &self.description
    }

    /// The URDF text.
    pub fn urdf_xml(&self) -> &str {
        &self.urdf_xml
    }

    /// The folder, when the robot was loaded from one (`None` for the bundled A1).
    pub fn dir(&self) -> Option<&Path> {
        self.dir.as_deref()
    }

    /// `path` of the description (relative to the folder) as a path to open; for the bundled
    /// A1, relative to `assets/a1` in the working directory (a checkout's root).
    pub fn resolve(&self, path: &str) -> PathBuf {
        self.dir
            .as_deref()
            .unwrap_or(Path::new("assets/a1"))
            .join(path)
    }

    /// The folder of the library's trajectory files (`[library] trajectories`).
    pub fn trajectories_dir(&self) -> PathBuf {
        self.resolve(&self.description.library.trajectories)
    }
}

/// Parses `robot.toml`: every key of the `[motor]` and `[gains.*]` tables is required (their
/// types default to the A1 elsewhere, which a description must not do silently).
fn parse_description(text: &str, path: &Path) -> Result<RobotDescription> {
    let file_error = |message: String| Error::DescriptionFile {
        path: path.to_path_buf(),
        message,
    };
    let table: toml::Table = toml::from_str(text).map_err(|e| file_error(e.to_string()))?;
    let required = |section: &str, table: Option<&toml::Value>, keys: toml::Table| {
        let Some(given) = table.and_then(toml::Value::as_table) else {
            return Ok(());
        };
        match keys.keys().find(|k| !given.contains_key(*k)) {
            Some(missing) => Err(file_error(format!("[{section}] lacks `{missing}`"))),
            None => Ok(()),
        }
    };
    required(
        "motor",
        table.get("motor"),
        keys_of(&MotorParams::default()),
    )?;
    let gains = table.get("gains").and_then(toml::Value::as_table);
    for set in ["high", "low", "landing"] {
        required(
            &format!("gains.{set}"),
            gains.and_then(|g| g.get(set)),
            keys_of(&JointGains::default()),
        )?;
    }
    let description: RobotDescription =
        toml::from_str(text).map_err(|e| file_error(e.to_string()))?;
    // Checked before the URDF is read: the file must lie inside the folder.
    let urdf = Path::new(&description.urdf);
    if description.urdf.is_empty()
        || urdf.is_absolute()
        || urdf
            .components()
            .any(|c| matches!(c, std::path::Component::ParentDir))
    {
        return Err(Error::InvalidDescription {
            path: path.to_path_buf(),
            field: "urdf".into(),
            reason: format!(
                "is `{}`: name a file inside the robot folder",
                description.urdf
            ),
        });
    }
    Ok(description)
}

/// The field names of a settings struct, from its serialized form.
fn keys_of<T: Serialize>(value: &T) -> toml::Table {
    toml::Table::try_from(value).unwrap_or_default()
}

impl RobotDescription {
    /// Checks the values, and the description against the URDF it names.
    fn check(&self, robot: &Robot, path: &Path) -> Result<()> {
        let invalid = |field: &str, reason: String| Error::InvalidDescription {
            path: path.to_path_buf(),
            field: field.to_owned(),
            reason,
        };
        if self.name != robot.name() {
            return Err(invalid(
                "name",
                format!(
                    "is `{}` but the URDF `{}` is robot `{}`",
                    self.name,
                    self.urdf,
                    robot.name()
                ),
            ));
        }
        if self.name.is_empty() || self.name.len() > 64 {
            return Err(invalid("name", "must have 1 to 64 characters".into()));
        }
        if (self.foot_radius_m - robot.foot_radius_m()).abs() > 1e-9 {
            return Err(invalid(
                "foot_radius_m",
                format!(
                    "is {} m but the URDF's foot spheres have {} m",
                    self.foot_radius_m,
                    robot.foot_radius_m()
                ),
            ));
        }
        for id in JointId::ALL {
            let i = id.index() % 3;
            let q = self.stand_pose_rad[i];
            let j = robot.joint(id);
            if !q.is_finite() || !j.within_limits(q) {
                return Err(invalid(
                    &format!("stand_pose_rad[{i}]"),
                    format!(
                        "is {q} rad, outside the URDF's limits [{}, {}] of `{}`",
                        j.lower_rad, j.upper_rad, j.name
                    ),
                ));
            }
        }
        self.motor.validate().map_err(|e| match e {
            motor_limits::Error::InvalidParameter { name, value } => invalid(
                &format!("motor.{name}"),
                format!("is {value}: must be finite and > 0"),
            ),
            other => invalid("motor", other.to_string()),
        })?;
        for j in robot.joints() {
            if self.motor.torque_limit_nm > j.effort_nm + 1e-9 {
                return Err(invalid(
                    "motor.torque_limit_nm",
                    format!(
                        "is {} N m, above the URDF's effort limit {} N m of `{}`",
                        self.motor.torque_limit_nm, j.effort_nm, j.name
                    ),
                ));
            }
        }
        for (set, g) in [
            ("high", self.gains.high),
            ("low", self.gains.low),
            ("landing", self.gains.landing),
        ] {
            for (name, v, min) in [
                ("kp_nm_per_rad", g.kp_nm_per_rad, f64::MIN_POSITIVE),
                ("kd_nm_s_per_rad", g.kd_nm_s_per_rad, 0.0),
            ] {
                if !(v.is_finite() && v >= min) {
                    return Err(invalid(
                        &format!("gains.{set}.{name}"),
                        format!(
                            "is {v}: must be finite and {}",
                            if min > 0.0 { "> 0" } else { ">= 0" }
                        ),
                    ));
                }
            }
        }
        self.library.check(&invalid)
    }
}

impl LibraryGoals {
    fn check(&self, invalid: &dyn Fn(&str, String) -> Error) -> Result<()> {
        for (name, [lo, hi]) in [("x_range_m", self.x_range_m), ("z_range_m", self.z_range_m)] {
            if !(lo.is_finite() && hi.is_finite() && lo <= hi) {
                return Err(invalid(
                    &format!("library.{name}"),
                    format!("is [{lo}, {hi}]: must be finite with min <= max"),
                ));
            }
        }
        if self.goals_m.is_empty() || self.goals_m.len() > MAX_LIBRARY_GOALS {
            return Err(invalid(
                "library.goals_m",
                format!(
                    "has {} goals: must have 1 to {MAX_LIBRARY_GOALS}",
                    self.goals_m.len()
                ),
            ));
        }
        for (i, &[x, z]) in self.goals_m.iter().enumerate() {
            if !self.contains(x, z) {
                return Err(invalid(
                    &format!("library.goals_m[{i}]"),
                    format!("is ({x}, {z}) m, outside the range {}", self.range_text()),
                ));
            }
            if self.goals_m[..i].contains(&[x, z]) {
                return Err(invalid(
                    &format!("library.goals_m[{i}]"),
                    format!("({x}, {z}) m is listed twice"),
                ));
            }
        }
        Ok(())
    }
}
