//! `jumpctl plot` — being written in this session; until then it reports that it is not built.

/// Arguments of `jumpctl plot` (placeholder until the subcommand is written).
#[derive(clap::Args, Debug)]
pub(crate) struct PlotArgs {}

pub(crate) fn run(_args: &PlotArgs) -> anyhow::Result<()> {
    anyhow::bail!("jumpctl plot is not built yet")
}
