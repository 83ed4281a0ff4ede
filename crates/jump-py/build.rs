//! Gives the extension module an rpath to the MuJoCo library of this checkout (`.deps/mujoco`,
//! installed by scripts/setup.sh), so that `import a1jump` finds libmujoco from a virtual
//! environment anywhere. The workspace's `$ORIGIN`-relative rpaths only fit binaries under
//! `target/`.
#![allow(clippy::print_stdout)] // a build script talks to cargo through stdout

use std::path::PathBuf;

fn main() {
    println!("cargo:rerun-if-env-changed=MUJOCO_DYNAMIC_LINK_DIR");
    let dir = std::env::var_os("MUJOCO_DYNAMIC_LINK_DIR")
        .map(PathBuf::from)
        .filter(|p| p.is_absolute())
        .unwrap_or_else(|| PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../.deps/mujoco"));
    let dir = dir.canonicalize().unwrap_or(dir);
    println!("cargo:rustc-link-arg-cdylib=-Wl,-rpath,{}", dir.display());
}
