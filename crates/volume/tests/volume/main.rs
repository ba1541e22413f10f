//! Integration tests of the volume renderer, linked as one test binary
//! (`cargo test -p tunnelvis-volume --test volume`; a module by name filter, e.g.
//! `cargo test -p tunnelvis-volume --test volume rotated::`): the golden picture of the
//! report's defaults ([`golden`]), the rotated views of Ch. 5.2 ([`rotated`]) and their
//! shear-warp method against `exact` ([`shear_warp`]).

mod golden;
mod rotated;
mod shear_warp;
