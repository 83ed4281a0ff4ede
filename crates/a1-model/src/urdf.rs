//! URDF (as parsed by urdf-rs) -> [`Robot`]: topology checks and unit-carrying copies.

use std::collections::HashMap;
use std::path::Path;

use nalgebra::{Isometry3, Matrix3, Translation3, UnitQuaternion, Vector3};

use crate::error::{Error, Result};
use crate::joint::{JointId, JointKind, Leg, NUM_JOINTS, NUM_LEGS};
use crate::names::JointNameMap;
use crate::parts::{JointInfo, LegGeometry, LinkInfo};
use crate::planar::{self, BodyGroup, ZeroPoseBody};
use crate::robot::Robot;

/// Axis tolerance (after normalization) and rpy tolerance, dimensionless / rad.
const ANGLE_TOL: f64 = 1e-12;
/// Minimum sagittal length of a thigh or calf segment, m.
const MIN_SEGMENT_M: f64 = 1e-6;

fn joint_type_name(t: &urdf_rs::JointType) -> &'static str {
    match t {
        urdf_rs::JointType::Revolute => "revolute",
        urdf_rs::JointType::Continuous => "continuous",
        urdf_rs::JointType::Prismatic => "prismatic",
        urdf_rs::JointType::Fixed => "fixed",
        urdf_rs::JointType::Floating => "floating",
        urdf_rs::JointType::Planar => "planar",
        urdf_rs::JointType::Spherical => "spherical",
    }
}

fn finite3(v: &[f64; 3], context: impl FnOnce() -> String) -> Result<Vector3<f64>> {
    if v.iter().all(|x| x.is_finite()) {
        Ok(Vector3::new(v[0], v[1], v[2]))
    } else {
        Err(Error::NonFinite { context: context() })
    }
}

/// URDF `rpy` (fixed axes: roll about x, then pitch about y, then yaw about z) as a rotation.
fn rpy_rotation(rpy: &Vector3<f64>) -> UnitQuaternion<f64> {
    UnitQuaternion::from_euler_angles(rpy.x, rpy.y, rpy.z)
}

fn pose(p: &urdf_rs::Pose, context: &str) -> Result<Isometry3<f64>> {
    let xyz = finite3(&p.xyz, || format!("{context} origin xyz"))?;
    let rpy = finite3(&p.rpy, || format!("{context} origin rpy"))?;
    Ok(Isometry3::from_parts(
        Translation3::from(xyz),
        rpy_rotation(&rpy),
    ))
}

struct Tree<'a> {
    links: HashMap<&'a str, &'a urdf_rs::Link>,
    joints: HashMap<&'a str, &'a urdf_rs::Joint>,
    /// child link name -> the joint that carries it
    parent_joint: HashMap<&'a str, &'a urdf_rs::Joint>,
    n_links: usize,
}

impl<'a> Tree<'a> {
    fn new(urdf: &'a urdf_rs::Robot) -> Self {
        Tree {
            links: urdf.links.iter().map(|l| (l.name.as_str(), l)).collect(),
            joints: urdf.joints.iter().map(|j| (j.name.as_str(), j)).collect(),
            parent_joint: urdf
                .joints
                .iter()
                .map(|j| (j.child.link.as_str(), j))
                .collect(),
            n_links: urdf.links.len(),
        }
    }

    fn link(&self, name: &str) -> Result<&'a urdf_rs::Link> {
        self.links
            .get(name)
            .copied()
            .ok_or_else(|| Error::MissingLink {
                name: name.to_owned(),
            })
    }

    /// The chain of joints from the root down to `link` (root first), every joint at zero.
    fn chain_to_root(&self, link: &str) -> Result<Vec<&'a urdf_rs::Joint>> {
        let mut chain = Vec::new();
        let mut current = link;
        while let Some(j) = self.parent_joint.get(current) {
            chain.push(*j);
            current = j.parent.link.as_str();
            if chain.len() > self.n_links {
                return Err(Error::KinematicLoop {
                    link: link.to_owned(),
                });
            }
        }
        chain.reverse();
        Ok(chain)
    }

    /// Pose of `link` in the root frame with every joint at zero.
    fn zero_pose(&self, link: &str) -> Result<Isometry3<f64>> {
        let mut t = Isometry3::identity();
        for j in self.chain_to_root(link)? {
            t *= pose(&j.origin, &format!("joint {}", j.name))?;
        }
        Ok(t)
    }
}

/// Checks one leg joint and returns its info and origin translation (in the parent link frame).
fn leg_joint(
    tree: &Tree<'_>,
    names: &JointNameMap,
    id: JointId,
    expected_parent: &str,
) -> Result<(JointInfo, Vector3<f64>)> {
    let name = names.joint(id);
    let j = tree.joints.get(name).ok_or_else(|| Error::MissingJoint {
        name: name.to_owned(),
    })?;
    if j.joint_type != urdf_rs::JointType::Revolute {
        return Err(Error::UnsupportedJointType {
            joint: name.to_owned(),
            found: joint_type_name(&j.joint_type).to_owned(),
        });
    }
    if j.parent.link != expected_parent {
        return Err(Error::WrongParent {
            joint: name.to_owned(),
            expected: expected_parent.to_owned(),
            found: j.parent.link.clone(),
        });
    }
    let expected: [f64; 3] = match id.kind {
        JointKind::Hip => [1.0, 0.0, 0.0],
        JointKind::Thigh | JointKind::Calf => [0.0, 1.0, 0.0],
    };
    let axis = finite3(&j.axis.xyz, || format!("joint {name} axis"))?;
    let norm = axis.norm();
    let axis_ok = norm > 0.0 && (axis / norm - Vector3::from(expected)).amax() <= ANGLE_TOL;
    if !axis_ok {
        return Err(Error::UnsupportedAxis {
            joint: name.to_owned(),
            axis: j.axis.xyz.0,
            expected,
        });
    }
    let xyz = finite3(&j.origin.xyz, || format!("joint {name} origin xyz"))?;
    let rpy = finite3(&j.origin.rpy, || format!("joint {name} origin rpy"))?;
    if rpy.amax() > ANGLE_TOL {
        return Err(Error::RotatedJointOrigin {
            joint: name.to_owned(),
            rpy: j.origin.rpy.0,
        });
    }
    let lim = &j.limit;
    if !(lim.lower.is_finite() && lim.upper.is_finite() && lim.lower <= lim.upper) {
        return Err(Error::InvalidLimits {
            joint: name.to_owned(),
            lower: lim.lower,
            upper: lim.upper,
        });
    }
    let (damping, friction) = j
        .dynamics
        .as_ref()
        .map_or((0.0, 0.0), |d| (d.damping, d.friction));
    for (what, v) in [
        ("effort", lim.effort),
        ("velocity", lim.velocity),
        ("damping", damping),
        ("friction", friction),
    ] {
        if !v.is_finite() {
            return Err(Error::NonFinite {
                context: format!("joint {name} {what}"),
            });
        }
    }
    let info = JointInfo {
        name: name.to_owned(),
        child_link: j.child.link.clone(),
        lower_rad: lim.lower,
        upper_rad: lim.upper,
        effort_nm: lim.effort,
        velocity_rad_s: lim.velocity,
        damping_nm_s_per_rad: damping,
        friction_nm: friction,
    };
    Ok((info, xyz))
}

/// The foot-sphere centre in the calf frame and its radius.
fn foot_sphere(tree: &Tree<'_>, foot: &str, calf: &str) -> Result<(Vector3<f64>, f64)> {
    let foot_link = tree.link(foot)?;
    // Walk up from the foot to the calf through fixed joints, composing the transform.
    let mut t_calf_foot = Isometry3::identity();
    let mut current = foot;
    let mut steps = 0;
    while current != calf {
        let j = tree
            .parent_joint
            .get(current)
            .filter(|j| j.joint_type == urdf_rs::JointType::Fixed && steps <= tree.n_links);
        let Some(j) = j else {
            return Err(Error::FootNotOnCalf {
                foot: foot.to_owned(),
                calf: calf.to_owned(),
            });
        };
        t_calf_foot = pose(&j.origin, &format!("joint {}", j.name))? * t_calf_foot;
        current = j.parent.link.as_str();
        steps += 1;
    }
    let sphere = foot_link.collision.iter().find_map(|c| match c.geometry {
        urdf_rs::Geometry::Sphere { radius } => Some((c, radius)),
        _ => None,
    });
    let Some((collision, radius)) = sphere else {
        return Err(Error::MissingFootSphere {
            link: foot.to_owned(),
        });
    };
    let origin = pose(&collision.origin, &format!("link {foot} collision"))?;
    if !(radius.is_finite() && radius >= 0.0) {
        return Err(Error::NonFinite {
            context: format!("link {foot} sphere radius"),
        });
    }
    let centre = (t_calf_foot * nalgebra::Point3::from(origin.translation.vector)).coords;
    Ok((centre, radius))
}

fn link_info(link: &urdf_rs::Link) -> Result<LinkInfo> {
    let inertial = &link.inertial;
    let ctx = format!("link {} inertial", link.name);
    let origin = pose(&inertial.origin, &ctx)?;
    let i = &inertial.inertia;
    let raw = Matrix3::new(
        i.ixx, i.ixy, i.ixz, //
        i.ixy, i.iyy, i.iyz, //
        i.ixz, i.iyz, i.izz,
    );
    if !(raw.iter().all(|x| x.is_finite()) && inertial.mass.value.is_finite()) {
        return Err(Error::NonFinite { context: ctx });
    }
    // The URDF gives the tensor in the inertial frame; rotate it into the link frame.
    let r = origin.rotation.to_rotation_matrix();
    let inertia = r.matrix() * raw * r.matrix().transpose();
    Ok(LinkInfo {
        name: link.name.clone(),
        mass_kg: inertial.mass.value,
        com_m: origin.translation.vector,
        inertia,
    })
}

/// One leg's checked joints and geometry.
struct LegChain {
    joints: [JointInfo; 3],
    geometry: LegGeometry,
    foot_radius_m: f64,
}

fn leg_chain(tree: &Tree<'_>, names: &JointNameMap, leg: Leg) -> Result<LegChain> {
    let [hip_id, thigh_id, calf_id] = leg.joints();
    let (hip, hip_xyz) = leg_joint(tree, names, hip_id, names.trunk())?;
    let (thigh, thigh_xyz) = leg_joint(tree, names, thigh_id, &hip.child_link)?;
    let (calf, calf_xyz) = leg_joint(tree, names, calf_id, &thigh.child_link)?;
    let (foot_centre, radius) = foot_sphere(tree, names.foot(leg), &calf.child_link)?;
    for (segment, joint) in [(calf_xyz, &thigh), (foot_centre, &calf)] {
        if segment.x.hypot(segment.z) < MIN_SEGMENT_M {
            return Err(Error::DegenerateLeg {
                joint: joint.name.clone(),
                segment_m: segment.into(),
            });
        }
    }
    Ok(LegChain {
        joints: [hip, thigh, calf],
        geometry: LegGeometry {
            hip_origin_m: hip_xyz,
            thigh_origin_m: thigh_xyz,
            calf_origin_m: calf_xyz,
            foot_centre_m: foot_centre,
        },
        foot_radius_m: radius,
    })
}

/// Checks that `xml` is well-formed XML (an error names its line and column) and that no two
/// `<link>`s and no two `<joint>`s directly under `<robot>` share a name.
pub(crate) fn scan(xml: &str) -> Result<()> {
    use xml::common::Position;
    use xml::reader::{EventReader, XmlEvent};
    let mut reader = EventReader::from_str(xml);
    let mut depth = 0usize;
    let mut links: HashMap<String, u64> = HashMap::new();
    let mut joints: HashMap<String, u64> = HashMap::new();
    loop {
        let event = reader.next().map_err(|e| {
            let at = e.position();
            Error::MalformedUrdf {
                line: Some(at.row + 1),
                column: Some(at.column + 1),
                source: e.msg().to_owned().into(),
            }
        })?;
        match event {
            XmlEvent::StartElement {
                name, attributes, ..
            } => {
                depth += 1;
                let element = name.local_name.as_str();
                if depth != 2 || !(element == "link" || element == "joint") {
                    continue;
                }
                let Some(declared) = attributes.iter().find(|a| a.name.local_name == "name") else {
                    continue;
                };
                let line = reader.position().row + 1;
                let seen = if element == "link" {
                    &mut links
                } else {
                    &mut joints
                };
                if let Some(&first_line) = seen.get(&declared.value) {
                    let name = declared.value.clone();
                    return Err(if element == "link" {
                        Error::DuplicateLink {
                            name,
                            first_line,
                            line,
                        }
                    } else {
                        Error::DuplicateJoint {
                            name,
                            first_line,
                            line,
                        }
                    });
                }
                seen.insert(declared.value.clone(), line);
            }
            XmlEvent::EndElement { .. } => depth = depth.saturating_sub(1),
            XmlEvent::EndDocument => return Ok(()),
            _ => {}
        }
    }
}

/// Refuses a name map that gives one URDF name to two joints or two feet.
fn check_name_map(names: &JointNameMap) -> Result<()> {
    let joint = |id: JointId| format!("{} {}", id.leg.prefix(), id.kind.name());
    for (i, a) in JointId::ALL.iter().enumerate() {
        for b in &JointId::ALL[i + 1..] {
            if names.joint(*a) == names.joint(*b) {
                return Err(Error::RepeatedMapName {
                    name: names.joint(*a).to_owned(),
                    first: joint(*a),
                    second: joint(*b),
                });
            }
        }
    }
    for (i, a) in Leg::ALL.iter().enumerate() {
        for b in &Leg::ALL[i + 1..] {
            if names.foot(*a) == names.foot(*b) {
                return Err(Error::RepeatedMapName {
                    name: names.foot(*a).to_owned(),
                    first: format!("{} foot", a.prefix()),
                    second: format!("{} foot", b.prefix()),
                });
            }
        }
    }
    Ok(())
}

/// Relative tolerance of the inertia triangle inequality (rounding in URDF files).
const INERTIA_TRIANGLE_TOL: f64 = 1e-6;

/// Checks a link's mass and inertia: a mass of at least 0; a positive mass where `needs_mass`
/// (the trunk and the links the leg joints move) or where the link has an inertia; with a
/// positive mass, a positive-definite tensor whose principal moments satisfy the triangle
/// inequality. A link of zero mass and zero inertia elsewhere is a massless frame (a URDF link
/// without `<inertial>`).
fn check_mass_properties(info: &LinkInfo, needs_mass: bool) -> Result<()> {
    let bad_mass = |reason| Error::InvalidMass {
        link: info.name.clone(),
        mass_kg: info.mass_kg,
        reason,
    };
    if info.mass_kg < 0.0 {
        return Err(bad_mass("a mass must not be negative"));
    }
    let mut principal: [f64; 3] = info.inertia.symmetric_eigenvalues().into();
    principal.sort_by(f64::total_cmp);
    if info.mass_kg == 0.0 {
        if needs_mass {
            return Err(bad_mass(
                "the trunk and every link a leg joint moves need a positive mass",
            ));
        }
        if info.inertia.iter().any(|&x| x != 0.0) {
            return Err(bad_mass("a massless link cannot have a rotational inertia"));
        }
        return Ok(());
    }
    let bad_inertia = |reason| Error::InvalidInertia {
        link: info.name.clone(),
        principal_kg_m2: principal,
        reason,
    };
    if principal[0] <= 0.0 {
        return Err(bad_inertia(
            "a body with mass needs a positive-definite inertia (every principal moment > 0)",
        ));
    }
    if principal[0] + principal[1] < principal[2] * (1.0 - INERTIA_TRIANGLE_TOL) {
        return Err(bad_inertia(
            "the largest principal moment exceeds the sum of the other two (no body has it)",
        ));
    }
    Ok(())
}

/// Builds a [`Robot`] from a parsed URDF, checking the topology.
pub(crate) fn build(urdf: &urdf_rs::Robot, names: &JointNameMap) -> Result<Robot> {
    check_name_map(names)?;
    let tree = Tree::new(urdf);
    let trunk = names.trunk();
    tree.link(trunk)?;

    let [fr, fl, rr, rl] = Leg::ALL.map(|leg| leg_chain(&tree, names, leg));
    let chains = [fr?, fl?, rr?, rl?];
    let joints: [JointInfo; NUM_JOINTS] =
        std::array::from_fn(|i| chains[i / 3].joints[i % 3].clone());
    let legs: [LegGeometry; NUM_LEGS] = std::array::from_fn(|i| chains[i].geometry);
    let feet_radius: [f64; NUM_LEGS] = std::array::from_fn(|i| chains[i].foot_radius_m);
    let foot_radius_m = feet_radius[0];
    for (leg, &r) in Leg::ALL.iter().zip(&feet_radius) {
        if (r - foot_radius_m).abs() > 1e-12 {
            return Err(Error::InconsistentFootRadius {
                first_link: names.foot(Leg::FrontRight).to_owned(),
                first_radius_m: foot_radius_m,
                link: names.foot(*leg).to_owned(),
                radius_m: r,
            });
        }
    }

    let links = urdf
        .links
        .iter()
        .map(link_info)
        .collect::<Result<Vec<_>>>()?;
    for info in &links {
        let needs_mass = info.name == trunk || joints.iter().any(|j| j.child_link == info.name);
        check_mass_properties(info, needs_mass)?;
    }
    let total_mass_kg = links.iter().map(|l| l.mass_kg).sum();

    // Every link at zero joint angles, in the trunk frame, tagged with its planar body.
    let t_root_trunk = tree.zero_pose(trunk)?;
    let mut bodies = Vec::with_capacity(links.len());
    for (link, info) in urdf.links.iter().zip(&links) {
        let t_trunk_link = t_root_trunk.inv_mul(&tree.zero_pose(&link.name)?);
        let chain = tree.chain_to_root(&link.name)?;
        let mut group = BodyGroup::Trunk;
        for (li, leg) in Leg::ALL.iter().enumerate() {
            let thigh_joint = &joints[3 * li + 1].name;
            let calf_joint = &joints[3 * li + 2].name;
            if chain.iter().any(|j| &j.name == calf_joint) {
                group = BodyGroup::Calf(*leg);
            } else if chain.iter().any(|j| &j.name == thigh_joint) {
                group = BodyGroup::Thigh(*leg);
            }
        }
        let r = t_trunk_link.rotation.to_rotation_matrix();
        bodies.push(ZeroPoseBody {
            mass_kg: info.mass_kg,
            com_trunk_m: (t_trunk_link * nalgebra::Point3::from(info.com_m)).coords,
            inertia_trunk: r.matrix() * info.inertia * r.matrix().transpose(),
            group,
        });
    }

    let (planar, planar_exact) = planar::derive(&bodies, &legs, &joints, foot_radius_m);
    let feet = std::array::from_fn(|i| names.feet[i].clone());
    Ok(Robot {
        name: urdf.name.clone(),
        trunk: trunk.to_owned(),
        feet,
        joints,
        legs,
        links,
        total_mass_kg,
        foot_radius_m,
        stand_leg_rad: crate::robot::HOME_LEG_RAD,
        planar,
        planar_exact,
    })
}

/// Loading a robot: the bundled A1, URDF text, a URDF file.
impl Robot {
    /// The Unitree A1 from the bundled `assets/a1` folder (its URDF with the default (A1)
    /// names, its description's stand pose): [`crate::RobotFolder::a1`]'s robot.
    ///
    /// # Panics
    ///
    /// Only if the bundled files are broken, which the crate's tests rule out.
    pub fn a1() -> Robot {
        crate::RobotFolder::a1().robot().clone()
    }

    /// Parses URDF text.
    ///
    /// # Errors
    ///
    /// [`Error::MalformedUrdf`] for invalid XML/URDF (with line and column for XML syntax
    /// errors); [`Error::DuplicateJoint`] / [`Error::DuplicateLink`] for a name declared twice,
    /// [`Error::RepeatedMapName`] for a `names` map that gives one name to two joints or feet;
    /// [`Error::InvalidMass`] / [`Error::InvalidInertia`] for mass properties no body has;
    /// [`Error::MissingJoint`],
    /// [`Error::MissingLink`], [`Error::WrongParent`], [`Error::UnsupportedJointType`],
    /// [`Error::UnsupportedAxis`], [`Error::RotatedJointOrigin`], [`Error::FootNotOnCalf`],
    /// [`Error::MissingFootSphere`], [`Error::InconsistentFootRadius`], [`Error::DegenerateLeg`],
    /// [`Error::InvalidLimits`] or [`Error::NonFinite`] when the robot does not have the required
    /// topology (see the crate docs).
    pub fn from_urdf_str(xml: &str, names: &JointNameMap) -> Result<Robot> {
        scan(xml)?;
        let urdf = urdf_rs::read_from_string(xml).map_err(|e| Error::MalformedUrdf {
            line: None,
            column: None,
            source: Box::new(e),
        })?;
        build(&urdf, names)
    }

    /// Reads and parses a URDF file.
    ///
    /// # Errors
    ///
    /// [`Error::Io`] if the file cannot be read, otherwise as [`Robot::from_urdf_str`].
    pub fn from_urdf_file(path: impl AsRef<Path>, names: &JointNameMap) -> Result<Robot> {
        let path = path.as_ref();
        let xml = std::fs::read_to_string(path).map_err(|source| Error::Io {
            path: path.to_path_buf(),
            source,
        })?;
        Robot::from_urdf_str(&xml, names)
    }
}
