//! `tunnelvis refine` (being built).

/// Arguments of `tunnelvis refine`.
#[derive(clap::Args, Debug)]
pub struct RefineArgs {}

/// Run `tunnelvis refine`.
pub fn run(_args: RefineArgs) -> anyhow::Result<()> {
    anyhow::bail!("`tunnelvis refine` is not built yet")
}
