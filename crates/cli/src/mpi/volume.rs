//! `volume --mpi`: the driver of a distributed render (`volume::distributed`, docs/mpi.md).
//! Every rank checks the flags and opens its source; the ranks agree that all succeeded; each
//! renders its z-slab and the ranks compose (axis-aligned views: `render_axis`; rotated views by
//! `exact` with the light at the eye: `render_rotated`); rank 0 writes the picture, byte for
//! byte what the single-process `volume` writes, and prints the decomposition's line.

use std::time::Instant;

use anyhow::bail;
use volume::Dims;
use volume::bricks::{BRICK_EDGE, bricks_along};
use volume::display::DisplayImage;
use volume::distributed::{self, GatherReport};
use volume::render::{Axis, RenderOptions};
use volume::rotated::Method;

use super::comm::Ranks;
use crate::cmd::volume::{self as volume_cmd, VolumeArgs};
use crate::cmd::volume_view::MethodArg;
use crate::output::Destination;
use formats::open::BoxedSource;
use volume::model::ReportReadings;

/// What every rank does before the render, as the single process does it: the output and the
/// flags checked, the source opened, the picture's size checked.
fn prepare(
    args: &VolumeArgs,
) -> anyhow::Result<(String, Destination, ReportReadings, BoxedSource)> {
    let (ext, destination) = volume_cmd::check_output_and_flags(args)?;
    let readings = args.readings();
    readings.validate()?;
    let source = volume_cmd::open_source(args)?;
    volume_cmd::check_picture(args, source.dims(), &ext)?;
    Ok((ext, destination, readings, source))
}

/// Run `tunnelvis volume --mpi`.
pub fn run(args: VolumeArgs) -> anyhow::Result<()> {
    if args.chapter5.active() {
        let v = &args.chapter5;
        let method = match v.method {
            MethodArg::Exact => Method::Exact,
            MethodArg::Nearest => Method::Nearest,
        };
        let separate_light = v.light.is_some() || v.phase.is_some() || v.g.is_some();
        if let Some(refusal) = distributed::rotated::refusal(method, separate_light) {
            bail!(refusal);
        }
        return run_rotated(args);
    }
    let ranks = Ranks::init()?;
    let (ext, destination, readings, mut source) = ranks.agree(prepare(&args))?;
    let dims = source.dims();
    let options = RenderOptions {
        readings,
        view: args.view_axis,
        ..Default::default()
    };
    let start = Instant::now();
    let picture = distributed::render_axis(&ranks, source.as_mut(), &options)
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
            volume_cmd::render_summary(dims, &picture.rendering, seconds, &rate)
        );
        eprintln!(
            "{}",
            axis_summary(&options, dims, ranks.size, &picture.report)
        );
        volume_cmd::write_picture(&args, &ext, &destination, &image)
    };
    ranks.agree(written)
}

/// Run `tunnelvis volume --mpi` for a rotated view (the caller has checked the refusal).
fn run_rotated(args: VolumeArgs) -> anyhow::Result<()> {
    let ranks = Ranks::init()?;
    let prepared = prepare(&args).and_then(|(ext, destination, readings, source)| {
        let options = args
            .chapter5
            .options(readings, || volume_cmd::file_spacing(&args))?;
        volume::view::ViewGrid::new(source.dims(), &options.view)?;
        Ok((ext, destination, options, source))
    });
    let (ext, destination, options, mut source) = ranks.agree(prepared)?;
    let dims = source.dims();
    let start = Instant::now();
    let picture = distributed::render_rotated(&ranks, source.as_mut(), &options)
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
            volume_cmd::render_summary(dims, &picture.rendering, seconds, &rate)
        );
        eprintln!("{}", rotated_summary(dims, ranks.size, &picture.report));
        volume_cmd::write_picture(&args, &ext, &destination, &image)
    };
    ranks.agree(written)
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
