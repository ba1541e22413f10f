//! `--mpi`: `tunnelvis volume` and `tunnelvis animate` distributed over the ranks of an MPI job
//! (issue 14; docs/mpi.md), through rsmpi over the system's Open MPI.
//!
//! * `volume --mpi` ([`composite`]): sort-last compositing. Rank r reads only its contiguous
//!   range of 64-plane z-bricks, renders the per-column segments of its bricks, and the ranks
//!   combine them with the fixed fold tree of `volume::bricks` (direct-send by picture strips);
//!   rank 0 shades the obstacles on the composed S map and writes the picture, byte for byte
//!   what the single-process `volume` writes. Rotated views by `exact` with the light at the
//!   eye ([`rotated`]): the same z-slabs; each rank marches every ray through its slab and keeps
//!   the ray's brick runs there, the strip owners concatenate them in the ray's slab order and
//!   fold them with the serial renderer's tree. `--method nearest` and `--light` are refused.
//! * `animate --mpi` ([`frames`]): frame f on rank (f − first) mod N; each rank encodes its own
//!   frames, rank 0 joins them in order into the GIF/APNG/`.tek` (or every rank writes its own
//!   numbered PNGs).
//!
//! The feature `mpi` of the `tunnelvis` package builds it
//! (`cargo build --release -p tunnelvis --features mpi`); without it `--mpi` is an error that
//! says so (`REBUILD_HINT`).

#[cfg(feature = "mpi")]
mod comm;
#[cfg(feature = "mpi")]
mod composite;
#[cfg(feature = "mpi")]
mod frames;
#[cfg(feature = "mpi")]
mod rotated;

use crate::cmd::animate::AnimateArgs;
use crate::cmd::volume::VolumeArgs;

/// How to get a binary that runs `--mpi` (the error of a default build).
#[cfg(not(feature = "mpi"))]
pub const REBUILD_HINT: &str = "--mpi: this tunnelvis was built without MPI support; rebuild \
     it with `cargo build --release -p tunnelvis --features mpi` (needs Open MPI and libclang: \
     apt-get install libopenmpi-dev openmpi-bin libclang-dev) and run it under \
     `mpirun -np N target/release/tunnelvis ... --mpi` (or `srun` under Slurm)";

/// `tunnelvis volume --mpi`.
pub fn volume(args: VolumeArgs) -> anyhow::Result<()> {
    #[cfg(feature = "mpi")]
    {
        composite::run(args)
    }
    #[cfg(not(feature = "mpi"))]
    {
        let _ = args;
        anyhow::bail!(REBUILD_HINT)
    }
}

/// `tunnelvis animate --mpi`.
pub fn animate(args: AnimateArgs) -> anyhow::Result<()> {
    #[cfg(feature = "mpi")]
    {
        frames::run(args)
    }
    #[cfg(not(feature = "mpi"))]
    {
        let _ = args;
        anyhow::bail!(REBUILD_HINT)
    }
}
