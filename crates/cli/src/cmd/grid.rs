//! `tunnelvis grid` (being built).

/// Arguments of `tunnelvis grid`.
#[derive(clap::Args, Debug)]
pub struct GridArgs {}

/// Run `tunnelvis grid`.
pub fn run(_args: GridArgs) -> anyhow::Result<()> {
    anyhow::bail!("`tunnelvis grid` is not built yet")
}
