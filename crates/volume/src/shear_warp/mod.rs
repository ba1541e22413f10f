//! `--method shear-warp`: the report's plane-stack model for any view direction by the
//! shear-warp factorisation (Lacroute & Levoy, SIGGRAPH 1994). The report points the way
//! (§5.2, Fig. 5.2.4: "cubes along e are approximated into planes perpendicular to e"); here the
//! planes are the lattice's own slices across the principal viewing axis, sheared so that every
//! ray crosses them perpendicularly, composited front to back with the report's loop, and the
//! 2-D intermediate image is warped to the display once.
//!
//! | step | module |
//! |---|---|
//! | principal axis, per-slice shear, intermediate image, warp map | [`geometry`] |
//! | slices as plane counts with a border, read or gathered a batch at a time | [`slices`] |
//! | bilinear resampling, R(N·ℓ), the report's loop, hits, the brick fold | [`composite`] |
//! | warp to display unit centres, obstacle shading (the seam for smooth normals) | [`warp`] |
//! | a slab's part on the wire (MPI ranks) | [`wire`] |
//!
//! ## What it computes
//! Intermediate pixel (p, q) is a ray parallel to the view direction. In slice s it takes the
//! bilinear interpolation N of the plane counts of the four cubes around its mid-slice point and
//! reflects R(N·ℓ), ℓ = 1/(|dₐ|·h) the path through one slice in cube edges (at ℓ = 1 the
//! report's R(N)); the column loop, A3, the separate light and the obstacles are those of
//! `--method exact` ([`composite`]). The display unit (row, col) then takes the intermediate
//! image where its own ray crosses the slices' reference plane (Catmull–Rom for the particles,
//! bilinear or nearest for the obstacle: [`warp`]).
//!
//! ## Accuracy against `--method exact`
//! Both methods sample the same model; they differ by the resampling (bilinear plane counts per
//! slice against the exact path through each cube, and the warp). On smooth data at yaw and
//! pitch up to 45° at least 99 % of the display units are within 2 grey levels of `exact`
//! (`tests/shear_warp.rs`: an analytic field, all of the picture, fractional plane counts; the
//! synthetic plume smoothed by two 3×3×3 box means, its particles, ≥ 98.5 % nearly along its
//! jets at yaw 10°). Voxel-scale features agree less, because `exact`'s own picture aliases
//! them: the raw plume's particles ≥ 98 %, ≥ 90 % nearly along its one-voxel jets. Obstacle
//! silhouettes may move by one display unit. [`bound_holds`] says when a view is inside the
//! tested range; `--method auto` uses it.
//!
//! ## Memory and reading
//! - Principal axis k, light at the eye, from a [`PlaneSource`] ([`render_shear_warp_source`]):
//!   the planes are read front to back once, [`slices::BATCH_SLICES`] at a time (a raw file in
//!   parallel with positioned reads), so the peak is a batch of slices (16 planes of f32 read,
//!   16 of plane counts and masks) plus the intermediate images of the brick fold (a live run
//!   and at most ⌊log₂ runs⌋ + 1 folded ones, 20–28 bytes per intermediate pixel). Smooth
//!   normals add one bit per voxel, the solid cubes recorded as the batches are converted.
//! - Principal axis i or j, or a separate light: the whole volume is read into memory first
//!   (a j-slice is a row of every plane; an i-slice a column of every plane, gathered per batch
//!   by a blocked transpose); with a light also the light field, one f32 per cube
//!   ([`crate::lighting::LightField`]: faster than a second sheared sweep, and its shadows of
//!   obstacles in the smoke are the `exact` method's).
//!
//! ## Threads and ranks
//! Each batch is filled by all cores (rows of slices) and composited by all cores (bands of
//! intermediate rows through the whole batch). The brick rule along the principal axis
//! ([`composite`]) makes the result independent of threads, and lets brick ranges be rendered
//! apart ([`render_run_range`]) and composed ([`compose_parts`]) to the same bits.

pub mod composite;
pub mod fast_exp32;
pub mod geometry;
pub mod slices;
pub mod warp;
pub mod wire;

use crate::bricks::{FoldNode, FoldTree};
use crate::error::VolumeError;
use crate::lighting::LightField;
use crate::model::ReportReadings;
use crate::normals::{Normals, SolidMask, SolidRecorder};
use crate::render::Rendering;
use crate::rotated::{MarchStats, Method, RotatedOptions};
use crate::view::ViewGrid;
use composite::{
    BandPool, FrontDone, ImageFold, Lighting, LiveHits, RayImage, SampleOptics, composite_batch,
};
use formats::source::{Dims, PlaneSource, Volume};
use geometry::ShearGeometry;
use glam::DVec3;
use slices::{BATCH_SLICES, LatticeSlices, PlaneRule, PlaneSlices, SliceFeed, SliceRows};
use std::ops::Range;
use warp::SurfaceLight;

/// What a shear-warp render did (the CLI's summary line, benchmarks, memory checks).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct ShearWarpStats {
    /// Principal axis (0 = i, 1 = j, 2 = k).
    pub axis: usize,
    /// Intermediate image, pixels along b and c.
    pub image: [usize; 2],
    /// Display units.
    pub rays: u64,
    /// Samples composited (intermediate pixel × slice pairs in occupied rows).
    pub samples: u64,
    /// True when the planes were streamed (not the whole volume in memory).
    pub streamed: bool,
    /// Largest bytes held by the method's own state at once: the slice batch and the
    /// intermediate images (not the volume or light field when those are in memory).
    pub state_bytes: usize,
}

impl ShearWarpStats {
    /// The rays and samples, as the rotated methods report them.
    pub fn march(&self) -> MarchStats {
        MarchStats {
            rays: self.rays,
            samples: self.samples,
        }
    }
}

/// True when `--method shear-warp` is within its stated accuracy for this view (module docs):
/// when the intermediate image, one pixel per cube across the slices, is at least as fine as the
/// display (the voxel edges across the principal axis at most the distance between rays,
/// `ray_spacing`·h; in index space `ray_spacing` ≥ 1). The direction itself never breaks the
/// bound: in the lattice every ray is within 54.7° of its principal axis (|σ| ≤ 1), and the
/// tested yaw and pitch up to 45° reach that worst case (the cube diagonal, yaw 45°,
/// pitch 35.3°), the other directions being the same up to the lattice's symmetries. How smooth
/// the data are is up to them (docs/volume.md: voxel-scale features agree less).
pub fn bound_holds(dims: Dims, options: &RotatedOptions) -> Result<bool, VolumeError> {
    let grid = ViewGrid::new(dims, &options.view)?;
    let g = ShearGeometry::new(&grid);
    let coarsest = g
        .across
        .map(|m| grid.spacing[m])
        .into_iter()
        .fold(0.0, f64::max);
    // A relative slack for the rounding of h = (sx·sy·sz)^⅓.
    Ok(coarsest <= grid.step * (1.0 + 1e-12))
}

/// The method `--method auto` runs for a view of a `dims` lattice: shear-warp when
/// [`bound_holds`] (its accuracy against `exact` is the tested one), else `exact`.
pub fn auto_method(dims: Dims, options: &RotatedOptions) -> Result<Method, VolumeError> {
    Ok(if bound_holds(dims, options)? {
        Method::ShearWarp
    } else {
        Method::Exact
    })
}

/// Runs (64-slice bricks of the principal axis, view order) of the view of `options` over a
/// `dims` lattice: what [`render_run_range`] and [`render_source_run_range`] split.
pub fn run_count(dims: Dims, options: &RotatedOptions) -> Result<usize, VolumeError> {
    let grid = ViewGrid::new(dims, &options.view)?;
    Ok(ShearGeometry::new(&grid).runs())
}

/// The lattice slices across the principal axis (ascending) that the runs `runs` of the view
/// of `options` over a `dims` lattice cover: with principal axis k, the planes a slab reads.
pub fn run_range_slices(
    dims: Dims,
    options: &RotatedOptions,
    runs: Range<usize>,
) -> Result<Range<usize>, VolumeError> {
    let grid = ViewGrid::new(dims, &options.view)?;
    let g = ShearGeometry::new(&grid);
    let runs = runs.start.min(g.runs())..runs.end.min(g.runs());
    if runs.is_empty() {
        return Ok(0..0);
    }
    let (a, b) = (g.run_slices(runs.start), g.run_slices(runs.end - 1));
    Ok(a.start.min(b.start)..a.end.max(b.end))
}

/// True when [`render_shear_warp_source`] streams the planes of a `dims` source for `options`
/// (principal axis k, light at the eye) instead of reading the whole volume.
pub fn streams(dims: Dims, options: &RotatedOptions) -> Result<bool, VolumeError> {
    let grid = ViewGrid::new(dims, &options.view)?;
    Ok(ShearGeometry::new(&grid).axis == 2 && options.light.is_none())
}

/// Everything a shear-warp render of one view shares.
struct Plan {
    grid: ViewGrid,
    geometry: ShearGeometry,
    rule: PlaneRule,
    sample: SampleOptics,
    surface: SurfaceLight,
    /// Unit direction toward a separate light.
    light_toward: Option<DVec3>,
    readings: ReportReadings,
    parallel: bool,
}

impl Plan {
    fn new(dims: Dims, options: &RotatedOptions) -> Result<Self, VolumeError> {
        options.readings.validate()?;
        if let Some(light) = &options.light {
            light.phase.validate()?;
            let len = light.toward.length();
            if !(len.is_finite() && len > 0.0) {
                return Err(VolumeError::InvalidView(format!(
                    "light direction {:?} must be a finite non-zero vector",
                    light.toward
                )));
            }
        }
        let grid = ViewGrid::new(dims, &options.view)?;
        let geometry = ShearGeometry::new(&grid);
        let readings = options.readings;
        let light_toward = options.light.map(|l| l.toward.normalize());
        let lighting = match (options.light, light_toward) {
            (Some(l), Some(toward)) => Lighting::Separate {
                phase: l.phase.relative(-toward.dot(grid.toward_eye())) as f32,
            },
            _ if readings.return_attenuation => Lighting::EyeDimmed,
            _ => Lighting::Eye,
        };
        Ok(Self {
            grid,
            geometry,
            rule: PlaneRule::new(&readings),
            sample: SampleOptics::new(&readings, geometry.path, lighting),
            surface: SurfaceLight::of(&readings, options.light.is_some()),
            light_toward,
            readings,
            parallel: options.parallel,
        })
    }

    /// Composite runs `runs` (view order) from `feed` (and T_in from `light`), handing each
    /// finished run's segment image to `done`, recording the solid cubes read in `solids` if
    /// given; returns (samples, largest state bytes besides
    /// what `done` keeps).
    fn sweep(
        &self,
        runs: Range<usize>,
        feed: &mut dyn SliceFeed,
        mut light: Option<&mut dyn SliceFeed>,
        sink: &mut dyn RunSink,
        solids: Option<&SolidRecorder>,
    ) -> Result<(u64, usize), VolumeError> {
        let g = &self.geometry;
        let pool = BandPool::new(g.slice_extent, light.is_some());
        let mut live = LiveHits::new(g.image_len());
        // The pixels the runs folded so far decide, when the sink folds them front to back
        // (the whole view in one sweep): later runs skip them (composite::FrontDone).
        let whole = runs.start == 0 && sink.folds_in_front() && sink.newest().is_none();
        let mut front = whole.then(|| FrontDone::new(g.image[0], g.image[1]));
        let mut samples = 0;
        let mut peak = 0;
        for run in runs {
            let mut image = match sink.spare() {
                Some(mut image) => {
                    image.reset();
                    image
                }
                None => RayImage::identity(g.image[0], g.image[1]),
            };
            let lattice = g.run_slices(run);
            let batches = lattice.start / BATCH_SLICES..lattice.end.div_ceil(BATCH_SLICES);
            let order: Vec<usize> = g.view_order(batches).collect();
            for b in order {
                let slices = (b * BATCH_SLICES).max(lattice.start)
                    ..((b + 1) * BATCH_SLICES).min(lattice.end);
                let mut composite = |densities: &dyn SliceRows,
                                     field: Option<&dyn SliceRows>|
                 -> Result<(), VolumeError> {
                    samples += composite_batch(
                        &mut image,
                        &mut live,
                        g,
                        slices.clone(),
                        densities,
                        field,
                        self.rule,
                        self.sample,
                        &pool,
                        self.parallel,
                        solids,
                        front.as_ref().map(FrontDone::live),
                    )?;
                    Ok(())
                };
                feed.with_rows(
                    slices.clone(),
                    self.parallel,
                    &mut |densities| match light.as_mut() {
                        Some(l) => l.with_rows(slices.clone(), self.parallel, &mut |field| {
                            composite(densities, Some(field))
                        }),
                        None => composite(densities, None),
                    },
                )?;
            }
            let held = image.bytes()
                + live.bytes()
                + pool.bytes()
                + sink.bytes()
                + front.as_ref().map_or(0, FrontDone::bytes);
            peak = peak.max(held);
            sink.push(run, image.close(&live));
            if let (Some(front), Some(newest)) = (front.as_mut(), sink.newest()) {
                front.add(newest);
            }
        }
        Ok((samples, peak))
    }

    /// The picture from the folded intermediate image (`solid`: smooth normals from the
    /// lattice's solid voxels, else the report's facets).
    fn finish(&self, image: &RayImage, solid: Option<&SolidMask>) -> Rendering {
        let rays = warp::warp(
            image,
            &self.geometry,
            &self.grid,
            self.surface,
            self.parallel,
        );
        warp::shade(&rays, &self.grid, self.readings, self.light_toward, solid)
    }

    fn stats(&self, samples: u64, streamed: bool, state_bytes: usize) -> ShearWarpStats {
        ShearWarpStats {
            axis: self.geometry.axis,
            image: self.geometry.image,
            rays: (self.grid.rows * self.grid.cols) as u64,
            samples,
            streamed,
            state_bytes,
        }
    }
}

/// Render `volume` (in memory) from the view of `options` by shear-warp (module docs).
pub fn render_shear_warp(
    volume: &Volume,
    options: &RotatedOptions,
) -> Result<(Rendering, ShearWarpStats), VolumeError> {
    let plan = Plan::new(volume.dims(), options)?;
    render_in_memory(&plan, volume, options)
}

fn render_in_memory(
    plan: &Plan,
    volume: &Volume,
    options: &RotatedOptions,
) -> Result<(Rendering, ShearWarpStats), VolumeError> {
    let dims = volume.dims();
    let axis = plan.geometry.axis;
    let field = light_field(volume, plan, options)?;
    let mut feed = LatticeSlices::new(volume.data(), dims, axis);
    let mut light = field
        .as_ref()
        .map(|f| LatticeSlices::new(&f.incoming, dims, axis));
    let (image, samples, peak) = plan.fold_all(
        &mut feed,
        light.as_mut().map(|l| l as &mut dyn SliceFeed),
        None,
    )?;
    let solid = (options.normals == Normals::Smooth).then(|| SolidMask::from_volume(volume));
    Ok((
        plan.finish(&image, solid.as_ref()),
        plan.stats(samples, false, peak),
    ))
}

/// The light field of a separate light, if `options` has one.
fn light_field(
    volume: &Volume,
    plan: &Plan,
    options: &RotatedOptions,
) -> Result<Option<LightField>, VolumeError> {
    match plan.light_toward {
        None => Ok(None),
        Some(toward) => {
            let mut field = LightField::compute(
                volume,
                plan.grid.spacing,
                plan.grid.cube_edge,
                toward,
                &options.readings,
                options.parallel,
            )?;
            if options.normals == Normals::Smooth {
                field.relight_solid_surfaces(volume, plan.grid.spacing, toward);
            }
            Ok(Some(field))
        }
    }
}

impl Plan {
    /// Every run, folded by the brick rule: the finished intermediate image, the samples and
    /// the peak state bytes (the solid cubes read recorded in `solids` if given).
    fn fold_all(
        &self,
        feed: &mut dyn SliceFeed,
        light: Option<&mut dyn SliceFeed>,
        solids: Option<&SolidRecorder>,
    ) -> Result<(RayImage, u64, usize), VolumeError> {
        let mut fold = ImageFold::new(self.parallel);
        let (samples, peak) =
            self.sweep(0..self.geometry.runs(), feed, light, &mut fold, solids)?;
        let [w, h] = self.geometry.image;
        let image = fold.finish().unwrap_or_else(|| RayImage::identity(w, h));
        Ok((image, samples, peak))
    }
}

/// Render the volume of `source` by shear-warp, streaming its planes front to back when the
/// view's principal axis is k and the light is at the eye (else it is read into memory
/// first). Smooth normals take the solid voxels recorded as the planes go by (one bit per
/// voxel, [`SolidRecorder`]).
pub fn render_shear_warp_source(
    source: &mut dyn PlaneSource,
    options: &RotatedOptions,
) -> Result<(Rendering, ShearWarpStats), VolumeError> {
    let dims = source.dims();
    let plan = Plan::new(dims, options)?;
    if plan.geometry.axis == 2 && options.light.is_none() {
        let recorder = (options.normals == Normals::Smooth).then(|| SolidRecorder::new(dims));
        let mut feed = PlaneSlices::new(source, plan.geometry.ascending);
        let (image, samples, peak) = plan.fold_all(&mut feed, None, recorder.as_ref())?;
        let solid = recorder.map(SolidRecorder::finish);
        let mask_bytes = solid.as_ref().map_or(0, SolidMask::bytes);
        let stats = plan.stats(samples, true, peak + mask_bytes);
        Ok((plan.finish(&image, solid.as_ref()), stats))
    } else {
        let volume = Volume::read_from(source)?;
        render_in_memory(&plan, &volume, options)
    }
}

/// Where [`Plan::sweep`] hands each finished run's segment image.
trait RunSink {
    /// Run `run`'s image (runs arrive front to back).
    fn push(&mut self, run: usize, image: RayImage);
    /// An image no longer needed, for the next run.
    fn spare(&mut self) -> Option<RayImage>;
    /// Bytes held.
    fn bytes(&self) -> usize;
    /// True when the sink folds every run of the view front to back from the first, so that
    /// its newest entry is in front of every run to come ([`ImageFold`]).
    fn folds_in_front(&self) -> bool {
        false
    }
    /// The fold's newest entry ([`ImageFold::newest`]), when [`Self::folds_in_front`].
    fn newest(&self) -> Option<&RayImage> {
        None
    }
}

impl RunSink for ImageFold {
    fn push(&mut self, _run: usize, image: RayImage) {
        ImageFold::push(self, image);
    }
    fn spare(&mut self) -> Option<RayImage> {
        ImageFold::spare(self)
    }
    fn bytes(&self) -> usize {
        ImageFold::bytes(self)
    }
    fn folds_in_front(&self) -> bool {
        true
    }
    fn newest(&self) -> Option<&RayImage> {
        ImageFold::newest(self)
    }
}

/// The fold-tree nodes of a run range, each folded from its runs as they arrive.
struct NodeFolds {
    nodes: std::vec::IntoIter<FoldNode>,
    current_node: Option<FoldNode>,
    current: ImageFold,
    done: Vec<(FoldNode, RayImage)>,
    parallel: bool,
}

impl RunSink for NodeFolds {
    fn push(&mut self, run: usize, image: RayImage) {
        self.current.push(image);
        if let Some(node) = self.current_node
            && run + 1 == node.range().end
        {
            let finished = std::mem::replace(&mut self.current, ImageFold::new(self.parallel));
            if let Some(image) = finished.finish() {
                self.done.push((node, image));
            }
            self.current_node = self.nodes.next();
        }
    }
    fn spare(&mut self) -> Option<RayImage> {
        self.current.spare()
    }
    fn bytes(&self) -> usize {
        self.current.bytes() + self.done.iter().map(|(_, i)| i.bytes()).sum::<usize>()
    }
}

/// One worker's share of a view split along the principal axis (an MPI rank's slab): the
/// images of the fold-tree nodes ([`FoldTree::nodes_within`]) of its run range.
#[derive(Debug, Clone, PartialEq)]
pub struct ShearWarpPart {
    /// Runs (64-slice bricks of the principal axis) of the whole view.
    pub runs: usize,
    /// The nodes this part computed and their segment images.
    pub nodes: Vec<(FoldNode, RayImage)>,
    /// Samples composited.
    pub samples: u64,
}

/// Render the runs `runs` (view order, 0 = nearest the eye) of the view of `options` over the
/// lattice `volume` (light at the eye or a separate light with `light_field`): one
/// [`ShearWarpPart`]. [`compose_parts`] of parts covering every run equals the whole render.
pub fn render_run_range(
    volume: &Volume,
    options: &RotatedOptions,
    runs: Range<usize>,
) -> Result<ShearWarpPart, VolumeError> {
    let dims = volume.dims();
    let plan = Plan::new(dims, options)?;
    let field = light_field(volume, &plan, options)?;
    let axis = plan.geometry.axis;
    let mut feed = LatticeSlices::new(volume.data(), dims, axis);
    let mut light = field
        .as_ref()
        .map(|f| LatticeSlices::new(&f.incoming, dims, axis));
    plan.part(
        runs,
        &mut feed,
        light.as_mut().map(|l| l as &mut dyn SliceFeed),
    )
}

/// [`render_run_range`] of the volume of `source`: with principal axis k and the light at the
/// eye only the planes of the runs' slices are read (an MPI rank's slab), else the whole volume
/// is read first (as [`render_shear_warp_source`] does).
pub fn render_source_run_range(
    source: &mut dyn PlaneSource,
    options: &RotatedOptions,
    runs: Range<usize>,
) -> Result<ShearWarpPart, VolumeError> {
    let plan = Plan::new(source.dims(), options)?;
    if plan.geometry.axis == 2 && options.light.is_none() {
        let mut feed = PlaneSlices::new(source, plan.geometry.ascending);
        plan.part(runs, &mut feed, None)
    } else {
        let volume = Volume::read_from(source)?;
        render_run_range(&volume, options, runs)
    }
}

impl Plan {
    /// The fold-tree nodes within `runs` composited from `feed` (and `light`).
    fn part(
        &self,
        runs: Range<usize>,
        feed: &mut dyn SliceFeed,
        light: Option<&mut dyn SliceFeed>,
    ) -> Result<ShearWarpPart, VolumeError> {
        let tree = FoldTree::new(self.geometry.runs());
        let nodes = tree.nodes_within(runs);
        let covered =
            nodes.first().map_or(0, |n| n.range().start)..nodes.last().map_or(0, |n| n.range().end);
        let mut nodes = nodes.into_iter();
        let mut collect = NodeFolds {
            current_node: nodes.next(),
            nodes,
            current: ImageFold::new(self.parallel),
            done: Vec::new(),
            parallel: self.parallel,
        };
        let (samples, _) = self.sweep(covered, feed, light, &mut collect, None)?;
        Ok(ShearWarpPart {
            runs: self.geometry.runs(),
            nodes: collect.done,
            samples,
        })
    }
}

/// The picture of the view of `options` over a `dims` lattice from parts covering every run
/// (any order): the fold tree evaluated from their nodes, warped and shaded. Fails when parts
/// disagree on the number of runs or leave a run out.
pub fn compose_parts(
    parts: Vec<ShearWarpPart>,
    dims: Dims,
    options: &RotatedOptions,
) -> Result<(Rendering, ShearWarpStats), VolumeError> {
    let plan = Plan::new(dims, options)?;
    let runs = plan.geometry.runs();
    if let Some(p) = parts.iter().find(|p| p.runs != runs) {
        return Err(VolumeError::InvalidView(format!(
            "a shear-warp part of {} runs for a view of {runs}",
            p.runs
        )));
    }
    let samples = parts.iter().map(|p| p.samples).sum();
    let image = fold_parts(parts, runs, plan.parallel)?
        .unwrap_or_else(|| RayImage::identity(plan.geometry.image[0], plan.geometry.image[1]));
    Ok((plan.finish(&image, None), plan.stats(samples, false, 0)))
}

/// The intermediate image (`[width, height]` pixels) of the view of `options` over a `dims`
/// lattice.
pub fn image_size(dims: Dims, options: &RotatedOptions) -> Result<[usize; 2], VolumeError> {
    let grid = ViewGrid::new(dims, &options.view)?;
    Ok(ShearGeometry::new(&grid).image)
}

/// The fold tree of `runs` runs evaluated from the nodes of `parts` (any order; their images
/// may be windows of the same rows, an MPI strip): None for a view of no runs, an error when a
/// run is left out.
pub fn fold_parts(
    parts: Vec<ShearWarpPart>,
    runs: usize,
    parallel: bool,
) -> Result<Option<RayImage>, VolumeError> {
    if runs == 0 {
        return Ok(None);
    }
    let mut known: std::collections::HashMap<FoldNode, RayImage> =
        parts.into_iter().flat_map(|p| p.nodes).collect();
    composite::evaluate_tree(&FoldTree::new(runs), |n| known.remove(&n), parallel)
        .map(Some)
        .ok_or_else(|| VolumeError::InvalidView("the shear-warp parts leave a run out".into()))
}

/// The picture of the view of `options` over a `dims` lattice from its finished intermediate
/// image (the fold of every run): warped and shaded, with the statistics of `samples`.
pub fn picture_from_image(
    image: &RayImage,
    dims: Dims,
    options: &RotatedOptions,
    samples: u64,
) -> Result<(Rendering, ShearWarpStats), VolumeError> {
    picture_from_image_with_solid(image, dims, options, samples, None)
}

/// [`picture_from_image`] with the lattice's solid voxels for `--normals smooth` (`Some`:
/// smooth normals, [`crate::normals`]; `None`: the report's facets).
pub fn picture_from_image_with_solid(
    image: &RayImage,
    dims: Dims,
    options: &RotatedOptions,
    samples: u64,
    solid: Option<&SolidMask>,
) -> Result<(Rendering, ShearWarpStats), VolumeError> {
    let plan = Plan::new(dims, options)?;
    if image.width != plan.geometry.image[0] || image.reflected.len() != plan.geometry.image_len() {
        return Err(VolumeError::InvalidView(format!(
            "an intermediate image of {} pixels for a view of {:?}",
            image.reflected.len(),
            plan.geometry.image
        )));
    }
    Ok((plan.finish(image, solid), plan.stats(samples, false, 0)))
}
