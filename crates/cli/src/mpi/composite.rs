//! `volume --mpi` (in progress).

use crate::cmd::volume::VolumeArgs;

/// Run `tunnelvis volume --mpi`.
pub fn run(_args: VolumeArgs) -> anyhow::Result<()> {
    anyhow::bail!("volume --mpi: sort-last compositing is not built yet")
}
