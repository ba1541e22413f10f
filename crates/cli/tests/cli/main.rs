//! End-to-end tests of the `tunnelvis` binary, one module per subcommand or theme, linked as one
//! test binary (`cargo test -p tunnelvis --test cli`; a module or test by name filter, e.g.
//! `cargo test -p tunnelvis --test cli volume_cli::`). The shared harness is [`common`]; insta
//! snapshots are in `tests/cli/snapshots/`. The `mpirun` tests (`mpi_cli`) need the `mpi`
//! feature and Open MPI (`.ci/run`).

mod common;

mod animate_cli;
mod color_by_cli;
mod contour_cli;
mod demo_cli;
mod hostile_cli;
mod interp_cli;
mod interp_hostile;
mod kill_cli;
mod mesh_cli;
#[cfg(feature = "mpi")]
mod mpi_cli;
mod mpi_flag;
mod picture_cli;
mod plot3d_cli;
mod shear_warp_cli;
mod stream_snapshots;
mod transcript_cli;
mod view_cli;
mod volume_cli;
mod volume_hardening;
mod volume_tek;
mod wire_cli;
