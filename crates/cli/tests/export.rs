//! `jumpctl export` end to end: a committed policy file and a run folder give the ONNX model
//! sac's `Policy::to_onnx` makes, with the source recorded; a missing source is refused and
//! nothing is written. (onnxruntime's actions are compared with the Rust policy's in
//! crates/jump-py/python/tests/test_onnx_export.py.)
#![allow(clippy::unwrap_used, clippy::expect_used)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use sac::{OnnxModelInfo, Policy};

fn jumpctl(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_jumpctl"))
        .args(args)
        .output()
        .unwrap()
}

fn committed_policy() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../assets/policies/blocks-10cm-high.sacp")
}

/// The model sac writes for `source` with the metadata `jumpctl export` records.
fn expected_model(source: &Path) -> Vec<u8> {
    let bytes = std::fs::read(source).unwrap();
    let checksum = u64::from_le_bytes(bytes[bytes.len() - 8..].try_into().unwrap());
    assert_eq!(
        checksum,
        sac::checkpoint::checksum(&bytes[..bytes.len() - 8])
    );
    let info = OnnxModelInfo {
        producer_name: "jumpctl".into(),
        producer_version: env!("CARGO_PKG_VERSION").into(),
        metadata: vec![
            ("source".into(), source.display().to_string()),
            ("source_checksum".into(), format!("{checksum:016x}")),
        ],
    };
    Policy::load(source).unwrap().to_onnx(&info)
}

#[test]
fn exports_a_policy_file_and_a_run_folder() {
    let dir = tempfile::tempdir().unwrap();
    let src = committed_policy();
    let out = dir.path().join("nested/policy.onnx");
    let o = jumpctl(&[
        "export",
        "--policy",
        src.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        stdout.contains("obs [N, 780] -> action [N, 12]"),
        "{stdout}"
    );
    assert_eq!(std::fs::read(&out).unwrap(), expected_model(&src));

    let run = dir.path().join("run");
    std::fs::create_dir(&run).unwrap();
    std::fs::copy(&src, run.join("policy.sacp")).unwrap();
    let out2 = dir.path().join("run.onnx");
    let o = jumpctl(&[
        "export",
        "--run",
        run.to_str().unwrap(),
        "--out",
        out2.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(
        std::fs::read(&out2).unwrap(),
        expected_model(&run.join("policy.sacp"))
    );
}

#[test]
fn refuses_a_missing_or_ambiguous_source() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("p.onnx");
    let o = jumpctl(&[
        "export",
        "--run",
        dir.path().join("no-run").to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(!o.status.success());
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(stderr.contains("policy.sacp"), "{stderr}");
    let o = jumpctl(&["export", "--out", out.to_str().unwrap()]);
    assert!(!o.status.success());
    let src = committed_policy();
    let o = jumpctl(&[
        "export",
        "--run",
        dir.path().to_str().unwrap(),
        "--policy",
        src.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(!o.status.success());
    assert!(!out.exists());
}
