//! # volume — the particle-volume renderer (report Ch. 3–5)
//!
//! Luan & Martin (1985) render a wind-tunnel volume of particle densities D(i, j, k) by
//! approximating each unit cube by N = ⌊D/a⌋ translucent planes (Eq. 3.1) reflecting, to first
//! order, Iᵣ = I·α·Σ(1−α)^{2p} (Eq. 3.2) and transmitting Iₜ = I − Iᵣ (Eq. 3.3), front to back
//! along z with the light at the eye (Ch. 3.2). Solid obstacles (D = ∞) stop a column at its
//! visible surface S, which is smoothed (T), cut into facets and shaded with the Gaussian term of
//! Torrance–Sparrow (Ch. 4).
//!
//! The volumes come from the `formats` crate (readers, resampling, sequences, the synthetic
//! plume, one `open`) as [`PlaneSource`]s; this crate renders them and never reads a file format
//! itself. [`Dims`], [`PlaneSource`] and [`Volume`] are re-exported from there.
//!
//! | module | idea |
//! |---|---|
//! | [`model`] | [`ReportReadings`]: the report's parameters and every ambiguity resolved in one place |
//! | [`bricks`] | the fixed 64-cube depth bricks and the binary-counter fold tree of their runs |
//! | [`particles`] | Eq. 3.1–3.3, the closed form R(N), the exact column monoid [`ColumnSegment`], the path optics R(N·ℓ) of rotated views |
//! | [`obstacle`] | S → T → facets → β → Torrance–Sparrow, streamed with five rows ([`ObstacleShader`]) |
//! | [`normals`] | issue 24's smooth obstacle normals: the gradient of the B-spline-smoothed solid occupancy at each hit (`--normals smooth`) |
//! | [`render`] | the streamed front-to-back renderer: driver (`render`), display frame (`render::frame`), column kernel (`render::kernel`) |
//! | [`view`] | Ch. 5.2 viewing geometry: yaw/pitch/roll or a view direction, spacing, the picture grid |
//! | [`view_choice`] | a rotated / lit view as asked for (the CLI's Ch. 5.2 flags, the Python keywords), checked into the job's view |
//! | [`dda`] | the 3-D DDA: cubes a ray crosses and the length inside each |
//! | [`fast_exp`] | branch-free e^x − 1 and e^x for x ≤ 0 (the plane rule of rotated views) |
//! | [`rotated`] | Ch. 5.2 rotated views, methods `exact` (DDA, fractional plane rule) and `nearest` |
//! | [`shear_warp`] | Ch. 5.2 rotated views by shear-warp: sheared slices composited, the image warped |
//! | [`lighting`] | Ch. 5.2 case 2: the light reaching every cube from a separate source, shadows |
//! | [`phase`] | isotropic and Henyey–Greenstein phase functions for single scattering |
//! | [`transfer`] | issue 24's transfer window D′ = clamp((D − LO)/(HI − LO), 0, 1), streamed, and `--window auto` |
//! | [`tint`] | issue 24's `--color-by`: the smoke tinted by a second scalar, α_c = α·p_c(C) per channel, as one grey render per channel |
//! | [`quantise`] | the 4115 colour map of a tinted picture: median cut, the colour bar's steps, the ink |
//! | [`exposure`] | `--exposure auto` (bisection on the density scale) and the grey-level warnings |
//! | [`picture`] | issue 24's picture options (window, exposure, upsampling, palette, annotations) and the transfer they make of a source |
//! | [`method`] | which renderer draws a rotated view: `--method auto` (shear-warp when its bound holds, else exact) and the method's name |
//! | [`job`] | [`job::PictureJob`]: one picture composed from any plane source — upsample, check, transfer, render, page or PNG — for the CLI and the Python package |
//! | [`annotate`] | issue 24's palettes, colour bar and title around the picture, as one 4115 scene |
//! | [`axes`] | issue 24's `--axes`: the lattice's box over the picture in its view, hidden edges dashed, world-coordinate ticks |
//! | [`display`] | grey levels, the 4115 [`scene::Scene`], 8/16-bit PNG |
//! | [`distributed`] | the picture rendered by the ranks of a job over a [`distributed::Communicator`] (z-slabs, strip exchange, frames round robin), bit for bit the single process's; in-process ranks for tests |
//! | [`error`] | [`VolumeError`]: a file's error from `formats`, or a bad parameter or picture size |
//!
//! ## In one call
//! ```
//! use formats::synthetic;
//! use volume::{render, display};
//! let vol = synthetic::plume(&synthetic::PlumeParams { size: 32, ..Default::default() });
//! let view = render::render_volume(&vol, &render::RenderOptions::default()).unwrap();
//! let img = display::DisplayImage::from_rendering(&view);
//! let scene = display::to_scene(&img, 3, display::Placement::Centred).unwrap();
//! assert_eq!(scene.items.len(), 1);
//! ```

pub mod annotate;
pub mod axes;
pub mod bricks;
pub mod dda;
pub mod display;
pub mod distributed;
pub mod error;
pub mod exposure;
pub mod fast_exp;
pub mod job;
pub mod lighting;
pub mod method;
pub mod model;
pub mod normals;
pub mod obstacle;
pub mod particles;
pub mod phase;
pub mod picture;
pub mod quantise;
pub mod render;
pub mod rotated;
pub mod shear_warp;
pub mod tint;
pub mod transfer;
pub mod view;
pub mod view_choice;

pub use error::VolumeError;
pub use formats::{Dims, PlaneSource, Volume};
pub use model::ReportReadings;
pub use obstacle::ObstacleShader;
pub use particles::ColumnSegment;
pub use render::{RenderOptions, Rendering, render_source, render_volume};
