//! `jumpctl render` — being written in this session; until then it reports that it is not built.

/// Arguments of `jumpctl render` (placeholder until the subcommand is written).
#[derive(clap::Args, Debug)]
pub(crate) struct RenderArgs {}

pub(crate) fn run(_args: &RenderArgs) -> anyhow::Result<()> {
    anyhow::bail!("jumpctl render is not built yet")
}
