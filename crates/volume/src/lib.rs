//! # volume — particle densities and solid obstacles (report Ch. 3–5)
//!
//! Luan & Martin (1985) render a wind-tunnel volume of particle densities D(i, j, k) by
//! approximating each unit cube by N = ⌊D/a⌋ translucent planes (Eq. 3.1) reflecting, to first
//! order, Iᵣ = I·α·Σ(1−α)^{2p} (Eq. 3.2) and transmitting Iₜ = I − Iᵣ (Eq. 3.3), front to back
//! along z with the light at the eye (Ch. 3.2). Solid obstacles (D = ∞) stop a column at its
//! visible surface S, which is smoothed (T), cut into facets and shaded with the Gaussian term of
//! Torrance–Sparrow (Ch. 4).
//!
//! | module | idea |
//! |---|---|
//! | [`model`] | [`ReportReadings`]: the report's parameters and every ambiguity resolved in one place |
//! | [`bricks`] | the fixed 64-cube depth bricks and the binary-counter fold tree of their runs |
//! | [`particles`] | Eq. 3.1–3.3, the closed form R(N), the exact column monoid [`ColumnSegment`] |
//! | [`obstacle`] | S → T → facets → β → Torrance–Sparrow, streamed with five rows ([`ObstacleShader`]) |
//! | [`render`] | the streamed front-to-back renderer: driver (`render`), display frame (`render::frame`), column kernel (`render::kernel`) |
//! | [`view`] | Ch. 5.2 viewing geometry: yaw/pitch/roll or a view direction, spacing, the picture grid |
//! | [`dda`] | the 3-D DDA: cubes a ray crosses and the length inside each |
//! | [`fast_exp`] | branch-free e^x − 1 and e^x for x ≤ 0 (the plane rule of rotated views) |
//! | [`rotated`] | Ch. 5.2 rotated views, methods `exact` (DDA, fractional plane rule) and `nearest` |
//! | [`lighting`] | Ch. 5.2 case 2: the light reaching every cube from a separate source, shadows |
//! | [`sequence`] | Ch. 5.3 time sequences: frames from a directory, glob or numbered pattern, natural order |
//! | [`phase`] | isotropic and Henyey–Greenstein phase functions for single scattering |
//! | [`source`] | [`Dims`], [`PlaneSource`], in-memory [`Volume`], mask/threshold obstacles, Ch. 5.1 packing |
//! | [`open`](mod@open) | [`open::open`](fn@open::open): format detection, density and mask arrays, sentinel, threshold, packing → one [`open::BoxedSource`] |
//! | [`raw`] | the report's raw file (i fastest), f32/u8/u16, either byte order, streamed |
//! | [`vtk_legacy`] | VTK legacy STRUCTURED_POINTS / RECTILINEAR_GRID / STRUCTURED_GRID (rectilinear) |
//! | [`plot3d`] | PLOT3D grid / solution / function files: every layout, detection, Q variables |
//! | [`resample`] | curvilinear block → regular lattice by Newton inversion of trilinear cells |
//! | [`vti`] | VTK XML ImageData (.vti): XML scan (`vti::xml`), binary blocks (`vti::blocks`), inline or appended, raw or base64, zlib |
//! | [`vti_writer`] | write one lattice array as `.vti`, legacy `.vtk` or raw + NRRD `.nhdr` |
//! | [`samples`] | the one decoder of VTK numeric samples (both byte orders) shared by `vti` and `vtk_legacy` |
//! | [`synthetic`] | a smoke plume past an obstacle in potential flow, for the demo |
//! | [`display`] | grey levels, the 4115 [`scene::Scene`], 8/16-bit PNG |
//!
//! ## In one call
//! ```
//! use volume::{synthetic, render, display};
//! let vol = synthetic::plume(&synthetic::PlumeParams { size: 32, ..Default::default() });
//! let view = render::render_volume(&vol, &render::RenderOptions::default()).unwrap();
//! let img = display::DisplayImage::from_rendering(&view);
//! let scene = display::to_scene(&img, 3, display::Placement::Centred).unwrap();
//! assert_eq!(scene.items.len(), 1);
//! ```

pub mod aligned;
pub mod bricks;
pub mod dda;
pub mod display;
pub mod error;
pub mod fast_exp;
pub mod lighting;
pub mod model;
pub mod obstacle;
pub mod open;
pub mod pages;
pub mod particles;
pub mod phase;
pub mod plot3d;
pub mod raw;
pub mod render;
pub mod resample;
pub mod rotated;
pub mod samples;
pub mod sequence;
pub mod source;
pub mod synthetic;
pub mod view;
pub mod vti;
pub mod vti_writer;
pub mod vtk_legacy;

pub use error::VolumeError;
pub use model::ReportReadings;
pub use obstacle::ObstacleShader;
pub use open::{BoxedSource, Format, OpenOptions, open};
pub use particles::ColumnSegment;
pub use render::{RenderOptions, Rendering, render_source, render_volume};
pub use source::{Dims, PlaneSource, Volume};
