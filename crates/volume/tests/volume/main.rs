//! Integration tests of the volume renderer, linked as one test binary
//! (`cargo test -p tunnelvis-volume --test volume`; a module by name filter, e.g.
//! `cargo test -p tunnelvis-volume --test volume rotated::`): the golden picture of the
//! report's defaults ([`golden`]) and the rotated views of Ch. 5.2 ([`rotated`]).

mod golden;
mod rotated;
