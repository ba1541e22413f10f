//! Movies from Python: the frame parts and the join of `tunnelvis.animate` (`tunnelvis
//! animate`, report Ch. 5.3). Each frame is a `volume()` picture; [`movie_part`] encodes it as
//! the one-frame part the CLI encodes (the GIF's LZW, the APNG's deflate, the frame's `.tek`
//! stream beginning with PAGE, a caption burnt in), and [`movie_join`] joins the parts in order
//! with `movie::MovieJoin`, the join of the CLI's single-process, MPI and `--assemble` runs, so
//! the movie is the CLI's byte for byte.

use std::path::{Path, PathBuf};

use movie::{GreyFrame, MovieJoin, MovieKind};
use pyo3::prelude::*;
use pyo3::types::PyBytes;

use crate::errors::{invalid, to_py};
use crate::picture::Picture;

/// The movie `path` names (by extension: `.gif`, `.png` an APNG, `.tek`); numbered PNG files
/// are the pictures' own `save`.
fn kind_of(path: &Path) -> PyResult<MovieKind> {
    let kind = MovieKind::of(path).map_err(to_py)?;
    if kind.numbered_pngs() {
        return Err(invalid(format!(
            "{}: numbered PNG frames are each frame's picture: save them with \
             volume(...).save(path) (animate writes one .gif, .png or .tek movie)",
            path.display()
        )));
    }
    Ok(kind)
}

/// _movie_part(picture, n, fps, path, caption=None) -> (bytes, commands)
///
/// Frame `n` (of the whole movie) as the one-frame part `tunnelvis animate --frames n..n+1 -o
/// path` writes, with its number of `.tek` commands (0 for GIF and APNG).
#[pyfunction(name = "_movie_part")]
#[pyo3(signature = (picture, n, fps, path, caption = None))]
pub fn movie_part<'py>(
    py: Python<'py>,
    picture: PyRef<'py, Picture>,
    n: usize,
    fps: u16,
    path: PathBuf,
    caption: Option<String>,
) -> PyResult<(Bound<'py, PyBytes>, u64)> {
    let kind = kind_of(&path)?;
    let (job, image, tek) = picture
        .volume_parts()
        .ok_or_else(|| invalid("a movie frame is a volume() picture"))?;
    if matches!(kind, MovieKind::Tek) && job.drawing.depth == volume::display::BitDepth::Sixteen {
        // the CLI refuses `--bits 16` for a `.tek` movie's frames
        volume::job::check_drawing(job.drawing_request(16, true)).map_err(to_py)?;
    }
    let (bytes, commands) = py
        .detach(|| -> Result<(Vec<u8>, u64), String> {
            let zoom = job.drawing.zoom;
            // the viewport PNG's pixels as indices: grey levels, or the page's colour map with
            // a palette and annotations (no quantisation), as the CLI's frames
            let indexed = || -> Result<GreyFrame, String> {
                let mut frame = match job.indexed_picture(image).map_err(|e| errors_text(&e))? {
                    Some(p) => GreyFrame {
                        width: p.width,
                        height: p.height,
                        pixels: p.indices,
                        palette: Some(p.colors),
                    },
                    None => GreyFrame::zoomed(image.width, image.height, &image.levels(), zoom),
                };
                if let Some(text) = &caption {
                    frame.caption(text);
                }
                Ok(frame)
            };
            match kind {
                MovieKind::Gif => movie::gif::gif_part(n, fps, &indexed()?, &path)
                    .map(|b| (b, 0))
                    .map_err(|e| errors_text(&e)),
                MovieKind::Apng => movie::apng::apng_part(fps, &indexed()?, &path)
                    .map(|b| (b, 0))
                    .map_err(|e| errors_text(&e)),
                _ => {
                    let mut scene = job.page(image).map_err(|e| errors_text(&e))?;
                    if let Some(text) = &caption {
                        movie::caption::caption_page(&mut scene, text);
                    }
                    let mut bytes = Vec::new();
                    let stats = tek4115::encode_scene(&scene, tek, &mut bytes)
                        .map_err(|e| errors_text(&e))?;
                    Ok((bytes, stats.commands))
                }
            }
        })
        .map_err(invalid)?;
    Ok((PyBytes::new(py, &bytes), commands))
}

/// An error and its causes as the CLI prints them.
fn errors_text(e: &(dyn std::error::Error + 'static)) -> String {
    crate::errors::message(e)
}

/// _movie_join(path, parts) -> bytes
///
/// The movie `path` names, joined from its frames' parts `[(bytes, commands), …]` in order.
#[pyfunction(name = "_movie_join")]
pub fn movie_join<'py>(
    py: Python<'py>,
    path: PathBuf,
    parts: Vec<(Vec<u8>, u64)>,
) -> PyResult<Bound<'py, PyBytes>> {
    let kind = kind_of(&path)?;
    let total = u32::try_from(parts.len())
        .map_err(|_| invalid(format!("{} frames: too many for one movie", parts.len())))?;
    let out = py
        .detach(|| -> Result<Vec<u8>, movie::MovieError> {
            let mut join = MovieJoin::new(&kind, total).expect("a movie of one file");
            let mut out = Vec::new();
            for (n, (bytes, commands)) in parts.iter().enumerate() {
                join.push(&format!("frame {n}"), bytes, *commands, &mut out)?;
            }
            join.finish(&mut out)?;
            Ok(out)
        })
        .map_err(to_py)?;
    Ok(PyBytes::new(py, &out))
}
