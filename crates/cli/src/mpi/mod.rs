//! `--mpi`: `tunnelvis volume` and `tunnelvis animate` distributed over the ranks of an MPI job
//! (docs/mpi.md), through rsmpi over the system's Open MPI. The distributed rendering itself is
//! `volume::distributed` (tested in-process); this module holds only the rsmpi communicator
//! ([`comm`]) and the drivers:
//!
//! * `volume --mpi` ([`volume`](mod@volume)): sort-last compositing of z-slabs, axis-aligned
//!   views and rotated views by `exact` with the light at the eye; `--method nearest` and
//!   `--light` are refused.
//! * `animate --mpi` ([`animate`](mod@animate)): frame f on rank (f − first) mod N; each rank
//!   encodes its own frames, rank 0 joins them in order into the GIF/APNG/`.tek` (or every rank
//!   writes its own numbered PNGs).
//!
//! The feature `mpi` of the `tunnelvis` package builds it
//! (`cargo build --release -p tunnelvis --features mpi`); without it `--mpi` is an error that
//! says so (`REBUILD_HINT`).

#[cfg(feature = "mpi")]
mod animate;
#[cfg(feature = "mpi")]
mod comm;
#[cfg(feature = "mpi")]
mod volume;

use crate::job::movie::MovieJob;
use crate::job::volume::VolumeJob;
use crate::output::Destination;

/// Marks an error that this rank has already printed on its standard error (the ranks print
/// before they agree to exit: see `comm::Ranks::agree`), so `main` only sets the exit status.
#[derive(Debug, Clone, Copy)]
pub struct Reported;

impl std::fmt::Display for Reported {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("(reported above)")
    }
}

/// How to get a binary that runs `--mpi` (the error of a default build).
#[cfg(not(feature = "mpi"))]
pub const REBUILD_HINT: &str = "--mpi: this tunnelvis was built without MPI support; rebuild \
     it with `cargo build --release -p tunnelvis --features mpi` (needs Open MPI and libclang: \
     apt-get install libopenmpi-dev openmpi-bin libclang-dev) and run it under \
     `mpirun -np N target/release/tunnelvis ... --mpi` (or `srun` under Slurm)";

/// `tunnelvis volume --mpi` of the checked output and job (their errors are agreed by the
/// ranks after MPI starts).
pub fn volume(prepared: anyhow::Result<(String, Destination, VolumeJob)>) -> anyhow::Result<()> {
    #[cfg(feature = "mpi")]
    {
        volume::run(prepared)
    }
    #[cfg(not(feature = "mpi"))]
    {
        let _ = prepared;
        anyhow::bail!(REBUILD_HINT)
    }
}

/// `tunnelvis animate --mpi` of the checked movie (its error agreed by the ranks).
pub fn animate(job: anyhow::Result<MovieJob>) -> anyhow::Result<()> {
    #[cfg(feature = "mpi")]
    {
        animate::run(job)
    }
    #[cfg(not(feature = "mpi"))]
    {
        let _ = job;
        anyhow::bail!(REBUILD_HINT)
    }
}
