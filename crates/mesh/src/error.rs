//! Typed errors of the mesh crate.

/// Everything that can go wrong building or drawing a mesh.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum MeshError {
    /// A viewing parameter is not finite (or an exaggeration / distance is not positive).
    #[error("invalid view parameter {name} = {value}: {expected}")]
    InvalidView {
        /// Parameter name (`azimuth`, `elevation`, `exaggeration`, `distance`).
        name: &'static str,
        /// The value given.
        value: f64,
        /// What was expected.
        expected: &'static str,
    },
    /// Perspective: a node lies at or behind the eye.
    #[error(
        "--perspective {distance:e}: the eye is inside the surface (a node lies {depth:e} in front of the centre); use a larger distance"
    )]
    EyeInsideSurface {
        /// The viewing distance from the centre of the data.
        distance: f64,
        /// The node's depth relative to the centre.
        depth: f64,
    },
    /// The grid has no segment between two nodes with values: nothing to draw.
    #[error("the grid has no two adjacent nodes with values: no mesh line to draw")]
    NoSegments,
    /// The data's coordinates are too large or too finely spaced for exact predicates.
    #[error(
        "the mesh's {what} is {value:e}: exact hidden-line removal needs every coordinate within ±{max:e} (x, y and the exaggerated z) and grid spacings of at least {min:e}; rescale the data or --exaggerate"
    )]
    OutOfRange {
        /// What is out of range (`largest coordinate`, `smallest spacing`).
        what: &'static str,
        /// Its value.
        value: f64,
        /// The largest magnitude allowed.
        max: f64,
        /// The smallest spacing allowed.
        min: f64,
    },
    /// A grid is too large for 32-bit node indices.
    #[error("grid of {0} nodes is too large (at most 2^32 − 1)")]
    TooLarge(usize),
    /// The projected mesh's bounds are not finite (a value or an exaggerated height beyond
    /// ±1.8e308, or NaN), so no scale fits it to the viewport.
    #[error(
        "the projected mesh spans u {u_min}…{u_max}, v {v_min}…{v_max}: not finite, so it cannot be fitted to the picture (values or --exaggerate too large?)"
    )]
    NonFiniteBounds {
        /// Least u.
        u_min: f64,
        /// Greatest u.
        u_max: f64,
        /// Least v.
        v_min: f64,
        /// Greatest v.
        v_max: f64,
    },
    /// A viewport has no area.
    #[error("viewport {width}×{height} has no area")]
    EmptyViewport {
        /// Width in pixels.
        width: u32,
        /// Height in pixels.
        height: u32,
    },
}
