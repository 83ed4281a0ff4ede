//! The crate's error type.

use std::path::PathBuf;

use crate::joint::{JointKind, Leg};

/// Everything that can go wrong while loading a robot or solving leg inverse kinematics.
///
/// Variants carry what a person needs to fix the problem (the joint, link or file involved and
/// the offending values).
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum Error {
    /// The URDF file could not be read.
    #[error("cannot read URDF file `{}`", path.display())]
    Io {
        /// The file that was asked for.
        path: PathBuf,
        /// The operating-system error.
        #[source]
        source: std::io::Error,
    },
    /// The text is not a well-formed URDF (XML syntax error or missing required element).
    ///
    /// An XML syntax error (unclosed or mismatched element, bad attribute, ...) carries its
    /// line and column (1-based); an error in the URDF's structure (a missing attribute, a number
    /// that does not parse) is found after the XML is parsed, without a position. The parser's
    /// message is kept as the source (boxed, so that urdf-rs is not part of this API).
    #[error("malformed URDF{}", match (line, column) {
        (Some(l), Some(c)) => format!(" at line {l}, column {c}"),
        (Some(l), None) => format!(" at line {l}"),
        _ => String::new(),
    })]
    MalformedUrdf {
        /// Line of the problem (1-based), when the parser knows it.
        line: Option<u64>,
        /// Column of the problem (1-based), when the parser knows it.
        column: Option<u64>,
        /// The parser's error.
        #[source]
        source: Box<dyn std::error::Error + Send + Sync + 'static>,
    },
    /// The URDF declares two joints with the same name.
    #[error("the URDF declares joint `{name}` twice (lines {first_line} and {line})")]
    DuplicateJoint {
        /// The repeated name.
        name: String,
        /// Line of the first declaration (1-based).
        first_line: u64,
        /// Line of the second one.
        line: u64,
    },
    /// The URDF declares two links with the same name.
    #[error("the URDF declares link `{name}` twice (lines {first_line} and {line})")]
    DuplicateLink {
        /// The repeated name.
        name: String,
        /// Line of the first declaration (1-based).
        first_line: u64,
        /// Line of the second one.
        line: u64,
    },
    /// The [`JointNameMap`](crate::JointNameMap) gives the same URDF name to two joints or two
    /// feet, so two legs would share one chain.
    #[error("the joint name map gives `{name}` to both {first} and {second}")]
    RepeatedMapName {
        /// The repeated URDF name.
        name: String,
        /// The first joint or foot it names, e.g. `FR hip`.
        first: String,
        /// The second one.
        second: String,
    },
    /// A link's mass is negative, or zero on a link that must carry mass.
    #[error("link `{link}` has mass {mass_kg} kg: {reason}")]
    InvalidMass {
        /// The link.
        link: String,
        /// Its mass as read, kg.
        mass_kg: f64,
        /// What is required.
        reason: &'static str,
    },
    /// A link's rotational inertia is not that of a physical body: not positive definite, or
    /// its principal moments break the triangle inequality (each at most the sum of the other
    /// two).
    #[error(
        "link `{link}` has rotational inertia with principal moments {principal_kg_m2:?} kg m^2: {reason}"
    )]
    InvalidInertia {
        /// The link.
        link: String,
        /// The principal moments (eigenvalues of the tensor), ascending, kg m^2.
        principal_kg_m2: [f64; 3],
        /// What is wrong.
        reason: &'static str,
    },
    /// A joint named in the [`JointNameMap`](crate::JointNameMap) is not in the URDF.
    #[error("joint `{name}` is not in the URDF")]
    MissingJoint {
        /// The joint name that was looked for.
        name: String,
    },
    /// A link named in the [`JointNameMap`](crate::JointNameMap) (trunk or foot) is not in the URDF.
    #[error("link `{name}` is not in the URDF")]
    MissingLink {
        /// The link name that was looked for.
        name: String,
    },
    /// A leg joint hangs from another link than the topology trunk -> hip -> thigh -> calf requires.
    #[error("joint `{joint}` has parent link `{found}`, expected `{expected}`")]
    WrongParent {
        /// The joint.
        joint: String,
        /// The link it should hang from.
        expected: String,
        /// The link it hangs from in the URDF.
        found: String,
    },
    /// A leg joint is not of type `revolute`.
    #[error("joint `{joint}` has type `{found}`, expected `revolute`")]
    UnsupportedJointType {
        /// The joint.
        joint: String,
        /// Its type in the URDF (lower-case URDF spelling).
        found: String,
    },
    /// A leg joint turns about another axis than the one its kind requires
    /// (hip: +x, thigh and calf: +y, in the joint frame).
    #[error("joint `{joint}` has axis {axis:?}, expected {expected:?}")]
    UnsupportedAxis {
        /// The joint.
        joint: String,
        /// Its axis in the URDF (as written, not normalized).
        axis: [f64; 3],
        /// The axis its kind requires.
        expected: [f64; 3],
    },
    /// A leg joint's `<origin>` has a non-zero `rpy`.
    ///
    /// The analytic leg kinematics need every leg joint frame parallel to the trunk frame at zero
    /// joint angles (as in the A1 and other Unitree robots). Fixed joints between the calf and the
    /// foot may carry any rotation.
    #[error(
        "joint `{joint}` has origin rpy {rpy:?}; leg joints must have rpy = 0 (frames parallel to the trunk at zero angle)"
    )]
    RotatedJointOrigin {
        /// The joint.
        joint: String,
        /// Its origin roll, pitch, yaw in rad.
        rpy: [f64; 3],
    },
    /// The URDF's joints form a loop (a link is its own ancestor).
    #[error("the URDF's joints form a loop through link `{link}`")]
    KinematicLoop {
        /// A link on the loop.
        link: String,
    },
    /// The foot link is not attached to the calf link through fixed joints only.
    #[error("foot link `{foot}` is not attached to calf link `{calf}` through fixed joints")]
    FootNotOnCalf {
        /// The foot link.
        foot: String,
        /// The calf link (child of the calf joint).
        calf: String,
    },
    /// The foot link has no `<collision>` sphere, so the foot-sphere centre and radius are unknown.
    #[error("foot link `{link}` has no collision sphere")]
    MissingFootSphere {
        /// The foot link.
        link: String,
    },
    /// The four foot spheres do not all have the same radius.
    #[error(
        "foot link `{link}` has sphere radius {radius_m} m, but `{first_link}` has {first_radius_m} m"
    )]
    InconsistentFootRadius {
        /// The first foot link (FR).
        first_link: String,
        /// Its radius in m.
        first_radius_m: f64,
        /// The foot link that differs.
        link: String,
        /// Its radius in m.
        radius_m: f64,
    },
    /// A robot folder's description file (`robot.toml`) cannot be read or parsed.
    #[error("robot description `{}`: {message}", path.display())]
    DescriptionFile {
        /// The file.
        path: PathBuf,
        /// What went wrong (the TOML parser's message names the line and the key).
        message: String,
    },
    /// A robot folder's description has a field with a value no robot can have, or one that
    /// disagrees with its URDF.
    #[error("robot description `{}`: `{field}` {reason}", path.display())]
    InvalidDescription {
        /// The description file.
        path: PathBuf,
        /// The field, as written in the file (e.g. `motor.gear_ratio`).
        field: String,
        /// Why it is refused.
        reason: String,
    },
    /// A leg segment (calf-joint offset in the thigh frame, or foot offset in the calf frame) has
    /// no length in the sagittal (x-z) plane, so the knee cannot move the foot.
    #[error("joint `{joint}`: leg segment {segment_m:?} m has no length in the x-z plane")]
    DegenerateLeg {
        /// The joint whose child segment is degenerate.
        joint: String,
        /// The segment vector in m.
        segment_m: [f64; 3],
    },
    /// A joint's limits are not finite or `lower > upper`, or a number in the URDF is not finite.
    #[error("joint `{joint}` has invalid limits [{lower}, {upper}]")]
    InvalidLimits {
        /// The joint.
        joint: String,
        /// Lower limit as read.
        lower: f64,
        /// Upper limit as read.
        upper: f64,
    },
    /// A number read from the URDF (origin, mass, inertia, ...) is NaN or infinite.
    #[error("non-finite number in the URDF at {context}")]
    NonFinite {
        /// Where it was found, e.g. `joint FR_hip_joint origin`.
        context: String,
    },
    /// Leg IK: the target cannot be reached by the leg at all (too far, too close, or inside the
    /// lateral-offset cylinder around the hip axis), or is not finite.
    #[error("{leg:?} foot target {target_trunk_m:?} m (trunk frame) is out of reach: {reason}")]
    Unreachable {
        /// The leg.
        leg: Leg,
        /// The requested foot-sphere centre in the trunk frame, m.
        target_trunk_m: [f64; 3],
        /// Which condition failed, with the numbers.
        reason: String,
    },
    /// Leg IK: the target is reachable geometrically, but only with a joint angle outside its limits.
    ///
    /// `q_leg` holds the knee-backward solution found anyway, so a caller may clamp or use it.
    #[error(
        "{leg:?} foot target {target_trunk_m:?} m needs {kind:?} angle {angle_rad} rad, outside [{lower_rad}, {upper_rad}]"
    )]
    OutsideJointLimits {
        /// The leg.
        leg: Leg,
        /// The requested foot-sphere centre in the trunk frame, m.
        target_trunk_m: [f64; 3],
        /// The first joint (hip, thigh, calf order) out of its limits.
        kind: JointKind,
        /// Its angle, rad.
        angle_rad: f64,
        /// Its lower limit, rad.
        lower_rad: f64,
        /// Its upper limit, rad.
        upper_rad: f64,
        /// The whole solution [hip, thigh, calf] in rad.
        q_leg: [f64; 3],
    },
}

/// `Result` with this crate's [`Error`].
pub type Result<T> = std::result::Result<T, Error>;

// `anyhow` (in the composers) needs errors that are `Send + Sync + 'static`.
const _: fn() = || {
    fn check<T: std::error::Error + Send + Sync + 'static>() {}
    check::<Error>();
};
