//! The crate's only unsafe code: direct calls into the MuJoCo C library that mujoco-rs does not
//! wrap without a panic path.
#![allow(unsafe_code)]

use std::ffi::CStr;

/// `mj_version()` of the loaded library, e.g. 3017000 for 3.17.0.
pub(crate) fn linked_version_number() -> i32 {
    // SAFETY: mj_version is a pure query of a constant compiled into the library; it takes no
    // arguments and touches no state.
    unsafe { mujoco_rs::mujoco_c::mj_version() }
}

/// `mj_versionString()` of the loaded library, e.g. "3.17.0".
pub(crate) fn linked_version_string() -> String {
    // SAFETY: mj_versionString returns a pointer to a static NUL-terminated string owned by the
    // library, valid for the life of the process.
    let raw = unsafe { CStr::from_ptr(mujoco_rs::mujoco_c::mj_versionString()) };
    raw.to_string_lossy().into_owned()
}
