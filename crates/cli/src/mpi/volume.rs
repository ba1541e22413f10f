//! `volume --mpi`: the driver of a distributed render (`volume::distributed`, docs/mpi.md).
//! Every rank checks the flags and opens its source; the ranks agree that all succeeded; each
//! renders its z-slab and the ranks compose (axis-aligned views: `render_axis`; rotated views by
//! `exact` with the light at the eye: `render_rotated`; by `shear-warp`: `render_shear_warp`,
//! slabs of the view's principal axis; `--method auto` resolved per volume as in the single
//! process); rank 0 writes the picture, byte for
//! byte what the single-process `volume` writes, and prints the decomposition's line.

use std::time::Instant;

use anyhow::bail;
use formats::open::BoxedSource;
use volume::Dims;
use volume::bricks::{BRICK_EDGE, bricks_along};
use volume::display::DisplayImage;
use volume::distributed::{self, GatherReport};
use volume::job::render_summary;
use volume::render::{Axis, RenderOptions};
use volume::rotated::{Method, RotatedOptions};
use volume::shear_warp::ShearWarpStats;

use super::comm::Ranks;
use crate::job::volume::VolumeJob;
use crate::output::Destination;

/// What every rank has before the render: the output, the job, its opened source and, for a
/// rotated view, its options.
struct Prepared {
    ext: String,
    destination: Destination,
    job: VolumeJob,
    source: BoxedSource,
    rotated: Option<RotatedOptions>,
}

/// Run `tunnelvis volume --mpi` of the checked output and job: what `--mpi` does not distribute
/// is refused before MPI starts; then every rank opens its source and checks the picture, and
/// the ranks agree that all succeeded before they render.
pub fn run(prepared: anyhow::Result<(String, Destination, VolumeJob)>) -> anyhow::Result<()> {
    // MPI starts before any refusal, so that every rank says why it stops (`Ranks::agree`)
    let ranks = Ranks::init()?;
    let prepared = prepared.and_then(|(ext, destination, job)| {
        if let Some(view) = &job.picture_job.rotated {
            let options = &view.options;
            if let Some(refusal) =
                distributed::rotated::refusal(options.method, options.light.is_some())
            {
                bail!(refusal);
            }
        }
        let source = job.open_parts()?.0;
        job.check_picture(source.dims(), &ext)?;
        let rotated = job
            .resolved_rotated_options(source.dims())?
            .map(|(options, _)| options);
        if let Some(options) = &rotated {
            volume::view::ViewGrid::new(source.dims(), &options.view)?;
        }
        Ok(Prepared {
            ext,
            destination,
            job,
            source,
            rotated,
        })
    });
    let prepared = ranks.agree(prepared)?;
    match prepared.rotated {
        Some(options) if options.method == Method::ShearWarp => {
            run_shear_warp(&ranks, prepared, options)
        }
        Some(options) => run_rotated(&ranks, prepared, options),
        None => run_axis(&ranks, prepared),
    }
}

/// An axis-aligned view over the ranks.
fn run_axis(ranks: &Ranks, mut p: Prepared) -> anyhow::Result<()> {
    let dims = p.source.dims();
    let options = RenderOptions {
        readings: p.job.picture_job.readings,
        view: p.job.picture_job.view_axis,
        ..Default::default()
    };
    let start = Instant::now();
    let picture = distributed::render_axis(ranks, p.source.as_mut(), &options)
        .unwrap_or_else(|e| ranks.fail(e.into()));
    let Some(picture) = picture else {
        return ranks.agree(Ok(()));
    };
    let written = {
        let seconds = start.elapsed().as_secs_f64();
        let image = DisplayImage::from_rendering(&picture.rendering);
        let rate = format!(
            "{:.1} Mvoxel/s",
            dims.len() as f64 / seconds.max(1e-9) / 1e6
        );
        eprintln!(
            "{}",
            render_summary(dims, &picture.rendering, seconds, &rate)
        );
        eprintln!(
            "{}",
            axis_summary(&options, dims, ranks.size, &picture.report)
        );
        p.job.write_picture(&p.ext, &p.destination, &image)
    };
    ranks.agree(written)
}

/// A rotated view (`exact`, light at the eye) over the ranks.
fn run_rotated(ranks: &Ranks, mut p: Prepared, options: RotatedOptions) -> anyhow::Result<()> {
    let dims = p.source.dims();
    let start = Instant::now();
    let picture = distributed::render_rotated(ranks, p.source.as_mut(), &options)
        .unwrap_or_else(|e| ranks.fail(e.into()));
    let Some(picture) = picture else {
        return ranks.agree(Ok(()));
    };
    let written = {
        let seconds = start.elapsed().as_secs_f64().max(1e-9);
        let rate = format!(
            "{:.1} M samples/s over {} rays",
            picture.samples as f64 / seconds / 1e6,
            picture.rays
        );
        let image = DisplayImage::from_rendering(&picture.rendering);
        eprintln!(
            "{}",
            render_summary(dims, &picture.rendering, seconds, &rate)
        );
        eprintln!("{}", rotated_summary(dims, ranks.size, &picture.report));
        p.job.write_picture(&p.ext, &p.destination, &image)
    };
    ranks.agree(written)
}

/// A shear-warp view (light at the eye) over the ranks.
fn run_shear_warp(ranks: &Ranks, mut p: Prepared, options: RotatedOptions) -> anyhow::Result<()> {
    let dims = p.source.dims();
    let start = Instant::now();
    let picture = distributed::render_shear_warp(ranks, p.source.as_mut(), &options)
        .unwrap_or_else(|e| ranks.fail(e.into()));
    let Some(picture) = picture else {
        return ranks.agree(Ok(()));
    };
    let written = {
        let seconds = start.elapsed().as_secs_f64().max(1e-9);
        let label = p.job.picture_job.rotated.as_ref().map_or_else(
            || "shear-warp".to_string(),
            |v| v.shear_warp.label(options.method),
        );
        let rate = format!(
            "{label}: {:.1} M samples/s over {} rays",
            picture.stats.samples as f64 / seconds / 1e6,
            picture.stats.rays
        );
        let image = DisplayImage::from_rendering(&picture.rendering);
        eprintln!(
            "{}",
            render_summary(dims, &picture.rendering, seconds, &rate)
        );
        eprintln!(
            "{}",
            shear_warp_summary(ranks.size, &picture.stats, &picture.report)
        );
        p.job.write_picture(&p.ext, &p.destination, &image)
    };
    ranks.agree(written)
}

/// The `volume --mpi:` line of a shear-warp view: decomposition, bytes and times of the
/// slowest rank.
fn shear_warp_summary(ranks: usize, stats: &ShearWarpStats, report: &GatherReport) -> String {
    let axis = ["i", "j", "k"][stats.axis.min(2)];
    format!(
        "volume --mpi: {ranks} ranks over the {axis}-bricks of {BRICK_EDGE} slices (≤ {} planes \
         read per rank); shear-warp view: slab images direct-send by {ranks} strips of the \
         {}×{} intermediate image, ≤ {:.2} MiB sent per rank; gather {:.2} MiB to rank 0; \
         slowest rank: composite {:.3} s, exchange + fold {:.3} s; gather {:.3} s",
        report.max(|s| s.planes_read as f64),
        stats.image[0],
        stats.image[1],
        mib(report.max(|s| s.bytes_sent as f64)),
        mib(report.bytes as f64),
        report.max(|s| s.render_seconds),
        report.max(|s| s.exchange_seconds),
        report.seconds
    )
}

fn mib(bytes: f64) -> f64 {
    bytes / (1024.0 * 1024.0)
}

/// The `volume --mpi:` line of an axis-aligned view: decomposition, bytes and times of the
/// slowest rank.
fn axis_summary(
    options: &RenderOptions,
    dims: Dims,
    ranks: usize,
    report: &GatherReport,
) -> String {
    let bricks = bricks_along(dims.nz);
    let how = if options.view.axis == Axis::Z {
        format!(
            "direct-send by {ranks} strips, ≤ {} tree nodes per rank, ≤ {:.2} MiB sent per rank",
            report.max(|s| s.nodes as f64),
            mib(report.max(|s| s.bytes_sent as f64))
        )
    } else {
        "whole columns per k-slab, gathered".to_string()
    };
    format!(
        "volume --mpi: {ranks} ranks over {bricks} z-bricks of {BRICK_EDGE} planes \
         (≤ {} planes read per rank); {how}; gather {:.2} MiB to rank 0; slowest rank: \
         render {:.3} s, exchange + compose {:.3} s; gather {:.3} s",
        report.max(|s| s.planes_read as f64),
        mib(report.bytes as f64),
        report.max(|s| s.render_seconds),
        report.max(|s| s.exchange_seconds),
        report.seconds
    )
}

/// The `volume --mpi:` line of a rotated view: decomposition, bytes and times of the slowest
/// rank.
fn rotated_summary(dims: Dims, ranks: usize, report: &GatherReport) -> String {
    format!(
        "volume --mpi: {ranks} ranks over {} z-bricks of {BRICK_EDGE} planes (≤ {} planes read per \
         rank); rotated exact view: ray runs per slab, direct-send by {ranks} strips, ≤ {:.2} MiB \
         sent per rank; gather {:.2} MiB to rank 0; slowest rank: march {:.3} s, exchange + \
         compose {:.3} s; gather {:.3} s",
        bricks_along(dims.nz),
        report.max(|s| s.planes_read as f64),
        mib(report.max(|s| s.bytes_sent as f64)),
        mib(report.bytes as f64),
        report.max(|s| s.render_seconds),
        report.max(|s| s.exchange_seconds),
        report.seconds
    )
}
