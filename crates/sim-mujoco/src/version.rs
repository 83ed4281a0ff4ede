//! Start-up check that the loaded libmujoco is the version the bindings were generated for.

use crate::error::{Error, Result};
use crate::ffi;

/// The MuJoCo version jumpctl's bindings target (mujoco-rs 7.0.0+mj-3.17.0).
pub const EXPECTED_MUJOCO_VERSION: &str = "3.17.0";

/// The version number MuJoCo's headers encode for [`EXPECTED_MUJOCO_VERSION`] (`mjVERSION_HEADER`).
pub const EXPECTED_MUJOCO_VERSION_NUMBER: i32 = mujoco_rs::mujoco_c::mjVERSION_HEADER as i32;

/// The version string of the libmujoco loaded into this process.
pub fn loaded_mujoco_version() -> String {
    ffi::linked_version_string()
}

/// Checks that the loaded libmujoco is 3.17.0.
///
/// # Errors
/// [`Error::VersionMismatch`] naming both versions when it is not.
pub fn check_mujoco_version() -> Result<()> {
    compare_versions(ffi::linked_version_number(), &ffi::linked_version_string())
}

/// The comparison behind [`check_mujoco_version`], separate so that a mismatch can be tested
/// without a second library.
pub(crate) fn compare_versions(linked_number: i32, linked_string: &str) -> Result<()> {
    if linked_number == EXPECTED_MUJOCO_VERSION_NUMBER {
        Ok(())
    } else {
        Err(Error::VersionMismatch {
            expected: EXPECTED_MUJOCO_VERSION.to_owned(),
            found: format!("{linked_string} (mj_version() = {linked_number})"),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_loaded_library_is_3_17_0() {
        check_mujoco_version().unwrap();
        assert_eq!(loaded_mujoco_version(), EXPECTED_MUJOCO_VERSION);
        assert_eq!(EXPECTED_MUJOCO_VERSION_NUMBER, 3_017_000);
    }

    #[test]
    fn a_wrong_version_is_a_clear_error() {
        let err = compare_versions(2_002_002, "2.2.2").unwrap_err();
        let msg = err.to_string();
        assert!(matches!(err, Error::VersionMismatch { .. }));
        assert!(msg.contains("2.2.2") && msg.contains("3.17.0"), "{msg}");
    }
}
