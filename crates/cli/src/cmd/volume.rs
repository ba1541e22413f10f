//! `tunnelvis volume` (being built).

/// Arguments of `tunnelvis volume`.
#[derive(clap::Args, Debug)]
pub struct VolumeArgs {}

/// Run `tunnelvis volume`.
pub fn run(_args: VolumeArgs) -> anyhow::Result<()> {
    anyhow::bail!("`tunnelvis volume` is not built yet")
}
