//! `tunnelvis demo` (being built).

/// Arguments of `tunnelvis demo`.
#[derive(clap::Args, Debug)]
pub struct DemoArgs {}

/// Run `tunnelvis demo`.
pub fn run(_args: DemoArgs) -> anyhow::Result<()> {
    anyhow::bail!("`tunnelvis demo` is not built yet")
}
