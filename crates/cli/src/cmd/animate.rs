//! `tunnelvis animate`: a time sequence of volumes as a movie (report Ch. 5.3).
//!
//! Frames come from a directory, a glob, a numbered pattern (`f%03d.raw`), a list of files (all
//! in natural order, `formats::sequence`), a multi-frame raw file (`--dims` of one frame, the
//! file holding a whole number of frames), or the synthetic plume's time axis (`--synthetic`,
//! `--frame-count`). Every frame is rendered exactly as `tunnelvis volume` renders it with the
//! same flags. Outputs:
//!
//! * `movie.gif`: 256 grey levels as the global palette (no quantisation), loops forever; the
//!   delay of frame n is round(100·(n+1)/fps) − round(100·n/fps) centiseconds, so the mean rate
//!   is exactly `--fps` (GIF delays are whole centiseconds);
//! * `movie.png`: an APNG (the png crate's writer), delay 1/fps, loops forever;
//! * `frames/%04d.png`: one PNG per frame, identical to `tunnelvis volume -o X.png`;
//! * `movie.tek`: each frame's 4115 stream, each beginning with PAGE.
//!
//! Frames stream: they are rendered in batches of one per core (in parallel; one at a time
//! when a frame holds its volume: a rotated view or the synthetic plume), each encoded on its
//! core as the one-frame part `--frames n..n+1` would write (`MovieJob::frame_part`: the GIF's
//! LZW, the APNG's deflate, the `.tek` bytes, a numbered PNG written to its temporary), and the
//! parts are joined in order by `movie::MovieJoin`, the join `animate --mpi` uses too. Numbered
//! PNGs are renamed into place together when the last frame is complete
//! (`output::group::FileGroup`). Memory holds one batch,
//! not the movie: at most one volume when the frames hold theirs. `--frames A..B` renders
//! frames A…B−1 of the whole sequence (their delays and file numbers those of the whole movie),
//! and `animate --assemble PART… -o movie` joins such parts, in natural order, into the file
//! the whole run would have written, byte for byte.

use std::io::Write;
use std::path::PathBuf;

use anyhow::{Context, bail};
use movie::MovieKind;
use rayon::prelude::*;

use super::volume::VolumeArgs;
use crate::job::movie::{
    EncodedFrame, FrameSource, Label, MovieJob, Tracer, peak_memory_kib, tek_summary,
};
use crate::output::group::{FileGroup, Folders};
use crate::output::{self, Destination};

/// Arguments of `tunnelvis animate`.
#[derive(clap::Args, Debug)]
pub struct AnimateArgs {
    /// Every flag of `tunnelvis volume`; its INPUT is the first frame source (directory, glob,
    /// numbered pattern, multi-frame raw file or first of a list) and -o the movie.
    #[command(flatten)]
    pub volume: VolumeArgs,
    /// More frame files (e.g. a shell-expanded glob), or with --assemble more parts.
    pub more: Vec<PathBuf>,
    /// Frames per second of a GIF or APNG (the report's movie rate: 16).
    #[arg(long, default_value_t = 16)]
    pub fps: u16,
    /// Render only frames A..B of the sequence (0-based, end exclusive, like Rust ranges;
    /// `A..` and `..B` too); files and delays keep their place in the whole movie.
    #[arg(long, value_name = "A..B")]
    pub frames: Option<String>,
    /// Join parts written with --frames (GIF, APNG or .tek; given as inputs) into one movie.
    #[arg(long)]
    pub assemble: bool,
    /// Frames of the synthetic plume's time sequence (frame f at advance (f + 1)/F; the plume
    /// is traced once, each frame carrying the particles on from the last).
    #[arg(long, default_value_t = 20)]
    pub frame_count: usize,
    /// A caption in each frame's top-left corner: `frame` writes `frame N/TOTAL`, `time` the
    /// synthetic plume's time `t = ADVANCE` (fraction of its release) or, for files, the
    /// frame's time in the movie `t = N/FPS s`. GIF, APNG and numbered PNG frames have it
    /// burnt into their pixels (white on a black box); a `.tek` movie's pages carry it as a
    /// panel and graphic text, drawn by the terminal's font.
    #[arg(long, value_enum, value_name = "time|frame")]
    pub label: Option<LabelArg>,
}

/// `animate --label`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum LabelArg {
    /// The sequence's time.
    Time,
    /// The frame's number.
    Frame,
}

/// The most frames `--frame-count` takes (every frame's source is listed before `--frames`
/// picks some: 10⁶ sources are 16 MB; a movie of 10⁶ frames at 16 fps lasts 17 hours).
pub const MAX_FRAME_COUNT: usize = 1_000_000;

fn list_sources(args: &AnimateArgs) -> anyhow::Result<Vec<FrameSource>> {
    let v = &args.volume;
    if v.synthetic.is_some() {
        if v.input.is_some() || !args.more.is_empty() {
            bail!("give either frame files or --synthetic, not both");
        }
        let n = args.frame_count;
        if n == 0 {
            bail!("--frame-count must be at least 1");
        }
        if n > MAX_FRAME_COUNT {
            bail!("--frame-count {n}: at most {MAX_FRAME_COUNT} frames");
        }
        return Ok((0..n)
            .map(|f| FrameSource::Synthetic {
                advance: (f + 1) as f64 / n as f64,
            })
            .collect());
    }
    let first = v
        .input
        .as_ref()
        .context("no frames: give a directory, glob, numbered pattern, files or --synthetic")?;
    Ok(
        formats::open::list_frames(first, &args.more, &super::volume::open_options(v))?
            .into_iter()
            .map(FrameSource::Read)
            .collect(),
    )
}

/// `A..B`, `A..`, `..B` against `total` frames.
fn parse_range(text: &str, total: usize) -> anyhow::Result<std::ops::Range<usize>> {
    let (a, b) = text
        .split_once("..")
        .with_context(|| format!("--frames {text:?}: expected A..B (0-based, end exclusive)"))?;
    let num = |s: &str, default: usize| -> anyhow::Result<usize> {
        if s.trim().is_empty() {
            Ok(default)
        } else {
            s.trim()
                .parse()
                .with_context(|| format!("--frames {text:?}: {s:?} is not a frame number"))
        }
    };
    let (a, b) = (num(a, 0)?, num(b, total)?);
    if a >= b || b > total {
        bail!(
            "--frames {text:?}: the sequence has {total} frames (0..{total}); need A < B ≤ {total}"
        );
    }
    Ok(a..b)
}

/// The movie's `-o` path (a movie is written to a file; send a `.tek` movie with `send`).
fn movie_output(args: &AnimateArgs) -> anyhow::Result<PathBuf> {
    match &args.volume.output {
        Some(path) if args.volume.serial.port().is_none() => Ok(path.clone()),
        _ => bail!(
            "animate writes its movie to -o FILE; for a terminal write -o movie.tek and run \
             `tunnelvis send movie.tek --port PATH`"
        ),
    }
}

/// Check the flags and list the frames (every check `animate` makes before rendering): the
/// movie job.
fn plan(args: &AnimateArgs) -> anyhow::Result<MovieJob> {
    if args.fps == 0 {
        bail!("--fps must be at least 1");
    }
    let out_path = movie_output(args)?;
    let kind = MovieKind::of(&out_path)?;
    let frame_ext = kind.frame_extension();
    if !kind.numbered_pngs() {
        output::check_output(&out_path, &["gif", "png", "tek"], Some("tek"))?;
    }
    super::volume::check_output_type(&args.volume, frame_ext)?;
    if frame_ext == "png" && args.volume.screen && !kind.numbered_pngs() {
        bail!("--screen applies to frame PNGs (frames/%04d.png), not to a GIF or APNG movie");
    }
    if args.label.is_some() && kind.numbered_pngs() {
        if args.volume.screen {
            bail!(
                "--label captions the frame's picture; with --screen a frame PNG is the whole 4115 screen: leave out --screen, or write a .tek movie and view it"
            );
        }
        if args.volume.bits == 16 {
            bail!(
                "--label burns an 8-bit caption into each frame: --bits 16 frames have none (leave out --label or --bits 16)"
            );
        }
    }
    let volume = args.volume.job()?;
    if volume.picture_job.picture.chooses() {
        bail!(
            "--window auto and --exposure auto choose their values per picture, so the frames of a movie would each differ: run `tunnelvis volume` on one frame with them and give the values it prints (--window LO:HI --density-scale S) to animate"
        );
    }
    super::volume::refuse_color_by_in_animate(&args.volume)?;
    let frames = list_sources(args)?;
    let range = match &args.frames {
        Some(t) => parse_range(t, frames.len())?,
        None => 0..frames.len(),
    };
    // no movie file or numbered frame may be one of the inputs (frames, obstacle, --q)
    let mut inputs: Vec<&std::path::Path> = frames
        .iter()
        .filter_map(|f| match f {
            FrameSource::Read(formats::open::Frame::File(p)) => Some(p.as_path()),
            FrameSource::Read(formats::open::Frame::Packed { path, .. }) => Some(path.as_path()),
            _ => None,
        })
        .collect();
    let v = &args.volume;
    inputs.extend(
        [
            v.obstacle.as_ref(),
            v.plot3d.q.as_ref(),
            v.plot3d.function.as_ref(),
        ]
        .into_iter()
        .flatten()
        .map(|p| p.as_path()),
    );
    let outputs: Vec<PathBuf> = match kind.frame_path(0) {
        Some(_) => range.clone().filter_map(|n| kind.frame_path(n)).collect(),
        None => vec![out_path.clone()],
    };
    if kind.numbered_pngs() {
        FileGroup::check_targets(&outputs, Folders::MayBeCreated)?;
    }
    let outputs: Vec<&std::path::Path> = outputs.iter().map(|p| p.as_path()).collect();
    output::inputs::check_not_inputs(&outputs, &inputs)?;
    Ok(MovieJob {
        out_path,
        kind,
        frames,
        range,
        fps: args.fps,
        volume,
        label: args.label.map(|l| match l {
            LabelArg::Time => Label::Time,
            LabelArg::Frame => Label::Frame,
        }),
        axes: args.volume.picture.axes,
    })
}

/// Run `tunnelvis animate`.
pub fn run(args: AnimateArgs) -> anyhow::Result<()> {
    if args.volume.mpi {
        if args.assemble {
            bail!("--assemble joins part files on one machine: run it without --mpi");
        }
        return crate::mpi::animate(plan(&args));
    }
    if args.assemble {
        return assemble(&args);
    }
    let plan = plan(&args)?;
    let (out_path, range) = (&plan.out_path, &plan.range);
    let start = std::time::Instant::now();
    // The movie file is opened before any frame is rendered (a bad -o fails at once); numbered
    // PNGs are each written to a temporary as they are rendered, and all renamed into place at
    // the end (every frame path was checked in `plan`): a failed or killed run, or a frame of
    // another size, replaces no frame file.
    let mut frame_files = FileGroup::new();
    let mut movie = match plan.join() {
        Some(join) => Some((join, Destination::from_arg(out_path).create()?)),
        None => None,
    };
    let mut size: Option<(usize, usize)> = None;
    let mut tracer = Tracer::default();
    // A rotated view's frame may hold its whole volume (exact, nearest, shear-warp along i or
    // j, a separate light), and the synthetic plume's frames are volumes: such frames render
    // one at a time (each on every core), so memory holds one volume plus the frames' outputs.
    // Axis-aligned frames from files stream their planes and render a frame per core.
    let one_volume = plan.volume.picture_job.rotated.is_some() || plan.volume.synthetic.is_some();
    let batch = if one_volume {
        1
    } else {
        rayon::current_num_threads().max(1)
    };
    let indices: Vec<usize> = range.clone().collect();
    let zoom = plan.volume.picture_job.drawing.zoom.max(1);
    for chunk in indices.chunks(batch) {
        // The synthetic plume's frames come from the tracer, in order (each moves the
        // particles on from the last); then the batch renders and encodes in parallel, each
        // frame as the one-frame part of `--frames n..n+1`, joined below in order.
        let plumes: Vec<Option<formats::Volume>> = chunk
            .iter()
            .map(|&n| plan.synthetic_frame(&mut tracer, n))
            .collect();
        let rendered: Vec<anyhow::Result<RenderedFrame>> = chunk
            .par_iter()
            .zip(plumes)
            .map(|(&n, plume)| {
                let frame = plan.render_frame(n, plume)?;
                let pixels = (frame.image.width * zoom, frame.image.height * zoom);
                let part = plan.frame_part(n, &frame)?;
                Ok(RenderedFrame { pixels, part })
            })
            .collect();
        for (&n, frame) in chunk.iter().zip(rendered) {
            let RenderedFrame { pixels, part } = frame?;
            let (w, h) = pixels;
            match size {
                None => size = Some(pixels),
                Some(s) if s != pixels => bail!(
                    "frame {n} is {w}×{h} pixels but the movie's frames are {}×{}: all frames \
                     must have the same dimensions and view",
                    s.0,
                    s.1
                ),
                Some(_) => {}
            }
            match (movie.as_mut(), part) {
                (Some((join, out)), EncodedFrame::Part(bytes, commands)) => {
                    join.push(&format!("frame {n}"), &bytes, commands, out)
                        .with_context(|| format!("cannot write {}", out_path.display()))?;
                }
                (_, EncodedFrame::File(file)) => frame_files.push(file),
                (None, EncodedFrame::Part(..)) => {}
            }
        }
    }
    let summary = match movie {
        Some((join, mut out)) => {
            let summary = join
                .finish(&mut out)
                .with_context(|| format!("cannot write {}", out_path.display()))?;
            // OutputWriter::finish flushes, then renames the file into place.
            out.finish()?;
            summary
        }
        None => None,
    };
    frame_files.commit()?;
    let seconds = start.elapsed().as_secs_f64();
    eprintln!(
        "animate: {} frames ({}..{} of {}) in {seconds:.2} s ({:.2} frames/s) → {}{}",
        range.len(),
        range.start,
        range.end,
        plan.total(),
        range.len() as f64 / seconds.max(1e-9),
        out_path.display(),
        peak_memory_kib()
            .map(|k| format!("; peak memory {:.1} MiB", k as f64 / 1024.0))
            .unwrap_or_default()
    );
    if let Some(s) = summary {
        eprintln!("{}", tek_summary(s).line());
    }
    Ok(())
}

/// A rendered frame, encoded: its size in pixels and its one-frame part or numbered PNG
/// (`MovieJob::frame_part`).
struct RenderedFrame {
    pixels: (usize, usize),
    part: EncodedFrame,
}

/// `--assemble`: join parts into one movie (module docs).
fn assemble(args: &AnimateArgs) -> anyhow::Result<()> {
    let out_path = &movie_output(args)?;
    let mut parts: Vec<PathBuf> = args.volume.input.iter().cloned().collect();
    parts.extend(args.more.iter().cloned());
    if parts.is_empty() {
        bail!("--assemble needs the parts as inputs");
    }
    formats::sequence::sort_natural(&mut parts);
    let kind = MovieKind::of(out_path)?;
    let read = |p: &PathBuf| crate::output::inputs::read_file(p);
    let blobs: Vec<Vec<u8>> = parts.iter().map(read).collect::<anyhow::Result<_>>()?;
    let joined = movie::join::assemble(&kind, &parts, &blobs)?;
    output::write_with(&Destination::from_arg(out_path), |w| {
        w.write_all(&joined)?;
        Ok(())
    })?;
    eprintln!(
        "animate --assemble: {} parts → {} ({} bytes)",
        parts.len(),
        out_path.display(),
        joined.len()
    );
    Ok(())
}
