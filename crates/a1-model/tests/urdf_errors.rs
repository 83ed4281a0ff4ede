//! Each bad URDF gives its own error variant (fixtures in the repo's tests/fixtures/urdf/).
#![allow(clippy::unwrap_used, clippy::expect_used)]

use a1_model::{Error, JointNameMap, Robot};

fn fixture(name: &str) -> String {
    format!(
        "{}/../../tests/fixtures/urdf/{name}",
        env!("CARGO_MANIFEST_DIR")
    )
}

fn load(name: &str) -> Error {
    Robot::from_urdf_file(fixture(name), &JointNameMap::default())
        .expect_err("fixture must not load")
}

#[test]
fn missing_file_is_io_error_with_path() {
    let err = load("does_not_exist.urdf");
    match &err {
        Error::Io { path, source } => {
            assert!(path.ends_with("does_not_exist.urdf"));
            assert_eq!(source.kind(), std::io::ErrorKind::NotFound);
        }
        other => panic!("expected Io, got {other:?}"),
    }
    assert!(err.to_string().contains("does_not_exist.urdf"));
    assert!(std::error::Error::source(&err).is_some());
}

#[test]
fn malformed_xml_keeps_the_parser_error_as_source() {
    let err = load("malformed.urdf");
    assert!(matches!(err, Error::MalformedUrdf { .. }), "{err:?}");
    let source = std::error::Error::source(&err).expect("parser error kept as source");
    assert!(!source.to_string().is_empty());
    // Not XML at all, from a string.
    let err = Robot::from_urdf_str("this is not xml", &JointNameMap::default()).unwrap_err();
    assert!(matches!(err, Error::MalformedUrdf { .. }), "{err:?}");
}

#[test]
fn missing_joint_names_the_joint() {
    match load("missing_joint.urdf") {
        Error::MissingJoint { name } => assert_eq!(name, "FR_calf_joint"),
        other => panic!("expected MissingJoint, got {other:?}"),
    }
}

#[test]
fn one_complete_leg_is_not_enough() {
    // The A1 with its FL hip joint renamed: FR loads, then FL fails.
    let xml = a1_model::A1_URDF.replace("\"FL_hip_joint\"", "\"FL_abduction\"");
    match Robot::from_urdf_str(&xml, &JointNameMap::default()).unwrap_err() {
        Error::MissingJoint { name } => assert_eq!(name, "FL_hip_joint"),
        other => panic!("expected MissingJoint, got {other:?}"),
    }
}

#[test]
fn wrong_axis_names_joint_and_axes() {
    match load("wrong_axis.urdf") {
        Error::UnsupportedAxis {
            joint,
            axis,
            expected,
        } => {
            assert_eq!(joint, "FR_thigh_joint");
            assert_eq!(axis, [0.0, 0.0, 1.0]);
            assert_eq!(expected, [0.0, 1.0, 0.0]);
        }
        other => panic!("expected UnsupportedAxis, got {other:?}"),
    }
}

#[test]
fn wrong_parent_names_both_links() {
    match load("wrong_parent.urdf") {
        Error::WrongParent {
            joint,
            expected,
            found,
        } => {
            assert_eq!(joint, "FR_calf_joint");
            assert_eq!(expected, "FR_thigh");
            assert_eq!(found, "FR_hip");
        }
        other => panic!("expected WrongParent, got {other:?}"),
    }
}

#[test]
fn rotated_joint_origin_is_rejected() {
    match load("rotated_origin.urdf") {
        Error::RotatedJointOrigin { joint, rpy } => {
            assert_eq!(joint, "FR_thigh_joint");
            assert_eq!(rpy, [0.0, 0.2, 0.0]);
        }
        other => panic!("expected RotatedJointOrigin, got {other:?}"),
    }
}

#[test]
fn foot_without_sphere_is_rejected() {
    match load("no_foot_sphere.urdf") {
        Error::MissingFootSphere { link } => assert_eq!(link, "FR_foot"),
        other => panic!("expected MissingFootSphere, got {other:?}"),
    }
}

#[test]
fn prismatic_knee_is_rejected() {
    match load("prismatic_knee.urdf") {
        Error::UnsupportedJointType { joint, found } => {
            assert_eq!(joint, "FR_calf_joint");
            assert_eq!(found, "prismatic");
        }
        other => panic!("expected UnsupportedJointType, got {other:?}"),
    }
}

#[test]
fn foot_on_the_thigh_is_rejected() {
    match load("foot_not_on_calf.urdf") {
        Error::FootNotOnCalf { foot, calf } => {
            assert_eq!(foot, "FR_foot");
            assert_eq!(calf, "FR_calf");
        }
        other => panic!("expected FootNotOnCalf, got {other:?}"),
    }
}

#[test]
fn wrong_names_map_reports_the_missing_trunk_or_foot() {
    let names = JointNameMap {
        trunk: "base".to_owned(),
        ..JointNameMap::default()
    };
    match Robot::from_urdf_str(a1_model::A1_URDF, &names).unwrap_err() {
        Error::MissingLink { name } => assert_eq!(name, "base"),
        other => panic!("expected MissingLink, got {other:?}"),
    }
    let mut names = JointNameMap::default();
    names.feet[3] = "RL_toe".to_owned();
    match Robot::from_urdf_str(a1_model::A1_URDF, &names).unwrap_err() {
        Error::MissingLink { name } => assert_eq!(name, "RL_toe"),
        other => panic!("expected MissingLink, got {other:?}"),
    }
}

#[test]
fn invalid_limits_and_non_finite_numbers_are_rejected() {
    let xml = a1_model::A1_URDF.replacen(
        "lower=\"-2.69653\" upper=\"-0.916298\"",
        "lower=\"-0.916298\" upper=\"-2.69653\"",
        1,
    );
    match Robot::from_urdf_str(&xml, &JointNameMap::default()).unwrap_err() {
        Error::InvalidLimits {
            joint,
            lower,
            upper,
        } => {
            assert_eq!(joint, "FR_calf_joint");
            assert!(lower > upper);
        }
        other => panic!("expected InvalidLimits, got {other:?}"),
    }
    let xml = a1_model::A1_URDF.replacen("<mass value=\"0.696\"/>", "<mass value=\"nan\"/>", 1);
    match Robot::from_urdf_str(&xml, &JointNameMap::default()) {
        Err(Error::NonFinite { context }) => assert!(context.contains("FR_hip"), "{context}"),
        other => panic!("expected NonFinite, got {other:?}"),
    }
    let xml = a1_model::A1_URDF.replacen("xyz=\"0.1805 0.047 0\"", "xyz=\"inf 0.047 0\"", 1);
    match Robot::from_urdf_str(&xml, &JointNameMap::default()) {
        Err(Error::NonFinite { context }) => assert!(context.contains("FL_hip_joint"), "{context}"),
        other => panic!("expected NonFinite, got {other:?}"),
    }
}

#[test]
fn different_foot_radii_are_rejected() {
    let xml =
        a1_model::A1_URDF.replacen("<sphere radius=\"0.02\"/>", "<sphere radius=\"0.03\"/>", 2);
    // The first two feet (FR, FL) now have 0.03, so RR is the first that differs.
    match Robot::from_urdf_str(&xml, &JointNameMap::default()).unwrap_err() {
        Error::InconsistentFootRadius {
            first_link,
            link,
            first_radius_m,
            radius_m,
        } => {
            assert_eq!(first_link, "FR_foot");
            assert_eq!(link, "RR_foot");
            assert_eq!(first_radius_m, 0.03);
            assert_eq!(radius_m, 0.02);
        }
        other => panic!("expected InconsistentFootRadius, got {other:?}"),
    }
}
