//! Distributed rendering: a picture rendered by the ranks of a job, each reading only its own
//! z-slab of the volume, composed so that the picture is bit for bit the single process's for
//! every rank count.
//!
//! The ranks talk through a small [`Communicator`] (byte messages matched by sender and
//! [`Tag`]); an MPI job implements it (the CLI's `mpi` feature) and so does [`InProcess`]
//! (threads of one process, [`run_in_process`]), which the exactness tests run on.
//!
//! | module | idea |
//! |---|---|
//! | [`axis`] | axis-aligned views: the rank split of fixed 64-plane bricks, per-rank brick renders, direct-send strip exchange, the fold tree per strip, shading on rank 0 |
//! | [`rotated`](mod@rotated) | rotated views (`exact`, light at the eye): each ray's brick runs per slab, composed per pixel |
//! | [`shear_warp`](mod@shear_warp) | shear-warp views: slabs of the principal axis, strips of the intermediate image folded per strip, warped on rank 0 |
//! | [`frames`] | a movie's frames round robin, joined in order on rank 0 |
//! | [`codec`] | the wire forms of columns, ray parts, rays and rank statistics |
//! | [`gather`] | every rank's part and statistics to rank 0 |
//! | [`comm`], [`in_process`] | the communicator trait and its in-process implementation |

pub mod axis;
pub mod codec;
pub mod comm;
mod error;
pub mod frames;
pub mod gather;
pub mod in_process;
pub mod rotated;
pub mod shear_warp;

pub use axis::{AxisPicture, render_axis};
pub use comm::{CommError, Communicator, Tag};
pub use error::DistributedError;
pub use gather::GatherReport;
pub use in_process::{InProcess, run_in_process};
pub use rotated::{RotatedPicture, render_rotated};
pub use shear_warp::{ShearWarpPicture, render_shear_warp};

#[cfg(test)]
mod tests;
