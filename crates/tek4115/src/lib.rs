//! # tek4115 — the Tektronix 4100-series (4115B) host protocol
//!
//! Everything tunnelvis shows on a terminal ends up as 4100-series command bytes. This crate
//! knows the protocol alone (it never depends on the producers):
//!
//! - [`command`]: the typed [`Command`] enum and parameter value types ([`Xy`], [`Real`]).
//! - `params`: byte encodings of integers, reals, xy addresses (with byte omission), integer
//!   and character arrays, packed pixel arrays and runlength codes (`docs/tek4100-protocol.md` §2).
//! - `encoder`: writes commands to any `io::Write`; turns a [`scene::Scene`] into a stream.
//! - `decoder`: a streaming nom parser from bytes back to commands, resynchronising on garbage.
//! - `transcript`: a readable one-command-per-line listing for snapshot tests and users.
//! - [`emulator`]: executes commands on a 1280×1024, 8-plane framebuffer and renders a PNG.

pub mod command;
pub mod coords;
pub mod emulator;

pub use command::{ColorMapEntry, Command, Real, Xy};
pub use coords::{DEFAULT_WINDOW, Window};
