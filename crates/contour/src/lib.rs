//! # contour — planar colour contour maps (report §2.3, issue 9)
//!
//! The last stage of the report's pressure system: every display unit of the map area is
//! evaluated on the refined surface (bilinear inside a fine cell, the report's
//! `Z = C1·X + C2·Y + C3·XY + C4`) and classified into one of K colour levels; iso-lines
//! (marching squares at the level boundaries), a colour bar, axes and labels complete the
//! picture. The result is a [`scene::Scene`] that any sink draws: the direct PNG render, the SVG
//! sink, or the `tek4115` encoder (which this crate does not depend on).
//!
//! * [`levels`]: `L = clamp(⌊(z − lo)/(hi − lo)·K⌋, 0, K−1)` or explicit boundaries;
//! * [`classify`]: the display-unit → value → level contract;
//! * [`isolines`]: marching squares and chaining;
//! * [`labels`]: iso-line value labels placed on straight-ish stretches, without overlaps;
//! * [`ticks`]: nice axis ticks and number labels (`scene::ticks`, shared with `mesh`'s axes);
//! * [`map`]: the scene (colour map layout, decorations, map-only output).
//!
//! Choices are collected in `docs/contour.md`.

pub mod classify;
pub mod isolines;
pub mod labels;
pub mod levels;
pub mod map;

pub use classify::{MapArea, Unit};
pub use levels::Levels;
pub use map::{ContourMap, ContourOptions, LevelChoice, contour_map, map_only};
pub use scene::ticks;

/// Why a map cannot be drawn.
#[derive(Debug, thiserror::Error)]
pub enum ContourError {
    /// Bad level options (`--levels`, `--range`, `--levels-at`).
    #[error("{0}")]
    Levels(String),
    /// Bad map options.
    #[error("{0}")]
    Options(String),
    /// No display unit has a value, so the levels have no range.
    #[error("no display unit of the map has a value (all outside the data); give --range")]
    NoValues,
}
