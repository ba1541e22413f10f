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
//! Frames stream: they are rendered in batches of one per core (in parallel), each encoded on
//! its core as the one-frame part `--frames n..n+1` would write ([`frame_part`]: the GIF's LZW,
//! the APNG's deflate, the `.tek` bytes, a numbered PNG written), and the parts are joined in
//! order by [`crate::movie::MovieJoin`], the join `animate --mpi` uses too. Memory holds one
//! batch, not the movie. `--frames A..B` renders frames A…B−1 of the
//! whole sequence (their delays and file numbers those of the whole movie), and
//! `animate --assemble PART… -o movie` joins such parts, in natural order, into the file the
//! whole run would have written, byte for byte.

use std::io::Write;
use std::path::{Path, PathBuf};

use anyhow::{Context, bail};
use formats::open::{BoxedSource, Frame};
use formats::sequence;
use formats::synthetic::{PlumeParams, PlumeTracer};
use rayon::prelude::*;
use volume::display::{self, DisplayImage};

use super::volume::{self as volume_cmd, VolumeArgs};
use crate::output::{self, Destination, StreamSummary};
use movie::{GreyFrame, MovieJoin, MovieKind};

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
}

/// Where one frame's densities come from.
#[derive(Debug, Clone)]
enum FrameSource {
    /// A file, or a frame of a multi-frame raw file.
    Read(Frame),
    Synthetic {
        advance: f64,
    },
}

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
        formats::open::list_frames(first, &args.more, &volume_cmd::open_options(v))?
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

/// Open one frame. A synthetic frame uses `plume` when given (generated by the run's
/// [`PlumeTracer`]), else generates its volume from the release.
fn open_frame(
    args: &VolumeArgs,
    src: &FrameSource,
    plume: Option<formats::Volume>,
) -> anyhow::Result<(VolumeArgs, BoxedSource)> {
    let mut a = args.clone();
    match src {
        FrameSource::Read(frame) => {
            a.input = Some(match frame {
                Frame::File(p) | Frame::Packed { path: p, .. } => p.clone(),
            });
            let s = formats::open::open_frame(
                frame,
                &volume_cmd::open_options(&a),
                &mut crate::cmd::plot3d_input::print_notice,
            )?;
            Ok((a, s))
        }
        FrameSource::Synthetic { advance } => {
            a.advance = *advance;
            let s = match plume {
                Some(volume) => volume_cmd::open_synthetic(&a, volume)?,
                None => volume_cmd::open_source(&a)?,
            };
            Ok((a, s))
        }
    }
}

/// Frame `n` of the movie `out_path` (of `kind`) as the one-frame part `animate --frames
/// n..n+1` writes (GIF, APNG or `.tek`; [`MovieJoin`] joins such parts into the whole movie),
/// with its number of `.tek` commands (0 for GIF/APNG); for numbered PNGs the frame's file is
/// written and `None` returned. Called on the core that rendered the frame, so that the frames
/// of a batch are compressed in parallel.
pub(crate) fn frame_part(
    out_path: &Path,
    kind: &MovieKind,
    n: usize,
    fps: u16,
    args: &VolumeArgs,
    image: &DisplayImage,
) -> anyhow::Result<Option<(Vec<u8>, u64)>> {
    let grey = || GreyFrame::zoomed(image.width, image.height, &image.levels(), args.zoom);
    Ok(Some(match kind {
        MovieKind::Gif => (movie::gif::gif_part(n, fps, &grey(), out_path)?, 0),
        MovieKind::Apng => (movie::apng::apng_part(fps, &grey(), out_path)?, 0),
        MovieKind::Tek => {
            let scene = display::to_scene(image, args.zoom, volume_cmd::placement(args))?;
            let mut bytes = Vec::new();
            let commands = tek4115::encode_scene(
                &scene,
                &volume_cmd::scene_options(args.runlength, args.color_coordinates),
                &mut bytes,
            )?
            .commands;
            (bytes, commands)
        }
        MovieKind::Pngs(_) => {
            let path = kind.frame_path(n).context("a numbered frame's file")?;
            if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
                std::fs::create_dir_all(dir)
                    .with_context(|| format!("cannot create {}", dir.display()))?;
            }
            volume_cmd::write_png_output(args, image, &Destination::from_arg(&path))?;
            return Ok(None);
        }
    }))
}

/// A rendered frame, encoded: its size in pixels and its one-frame part ([`frame_part`]; `None`
/// for a numbered PNG, already written).
struct EncodedFrame {
    pixels: (usize, usize),
    part: Option<(Vec<u8>, u64)>,
}

/// Peak resident memory of this process (Linux `VmHWM`), in KiB.
pub fn peak_memory_kib() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    status
        .lines()
        .find_map(|l| l.strip_prefix("VmHWM:"))
        .and_then(|v| v.trim().trim_end_matches("kB").trim().parse().ok())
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

/// What a movie run renders: the checked output, its kind, the frame sources and the range.
pub(crate) struct MoviePlan {
    /// The movie's `-o` path.
    pub out_path: PathBuf,
    /// What the movie is.
    pub kind: MovieKind,
    sources: Vec<FrameSource>,
    /// Frames of the whole sequence.
    pub total: usize,
    /// The frames this run renders (`--frames`).
    pub range: std::ops::Range<usize>,
    /// The synthetic plume of `--synthetic` (checked with the other flags), if the frames are
    /// its time axis.
    synthetic: Option<PlumeParams>,
    /// That plume traced so far (made at the first synthetic frame): frames asked for in
    /// increasing order carry its particles on instead of tracing them from the release.
    tracer: std::cell::RefCell<Option<PlumeTracer>>,
}

// used by `animate --mpi` (crate::mpi::frames)
#[cfg_attr(not(feature = "mpi"), allow(dead_code))]
impl MoviePlan {
    /// True when the movie is numbered PNG files (each frame its own file).
    pub fn numbered_pngs(&self) -> bool {
        self.kind.numbered_pngs()
    }

    /// The join that writes the movie from its frames' parts, in order ([`frame_part`]);
    /// `None` for numbered PNGs, which each frame writes itself.
    pub fn join(&self) -> Option<MovieJoin> {
        MovieJoin::new(&self.kind, self.range.len() as u32)
    }

    /// Render frame `n` (of the whole sequence) as `tunnelvis volume` would.
    pub fn render(&self, args: &AnimateArgs, n: usize) -> anyhow::Result<DisplayImage> {
        let plume = self.synthetic_frame(n);
        Ok(render_frame(&args.volume, &self.sources[n], n, plume)?.1)
    }
}

impl MoviePlan {
    /// The plume volume of synthetic frame `n` from the plan's tracer (`None` for a frame
    /// read from a file): the volume `volume --synthetic --advance` gives for its time.
    fn synthetic_frame(&self, n: usize) -> Option<formats::Volume> {
        let (FrameSource::Synthetic { advance }, Some(params)) =
            (&self.sources[n], &self.synthetic)
        else {
            return None;
        };
        let mut tracer = self.tracer.borrow_mut();
        let tracer = tracer.get_or_insert_with(|| PlumeTracer::new(params));
        Some(tracer.advance_to(*advance))
    }
}

fn render_frame(
    args: &VolumeArgs,
    source: &FrameSource,
    n: usize,
    plume: Option<formats::Volume>,
) -> anyhow::Result<(VolumeArgs, DisplayImage)> {
    let (a, src) = open_frame(args, source, plume)?;
    let (image, _) =
        volume_cmd::render_image(&a, src, false).with_context(|| format!("frame {n}"))?;
    Ok((a, image))
}

/// Check the flags and list the frames (every check `animate` makes before rendering).
pub(crate) fn plan(args: &AnimateArgs) -> anyhow::Result<MoviePlan> {
    if args.fps == 0 {
        bail!("--fps must be at least 1");
    }
    let out_path = movie_output(args)?;
    let kind = MovieKind::of(&out_path)?;
    let frame_ext = kind.frame_extension();
    if !kind.numbered_pngs() {
        output::check_output(&out_path, &["gif", "png", "tek"], Some("tek"))?;
    }
    volume_cmd::check_flags(&args.volume, frame_ext)?;
    if frame_ext == "png" && args.volume.screen && !kind.numbered_pngs() {
        bail!("--screen applies to frame PNGs (frames/%04d.png), not to a GIF or APNG movie");
    }
    let synthetic = volume_cmd::synthetic_params(&args.volume)?;
    let sources = list_sources(args)?;
    let total = sources.len();
    let range = match &args.frames {
        Some(t) => parse_range(t, total)?,
        None => 0..total,
    };
    Ok(MoviePlan {
        out_path,
        kind,
        sources,
        total,
        range,
        synthetic,
        tracer: std::cell::RefCell::new(None),
    })
}

/// Run `tunnelvis animate`.
pub fn run(args: AnimateArgs) -> anyhow::Result<()> {
    if args.volume.mpi {
        return crate::mpi::animate(args);
    }
    if args.assemble {
        return assemble(&args);
    }
    let plan = plan(&args)?;
    let (out_path, sources, total, range) =
        (&plan.out_path, &plan.sources, plan.total, &plan.range);
    let start = std::time::Instant::now();
    // The movie file is opened before any frame is rendered (a bad -o fails at once); numbered
    // PNGs are written frame by frame instead.
    let mut movie = match plan.join() {
        Some(join) => Some((join, Destination::from_arg(out_path).create()?)),
        None => None,
    };
    let mut size: Option<(usize, usize)> = None;
    let batch = rayon::current_num_threads().max(1);
    let indices: Vec<usize> = range.clone().collect();
    for chunk in indices.chunks(batch) {
        // The synthetic plume's frames come from the plan's tracer, in order (each moves the
        // particles on from the last); then the batch renders and encodes in parallel, each
        // frame as the one-frame part of `--frames n..n+1`, joined below in order.
        let plumes: Vec<Option<formats::Volume>> =
            chunk.iter().map(|&n| plan.synthetic_frame(n)).collect();
        let rendered: Vec<anyhow::Result<EncodedFrame>> = chunk
            .par_iter()
            .zip(plumes)
            .map(|(&n, plume)| {
                let (a, image) = render_frame(&args.volume, &sources[n], n, plume)?;
                let zoom = a.zoom.max(1);
                let pixels = (image.width * zoom, image.height * zoom);
                let part = frame_part(out_path, &plan.kind, n, args.fps, &a, &image)?;
                Ok(EncodedFrame { pixels, part })
            })
            .collect();
        for (&n, frame) in chunk.iter().zip(rendered) {
            let EncodedFrame { pixels, part } = frame?;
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
            if let (Some((join, out)), Some((bytes, commands))) = (movie.as_mut(), part) {
                join.push(&format!("frame {n}"), &bytes, commands, out)
                    .with_context(|| format!("cannot write {}", out_path.display()))?;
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
    let seconds = start.elapsed().as_secs_f64();
    eprintln!(
        "animate: {} frames ({}..{} of {total}) in {seconds:.2} s ({:.2} frames/s) → {}{}",
        range.len(),
        range.start,
        range.end,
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

/// The `.tek` summary line's numbers of a `.tek` movie's tally.
pub(crate) fn tek_summary(tally: movie::TekTally) -> StreamSummary {
    StreamSummary {
        bytes: tally.bytes,
        commands: tally.commands,
    }
}

/// `--assemble`: join parts into one movie (module docs).
fn assemble(args: &AnimateArgs) -> anyhow::Result<()> {
    let out_path = &movie_output(args)?;
    let mut parts: Vec<PathBuf> = args.volume.input.iter().cloned().collect();
    parts.extend(args.more.iter().cloned());
    if parts.is_empty() {
        bail!("--assemble needs the parts as inputs");
    }
    sequence::sort_natural(&mut parts);
    let kind = MovieKind::of(out_path)?;
    let read =
        |p: &PathBuf| std::fs::read(p).with_context(|| format!("cannot read {}", p.display()));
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
