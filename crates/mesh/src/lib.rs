//! # mesh — surface meshes from any viewpoint with exact hidden-line removal (report §2.4)
//!
//! The report's "general surface mesh": the grid lines of a (refined) pressure surface seen by
//! an observer at azimuth θ and elevation φ, hidden lines removed, drawn as terminal vectors
//! ("hardware lines") or point by point ("software lines", Bresenham + RASTER WRITE).
//!
//! ## Viewing convention (one everywhere: crate, CLI, CSV, README)
//! P = (x, y, s·z) with the vertical exaggeration s; toward-viewer e = (cosφ·cosθ, cosφ·sinθ,
//! sinφ); screen right r = (−sinθ, cosθ, 0); screen up t = e × r = (−sinφ·cosθ, −sinφ·sinθ,
//! cosφ); view coordinates **u = P·r, v = P·t**, depth **w = P·e, larger = nearer the viewer**.
//! Orthographic as in the report; optional perspective with a distance ([`view`]). Fitting to a
//! viewport happens afterwards and for drawing only ([`fit`]).
//!
//! ## Pipeline
//! 1. [`surface::Surface::new`]: project every node once (shared bit-identically), list the
//!    grid-line segments and the two triangles per cell (diagonal (i, j)–(i+1, j+1); NaN nodes
//!    remove their cells).
//! 2. [`hidden::visible_pieces`]: exact hidden-line removal. The rule is segment versus
//!    triangle with interval union ([`hidden`]: exact `robust` predicates, closed triangles,
//!    strictly behind; no data-set tolerance); the default method computes the same pieces by
//!    quantitative invisibility over the silhouette and boundary edges ([`invisibility`], binned
//!    along their length by [`segment_bins`]), so a segment costs the silhouettes near it, not
//!    the triangles; ties and placed grids go to the per-triangle test over uniform bins
//!    ([`bins`]). For very long thin grids a front-to-back horizon ([`horizon`]: exact screen
//!    envelopes of the cells in front) decides most segments first and sends quantitative
//!    invisibility only the stretches near the visible outline.
//! 3. [`chain::chain_pieces`]: visible pieces joined into polylines along each grid line.
//! 4. [`draw`]: a [`scene::Scene`] with hardware lines (polylines) or software lines
//!    (Bresenham pixels, each with its own colour, as [`scene::pixels::PixelPath`]), and
//!    optionally the axes box with tick labels ([`axes`]).

pub mod axes;
pub mod bins;
pub mod chain;
pub mod draw;
pub mod error;
pub mod fit;
pub mod hidden;
pub mod horizon;
pub mod invisibility;
pub mod segment_bins;
pub mod surface;
pub mod view;

pub use error::MeshError;
pub use hidden::{
    Bucketing, HiddenLineStats, Visibility, VisiblePiece, visible_pieces, visible_pieces_with,
};
pub use surface::Surface;
pub use view::{Projector, View, ViewBasis};
