//! `jumpctl export`: a policy file (a run folder's `policy.sacp` or a committed `.sacp`) as an
//! ONNX model, observation normalization included (graph: sac's `onnx` module docs). Needs no
//! simulator.

use std::path::PathBuf;

use anyhow::Context;
use sac::{OnnxModelInfo, POLICY_FILE, Policy};

use super::fs;

/// Arguments of `jumpctl export`.
#[derive(clap::Args, Debug)]
#[command(group = clap::ArgGroup::new("source").required(true).args(["run", "policy"]))]
pub(crate) struct ExportArgs {
    /// A run folder (`jumpctl train --out DIR`): exports its `policy.sacp`.
    #[arg(long)]
    run: Option<PathBuf>,
    /// A policy file, e.g. `assets/policies/blocks-10cm-high.sacp`.
    #[arg(long)]
    policy: Option<PathBuf>,
    /// The ONNX model to write (atomically; its folder is created).
    #[arg(long)]
    out: PathBuf,
}

pub(crate) fn run(args: &ExportArgs) -> anyhow::Result<()> {
    let source = match (&args.run, &args.policy) {
        (Some(dir), _) => dir.join(POLICY_FILE),
        (None, Some(file)) => file.clone(),
        (None, None) => anyhow::bail!("give --run DIR or --policy FILE"),
    };
    let policy =
        Policy::load(&source).with_context(|| format!("reading policy {}", source.display()))?;
    // The container's own checksum (its last 8 bytes; `Policy::load` has just verified it).
    let bytes = std::fs::read(&source).with_context(|| format!("reading {}", source.display()))?;
    let checksum = bytes
        .len()
        .checked_sub(8)
        .and_then(|n| bytes[n..].try_into().ok())
        .map(u64::from_le_bytes)
        .context("policy file too short for its checksum")?;
    let info = OnnxModelInfo {
        producer_name: "jumpctl".into(),
        producer_version: env!("CARGO_PKG_VERSION").into(),
        metadata: vec![
            ("source".into(), source.display().to_string()),
            ("source_checksum".into(), format!("{checksum:016x}")),
        ],
    };
    let model = policy.to_onnx(&info);
    fs::write_atomic(&args.out, &model)?;
    println!(
        "wrote {} ({} bytes): obs [N, {}] -> action [N, {}], normalizer: {}",
        args.out.display(),
        model.len(),
        policy.obs_dim(),
        policy.act_dim(),
        if policy.normalizer().is_some() {
            "in the graph"
        } else {
            "none"
        }
    );
    Ok(())
}
