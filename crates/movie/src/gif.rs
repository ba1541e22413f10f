//! GIF movies (89a): the frame's 256 colours as the global palette — the grey levels, or the
//! 4115 colour map of a `--palette`/annotated picture (no quantisation) — looping forever;
//! the delay of frame n is round(100·(n+1)/fps) − round(100·n/fps) centiseconds, so the mean
//! rate is exactly the frame rate (GIF delays are whole centiseconds).
//!
//! A part (one run of frames, [`gif_part`] for one frame) is header + logical screen + global
//! palette + loop extension, then its frames (graphic control extension, image descriptor, LZW
//! data), then the trailer 0x3B. Parts join ([`GifJoin`], [`join_gif`]) when their headers are
//! identical: the movie is the first header, every part's frames in order, one trailer —
//! exactly what one encoder writes for the whole sequence.

use std::io::Write;
use std::path::{Path, PathBuf};

use crate::error::MovieError;
use crate::frame::GreyFrame;

/// GIF delay of frame `n` in centiseconds (module docs).
pub fn gif_delay(n: usize, fps: u16) -> u16 {
    let at = |k: usize| (100.0 * k as f64 / f64::from(fps)).round() as u64;
    (at(n + 1) - at(n)).min(u64::from(u16::MAX)) as u16
}

/// The movie's GIF encoder: `w`×`h` pixels, `colors` as global palette, looping forever
/// (`path` names the movie in errors).
fn gif_encoder<W: Write>(
    out: W,
    w: usize,
    h: usize,
    colors: &[[u8; 3]],
    path: &Path,
) -> Result<gif::Encoder<W>, MovieError> {
    let too_big = || MovieError::TooLarge {
        path: path.to_path_buf(),
        width: w,
        height: h,
    };
    let mut e = gif::Encoder::new(
        out,
        u16::try_from(w).map_err(|_| too_big())?,
        u16::try_from(h).map_err(|_| too_big())?,
        &colors.concat(),
    )
    .map_err(|e| MovieError::write(path, e))?;
    e.set_repeat(gif::Repeat::Infinite)?;
    Ok(e)
}

/// Frame `n` of a movie at `fps` as the one-frame GIF part of that frame (LZW-compressed here,
/// so that the frames of a batch are compressed in parallel); `path` names the movie in errors.
pub fn gif_part(n: usize, fps: u16, frame: &GreyFrame, path: &Path) -> Result<Vec<u8>, MovieError> {
    let mut bytes = Vec::new();
    let mut e = gif_encoder(&mut bytes, frame.width, frame.height, &frame.colors(), path)?;
    e.write_frame(&gif::Frame {
        delay: gif_delay(n, fps),
        width: frame.width as u16,
        height: frame.height as u16,
        buffer: std::borrow::Cow::Borrowed(&frame.pixels),
        ..Default::default()
    })?;
    e.into_inner()?;
    Ok(bytes)
}

/// Split a GIF into (header through the loop extension, frame blocks), checking its structure.
fn gif_parts(name: &str, b: &[u8]) -> Result<(usize, usize), MovieError> {
    let bad = |at: usize, what: &str| MovieError::Part(format!("{name}: byte offset {at}: {what}"));
    if b.len() < 13 || &b[..6] != b"GIF89a" && &b[..6] != b"GIF87a" {
        return Err(MovieError::Part(format!(
            "{name}: not a GIF (expected GIF89a at byte 0)"
        )));
    }
    let packed = b[10];
    let mut pos = 13;
    if packed & 0x80 != 0 {
        pos += 3 * (1usize << ((packed & 7) + 1));
    }
    let skip_sub_blocks = |mut p: usize| -> Result<usize, MovieError> {
        loop {
            let len = *b
                .get(p)
                .ok_or_else(|| bad(p, "data sub-blocks cut short"))? as usize;
            p += 1;
            if len == 0 {
                return Ok(p);
            }
            p += len;
        }
    };
    let mut first_frame = None;
    loop {
        match b.get(pos) {
            Some(0x21) => {
                let label = *b
                    .get(pos + 1)
                    .ok_or_else(|| bad(pos, "extension cut short"))?;
                if label == 0xF9 && first_frame.is_none() {
                    first_frame = Some(pos);
                }
                pos = skip_sub_blocks(pos + 2)?;
            }
            Some(0x2C) => {
                if first_frame.is_none() {
                    first_frame = Some(pos);
                }
                let flags = *b
                    .get(pos + 9)
                    .ok_or_else(|| bad(pos, "image descriptor cut short"))?;
                pos += 10;
                if flags & 0x80 != 0 {
                    pos += 3 * (1usize << ((flags & 7) + 1));
                }
                pos = skip_sub_blocks(pos + 1)?;
            }
            Some(0x3B) if pos + 1 == b.len() => {
                let start = first_frame.unwrap_or(pos);
                return Ok((start, pos));
            }
            Some(x) => return Err(bad(pos, &format!("unexpected block 0x{x:02X}"))),
            None => return Err(bad(pos, "no trailer (0x3B): the part is cut short")),
        }
    }
}

/// Join GIF parts (module docs).
pub fn join_gif(names: &[PathBuf], blobs: &[Vec<u8>]) -> Result<Vec<u8>, MovieError> {
    let mut out = Vec::new();
    let mut join = GifJoin::default();
    for (name, b) in names.iter().zip(blobs) {
        join.push(&name.display().to_string(), b, &mut out)?;
    }
    join.finish(&mut out)?;
    Ok(out)
}

/// The GIF join of [`join_gif`] one part at a time, written as it goes (a distributed run: rank 0
/// receives the frames in order and never holds more than one).
#[derive(Debug, Default)]
pub struct GifJoin {
    /// The first part's header (through the loop extension), once written.
    header: Option<Vec<u8>>,
}

impl GifJoin {
    /// Append the part `bytes` (named `name` in errors): its header the first time, then its
    /// frames.
    pub fn push(
        &mut self,
        name: &str,
        bytes: &[u8],
        out: &mut impl Write,
    ) -> Result<(), MovieError> {
        let (start, end) = gif_parts(name, bytes)?;
        match &self.header {
            None => {
                out.write_all(&bytes[..start])?;
                self.header = Some(bytes[..start].to_vec());
            }
            Some(h) if h[..] != bytes[..start] => {
                return Err(MovieError::Part(format!(
                    "{name}: its GIF header (size, palette or loop) differs from the first part's"
                )));
            }
            Some(_) => {}
        }
        out.write_all(&bytes[start..end])?;
        Ok(())
    }

    /// Write the trailer.
    pub fn finish(self, out: &mut impl Write) -> Result<(), MovieError> {
        out.write_all(&[0x3B])?;
        Ok(())
    }
}
