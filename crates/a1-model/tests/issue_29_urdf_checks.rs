//! Issue 29, point 4: a URDF is checked against what a body can be (no negative or missing
//! masses, no impossible inertias), no name is declared twice, and a malformed URDF's error
//! names the line and column.
#![allow(clippy::unwrap_used, clippy::expect_used, clippy::panic)]

use a1_model::{A1_URDF, Error, JointNameMap, Robot};

fn load(xml: &str) -> Error {
    Robot::from_urdf_str(xml, &JointNameMap::default()).expect_err("must not load")
}

/// The A1 URDF with the first `from` replaced by `to` (which must be present).
fn a1_with(from: &str, to: &str) -> String {
    assert!(A1_URDF.contains(from), "{from:?} not in the A1 URDF");
    A1_URDF.replacen(from, to, 1)
}

/// 1-based line of the `n`-th (0-based) occurrence of `needle` in `text`.
fn line_of(text: &str, needle: &str, n: usize) -> u64 {
    let at = text.match_indices(needle).nth(n).unwrap().0;
    1 + text[..at].matches('\n').count() as u64
}

#[test]
fn a_negative_mass_is_refused_naming_the_link() {
    let err = load(&a1_with(
        "<mass value=\"0.696\"/>",
        "<mass value=\"-0.696\"/>",
    ));
    let text = err.to_string();
    match err {
        Error::InvalidMass { link, mass_kg, .. } => {
            assert_eq!(link, "FR_hip");
            assert_eq!(mass_kg, -0.696);
        }
        other => panic!("expected InvalidMass, got {other:?}"),
    }
    assert!(
        text.contains("FR_hip") && text.contains("-0.696 kg") && text.contains("negative"),
        "{text}"
    );
}

#[test]
fn a_moving_link_without_mass_is_refused() {
    let err = load(&a1_with("<mass value=\"1.013\"/>", "<mass value=\"0\"/>"));
    let text = err.to_string();
    assert!(matches!(err, Error::InvalidMass { .. }), "{err:?}");
    assert!(
        text.contains("FR_thigh") && text.contains("positive mass"),
        "{text}"
    );
}

#[test]
fn impossible_inertias_are_refused_naming_the_link() {
    // A negative moment: not positive definite.
    let err = load(&a1_with("ixx=\"0.000469\"", "ixx=\"-0.000469\""));
    let text = err.to_string();
    match &err {
        Error::InvalidInertia {
            link,
            principal_kg_m2,
            ..
        } => {
            assert_eq!(link, "FR_hip");
            assert!(principal_kg_m2[0] < 0.0, "{principal_kg_m2:?}");
        }
        other => panic!("expected InvalidInertia, got {other:?}"),
    }
    assert!(
        text.contains("FR_hip") && text.contains("positive-definite"),
        "{text}"
    );
    // Positive moments that no body has (izz > ixx + iyy).
    let err = load(&a1_with("izz=\"0.0456542\"", "izz=\"0.5\""));
    let text = err.to_string();
    assert!(matches!(err, Error::InvalidInertia { .. }), "{err:?}");
    assert!(
        text.contains("trunk") && text.contains("sum of the other two"),
        "{text}"
    );
}

#[test]
fn a_joint_declared_twice_is_refused_with_both_lines() {
    let xml = a1_with(
        "<joint name=\"RL_calf_joint\"",
        "<joint name=\"FR_calf_joint\"",
    );
    let first = line_of(&xml, "<joint name=\"FR_calf_joint\"", 0);
    let second = line_of(&xml, "<joint name=\"FR_calf_joint\"", 1);
    let err = load(&xml);
    let text = err.to_string();
    match err {
        Error::DuplicateJoint {
            name,
            first_line,
            line,
        } => {
            assert_eq!(name, "FR_calf_joint");
            assert_eq!((first_line, line), (first, second));
        }
        other => panic!("expected DuplicateJoint, got {other:?}"),
    }
    assert!(
        text.contains("joint `FR_calf_joint` twice")
            && text.contains(&format!("lines {first} and {second}")),
        "{text}"
    );
}

#[test]
fn a_link_declared_twice_or_a_name_mapped_twice_is_refused() {
    let xml = a1_with("<link name=\"RL_foot\">", "<link name=\"FR_foot\">");
    let text = load(&xml).to_string();
    assert!(text.contains("link `FR_foot` twice"), "{text}");
    // Two joints of the map under one URDF name: two legs would share one chain.
    let mut names = JointNameMap::default();
    names.joints[3] = "FR_hip_joint".to_owned();
    let err = Robot::from_urdf_str(A1_URDF, &names).unwrap_err();
    let text = err.to_string();
    assert!(matches!(err, Error::RepeatedMapName { .. }), "{err:?}");
    assert!(
        text.contains("FR_hip_joint") && text.contains("FR hip") && text.contains("FL hip"),
        "{text}"
    );
}

#[test]
fn a_malformed_urdf_error_names_line_and_column() {
    // A broken attribute list in the FR_hip link's opening tag.
    let xml = a1_with("<link name=\"FR_hip\">", "<link name=\"FR_hip\" <");
    let expected_line = line_of(&xml, "<link name=\"FR_hip\" <", 0);
    let err = load(&xml);
    match &err {
        Error::MalformedUrdf { line, column, .. } => {
            assert_eq!(*line, Some(expected_line));
            assert!(column.is_some());
        }
        other => panic!("expected MalformedUrdf, got {other:?}"),
    }
    assert!(
        err.to_string()
            .contains(&format!("malformed URDF at line {expected_line}, column")),
        "{err}"
    );
    // The fixture with an unclosed <link>: the mismatch is at `</robot>` (line 7).
    let xml = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../tests/fixtures/urdf/malformed.urdf"
    ))
    .unwrap();
    let err = load(&xml);
    let text = err.to_string();
    assert!(text.contains("at line 7, column"), "{text}");
    let reason = std::error::Error::source(&err).unwrap().to_string();
    assert!(reason.contains("robot"), "{reason}");
}
