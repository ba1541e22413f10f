//! `tunnelvis view` (being built).

/// Arguments of `tunnelvis view`.
#[derive(clap::Args, Debug)]
pub struct ViewArgs {}

/// Run `tunnelvis view`.
pub fn run(_args: ViewArgs) -> anyhow::Result<()> {
    anyhow::bail!("`tunnelvis view` is not built yet")
}
