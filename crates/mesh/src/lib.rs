//! # mesh — general surface meshes with exact hidden-line removal (report §2.4)
//!
//! **Not built yet.** This crate is a placeholder so the workspace has the layout of
//! `docs/design.md`; it exports nothing. The planned contents, for the issue that builds it:
//! an observer (azimuth, elevation) with orthographic projection (`algorithms.md` §6), the
//! surface of an `interp::Grid` split into the report's two triangles per cell, exact
//! segment-versus-triangle occlusion with interval union (§7.2, curing Janssen's diagonal and
//! tolerance defects) and Bresenham rasterisation for the report's "software lines".
