//! `tunnelvis transcript` (being built).

/// Arguments of `tunnelvis transcript`.
#[derive(clap::Args, Debug)]
pub struct TranscriptArgs {}

/// Run `tunnelvis transcript`.
pub fn run(_args: TranscriptArgs) -> anyhow::Result<()> {
    anyhow::bail!("`tunnelvis transcript` is not built yet")
}
