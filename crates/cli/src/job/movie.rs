//! [`MovieJob`]: what `tunnelvis animate` renders, as values — the movie (its path and kind),
//! the frames of the sequence and the range to render, the frame rate, and the [`VolumeJob`]
//! every frame is rendered with (exactly as `tunnelvis volume` renders it). The single process
//! (`cmd::animate`) and the MPI driver (`mpi::animate`) both take it; each frame is encoded as
//! the one-frame part `animate --frames n..n+1` would write ([`MovieJob::frame_part`]) and the
//! parts are joined by `movie::MovieJoin`.

use std::path::{Path, PathBuf};

use anyhow::Context;
use formats::open::Frame;
use formats::synthetic::PlumeTracer;
use movie::{GreyFrame, MovieJoin, MovieKind};
use volume::axes::AxesLattice;
use volume::display::DisplayImage;

use super::volume::VolumeJob;
use crate::output::StreamSummary;
use crate::output::atomic::AtomicFile;

/// Where one frame's densities come from.
#[derive(Debug, Clone)]
pub enum FrameSource {
    /// A file, or a frame of a multi-frame raw file.
    Read(Frame),
    /// The synthetic plume at this fraction of its full release.
    Synthetic {
        /// Time as a fraction (0, 1] of the release.
        advance: f64,
    },
}

/// A movie, as checked values.
#[derive(Debug, Clone)]
pub struct MovieJob {
    /// The movie's `-o` path.
    pub out_path: PathBuf,
    /// What the movie is.
    pub kind: MovieKind,
    /// Every frame of the sequence, in order.
    pub frames: Vec<FrameSource>,
    /// The frames this run renders (`--frames`).
    pub range: std::ops::Range<usize>,
    /// Frames per second of a GIF or APNG.
    pub fps: u16,
    /// How every frame is rendered.
    pub volume: VolumeJob,
    /// `--label`: the caption of every frame, if any.
    pub label: Option<Label>,
    /// `--axes`: every frame carries the box of its own lattice.
    pub axes: bool,
}

/// A rendered frame: its screen image and, with `--axes`, the lattice its box labels (the
/// frame's own file, as `tunnelvis volume --axes` labels it).
pub struct FrameImage {
    /// The frame's picture.
    pub image: DisplayImage,
    /// What `--axes` labels for this frame.
    pub axes: Option<AxesLattice>,
}

/// What a frame's caption says (`animate --label`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Label {
    /// `t = ADVANCE` for the synthetic plume, `t = N/FPS s` (movie time) for files.
    Time,
    /// `frame N/TOTAL` (1-based).
    Frame,
}

/// The synthetic plume traced so far (made at the first synthetic frame): frames asked for in
/// increasing order carry its particles on instead of tracing them from the release.
#[derive(Default)]
pub struct Tracer(Option<PlumeTracer>);

// `numbered_pngs` and `render` are the MPI driver's (`crate::mpi::animate`)
#[cfg_attr(not(feature = "mpi"), allow(dead_code))]
impl MovieJob {
    /// Frames of the whole sequence.
    pub fn total(&self) -> usize {
        self.frames.len()
    }

    /// True when the movie is numbered PNG files (each frame its own file).
    pub fn numbered_pngs(&self) -> bool {
        self.kind.numbered_pngs()
    }

    /// The join that writes the movie from its frames' parts, in order ([`Self::frame_part`]);
    /// `None` for numbered PNGs, which each frame writes itself.
    pub fn join(&self) -> Option<MovieJoin> {
        MovieJoin::new(&self.kind, self.range.len() as u32)
    }

    /// The plume volume of synthetic frame `n` from `tracer` (`None` for a frame read from a
    /// file): the volume `volume --synthetic --advance` gives for its time.
    pub fn synthetic_frame(&self, tracer: &mut Tracer, n: usize) -> Option<formats::Volume> {
        let (FrameSource::Synthetic { advance }, Some(params)) =
            (&self.frames[n], &self.volume.synthetic)
        else {
            return None;
        };
        let tracer = tracer.0.get_or_insert_with(|| PlumeTracer::new(params));
        Some(tracer.advance_to(*advance))
    }

    /// Render frame `n` (of the whole sequence) as `tunnelvis volume` would; a synthetic frame
    /// uses `plume` when given (from [`Self::synthetic_frame`]), else traces its volume from the
    /// release.
    pub fn render_frame(
        &self,
        n: usize,
        plume: Option<formats::Volume>,
    ) -> anyhow::Result<FrameImage> {
        let (job, (source, opened)) = match &self.frames[n] {
            FrameSource::Read(frame) => {
                let job = self.volume.for_input(match frame {
                    Frame::File(p) | Frame::Packed { path: p, .. } => p,
                });
                let parts = job.open_frame_parts(frame)?;
                (job, parts)
            }
            FrameSource::Synthetic { advance } => {
                let job = self.volume.at_advance(*advance);
                let parts = match plume {
                    Some(volume) => job.open_plume_parts(volume)?,
                    None => job.open_parts()?,
                };
                (job, parts)
            }
        };
        let axes = match self.axes {
            true => Some(
                job.axes_lattice(opened, source.dims())
                    .with_context(|| format!("frame {n}"))?,
            ),
            false => None,
        };
        let (image, _) = job
            .render(source, false)
            .with_context(|| format!("frame {n}"))?;
        Ok(FrameImage { image, axes })
    }

    /// Render frame `n` with `tracer` for a synthetic plume.
    pub fn render(&self, tracer: &mut Tracer, n: usize) -> anyhow::Result<FrameImage> {
        let plume = self.synthetic_frame(tracer, n);
        self.render_frame(n, plume)
    }

    /// The caption of frame `n` (`--label`), if any.
    pub fn caption(&self, n: usize) -> Option<String> {
        Some(match self.label? {
            Label::Frame => format!("frame {}/{}", n + 1, self.total()),
            Label::Time => match &self.frames[n] {
                FrameSource::Synthetic { advance } => format!("t = {advance:.3}"),
                FrameSource::Read(_) => format!("t = {:.2} s", n as f64 / f64::from(self.fps)),
            },
        })
    }

    /// Frame `n` as the one-frame part `animate --frames n..n+1` writes (GIF, APNG or `.tek`;
    /// [`MovieJoin`] joins such parts into the whole movie), with its number of `.tek` commands
    /// (0 for GIF/APNG); for numbered PNGs the frame's file, written to its temporary and not
    /// renamed yet ([`EncodedFrame::File`]: the caller renames every frame of the run together,
    /// `output::group::FileGroup`, so a failed or killed run replaces none). Called on the core
    /// that rendered the frame, so that the frames of a batch are compressed in parallel.
    pub fn frame_part(&self, n: usize, frame: &FrameImage) -> anyhow::Result<EncodedFrame> {
        let image = &frame.image;
        let job = match &frame.axes {
            Some(lattice) => {
                let mut job = self.volume.clone();
                job.picture_job.picture.axes = Some(lattice.clone());
                std::borrow::Cow::Owned(job)
            }
            None => std::borrow::Cow::Borrowed(&self.volume),
        };
        let drawing = &job.picture_job.drawing;
        let tek = &job.tek;
        let out_path: &Path = &self.out_path;
        let caption = self.caption(n);
        // the viewport PNG's pixels as indices: grey levels, or the page's colour map with a
        // palette and annotations (no quantisation), with the caption burnt in
        let indexed = || -> anyhow::Result<GreyFrame> {
            let mut frame = match job.resolved()?.indexed_picture(image)? {
                Some(p) => GreyFrame {
                    width: p.width,
                    height: p.height,
                    pixels: p.indices,
                    palette: Some(p.colors),
                },
                None => GreyFrame::zoomed(image.width, image.height, &image.levels(), drawing.zoom),
            };
            if let Some(text) = &caption {
                frame.caption(text);
            }
            Ok(frame)
        };
        let (bytes, commands) = match &self.kind {
            MovieKind::Gif => (movie::gif::gif_part(n, self.fps, &indexed()?, out_path)?, 0),
            MovieKind::Apng => (movie::apng::apng_part(self.fps, &indexed()?, out_path)?, 0),
            MovieKind::Tek => {
                let mut scene = job.resolved()?.page(image)?;
                if let Some(text) = &caption {
                    movie::caption::caption_page(&mut scene, text);
                }
                let mut bytes = Vec::new();
                let commands =
                    tek4115::encode_scene(&scene, &job.scene_options(tek.runlength), &mut bytes)?
                        .commands;
                (bytes, commands)
            }
            MovieKind::Pngs(_) => {
                let path = self.kind.frame_path(n).context("a numbered frame's file")?;
                if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
                    std::fs::create_dir_all(dir)
                        .with_context(|| format!("cannot create {}", dir.display()))?;
                }
                let mut file = AtomicFile::create(&path)?;
                let written = match caption {
                    // the GIF's frame, caption and all
                    Some(_) => indexed()?
                        .encode_png(&mut file)
                        .map_err(anyhow::Error::from),
                    None => job.encode_png(image, &mut file),
                };
                written.with_context(|| format!("cannot write {}", path.display()))?;
                file.finish_writing()?;
                return Ok(EncodedFrame::File(file));
            }
        };
        Ok(EncodedFrame::Part(bytes, commands))
    }
}

/// One frame as [`MovieJob::frame_part`] encodes it.
pub enum EncodedFrame {
    /// The one-frame part of a GIF, APNG or `.tek` movie, with its number of `.tek` commands.
    Part(Vec<u8>, u64),
    /// A numbered PNG, complete in its temporary file, to be renamed with the run's others.
    File(AtomicFile),
}

/// The `.tek` summary line's numbers of a `.tek` movie's tally.
pub fn tek_summary(tally: movie::TekTally) -> StreamSummary {
    StreamSummary {
        bytes: tally.bytes,
        commands: tally.commands,
    }
}

/// Peak resident memory of this process (Linux `VmHWM`), in KiB.
pub fn peak_memory_kib() -> Option<u64> {
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    status
        .lines()
        .find_map(|l| l.strip_prefix("VmHWM:"))
        .and_then(|v| v.trim().trim_end_matches("kB").trim().parse().ok())
}
