//! Animated PNG movies (the png crate's writer): 8-bit grey, or 8-bit indexed colour with the
//! frame's palette (`animate --palette`, annotations), delay 1/fps, looping forever.
//!
//! A part (one run of frames, [`apng_part`] for one frame) is IHDR, acTL, then per frame fcTL +
//! IDAT (its first frame) or fcTL + fdAT, then IEND. The movie ([`ApngJoin`], [`join_apng`])
//! keeps the first part's chunks before its first fcTL with acTL's frame count set to the total,
//! renumbers every fcTL/fdAT sequence number from 0, turns each later part's IDAT into fdAT (the
//! same zlib stream behind a sequence number), recomputes the CRCs and ends with IEND — exactly
//! what the png writer emits for the whole sequence.

use std::io::Write;
use std::path::{Path, PathBuf};

use crate::error::MovieError;
use crate::frame::GreyFrame;

fn part(message: String) -> MovieError {
    MovieError::Part(message)
}

/// The one-frame APNG part of a frame of a movie at `fps` (deflated here, so that the frames of
/// a batch are compressed in parallel); `path` names the movie in errors.
pub fn apng_part(fps: u16, frame: &GreyFrame, path: &Path) -> Result<Vec<u8>, MovieError> {
    let mut bytes = Vec::new();
    let mut e = png::Encoder::new(&mut bytes, frame.width as u32, frame.height as u32);
    match &frame.palette {
        None => e.set_color(png::ColorType::Grayscale),
        Some(p) => {
            e.set_color(png::ColorType::Indexed);
            e.set_palette(p.concat());
        }
    }
    e.set_depth(png::BitDepth::Eight);
    e.set_animated(1, 0)?;
    e.set_frame_delay(1, fps)?;
    let mut writer = e.write_header().map_err(|e| MovieError::write(path, e))?;
    writer.write_image_data(&frame.pixels)?;
    writer.finish().map_err(|e| MovieError::write(path, e))?;
    Ok(bytes)
}

const PNG_SIGNATURE: [u8; 8] = [0x89, b'P', b'N', b'G', 0x0D, 0x0A, 0x1A, 0x0A];

/// (type, data) of every chunk, CRCs checked.
/// A PNG chunk: its type and data.
type Chunk<'a> = ([u8; 4], &'a [u8]);

fn png_chunks<'a>(name: &str, b: &'a [u8]) -> Result<Vec<Chunk<'a>>, MovieError> {
    if b.len() < 8 || b[..8] != PNG_SIGNATURE {
        return Err(part(format!("{name}: not a PNG (no signature at byte 0)")));
    }
    let mut pos = 8;
    let mut out = Vec::new();
    while pos < b.len() {
        let head = b
            .get(pos..pos + 8)
            .ok_or_else(|| part(format!("{name}: byte offset {pos}: chunk header cut short")))?;
        let len = u32::from_be_bytes([head[0], head[1], head[2], head[3]]) as usize;
        let kind = [head[4], head[5], head[6], head[7]];
        let data = b
            .get(pos + 8..pos + 8 + len)
            .ok_or_else(|| part(format!("{name}: byte offset {pos}: chunk data cut short")))?;
        let crc = b
            .get(pos + 8 + len..pos + 12 + len)
            .ok_or_else(|| part(format!("{name}: byte offset {pos}: chunk CRC cut short")))?;
        let mut h = crc32fast::Hasher::new();
        h.update(&kind);
        h.update(data);
        if h.finalize().to_be_bytes() != crc {
            return Err(part(format!(
                "{name}: byte offset {pos}: CRC mismatch in chunk {:?}",
                String::from_utf8_lossy(&kind)
            )));
        }
        out.push((kind, data));
        pos += 12 + len;
    }
    Ok(out)
}

fn put_chunk(out: &mut Vec<u8>, kind: &[u8; 4], data: &[u8]) {
    out.extend_from_slice(&(data.len() as u32).to_be_bytes());
    out.extend_from_slice(kind);
    out.extend_from_slice(data);
    let mut h = crc32fast::Hasher::new();
    h.update(kind);
    h.update(data);
    out.extend_from_slice(&h.finalize().to_be_bytes());
}

/// Join APNG parts (module docs).
pub fn join_apng(names: &[PathBuf], blobs: &[Vec<u8>]) -> Result<Vec<u8>, MovieError> {
    let parsed: Vec<_> = names
        .iter()
        .zip(blobs)
        .map(|(n, b)| png_chunks(&n.display().to_string(), b))
        .collect::<Result<_, _>>()?;
    let mut total_frames = 0u32;
    let mut ihdr: Option<&[u8]> = None;
    for (name, chunks) in names.iter().zip(&parsed) {
        let actl = chunks
            .iter()
            .find(|c| &c.0 == b"acTL")
            .ok_or_else(|| part(format!("{}: not an animated PNG (no acTL)", name.display())))?;
        if actl.1.len() != 8 {
            return Err(part(format!("{}: acTL must hold 8 bytes", name.display())));
        }
        total_frames += u32::from_be_bytes([actl.1[0], actl.1[1], actl.1[2], actl.1[3]]);
        let h = chunks.first().filter(|c| &c.0 == b"IHDR").map(|c| c.1);
        match (ihdr, h) {
            (_, None) => {
                return Err(part(format!(
                    "{}: IHDR is not the first chunk",
                    name.display()
                )));
            }
            (None, Some(h)) => ihdr = Some(h),
            (Some(a), Some(b)) if a != b => {
                return Err(part(format!(
                    "{}: its IHDR (size or colour type) differs from the first part's",
                    name.display()
                )));
            }
            _ => {}
        }
    }
    let mut out = Vec::new();
    let mut join = ApngJoin::new(total_frames);
    for (name, b) in names.iter().zip(blobs) {
        join.push(&name.display().to_string(), b, &mut out)?;
    }
    join.finish(&mut out)?;
    Ok(out)
}

/// The APNG join of [`join_apng`] one part at a time, written as it goes, for a movie of
/// `total_frames` frames known in advance (acTL comes first).
#[derive(Debug)]
pub struct ApngJoin {
    total_frames: u32,
    /// The first part's IHDR, once written.
    ihdr: Option<Vec<u8>>,
    /// Next fcTL/fdAT sequence number.
    seq: u32,
    /// Frames (fcTL chunks) written.
    frames: u32,
}

impl ApngJoin {
    /// A join whose acTL will count `total_frames`.
    pub fn new(total_frames: u32) -> Self {
        Self {
            total_frames,
            ihdr: None,
            seq: 0,
            frames: 0,
        }
    }

    /// Append the part `bytes` (named `name` in errors): the chunks before its first fcTL the
    /// first time (acTL's count set to the total), then its frames renumbered.
    pub fn push(
        &mut self,
        name: &str,
        bytes: &[u8],
        out: &mut impl Write,
    ) -> Result<(), MovieError> {
        let chunks = png_chunks(name, bytes)?;
        let mut buf = Vec::new();
        let h = chunks.first().filter(|c| &c.0 == b"IHDR").map(|c| c.1);
        match (&self.ihdr, h) {
            (_, None) => return Err(part(format!("{name}: IHDR is not the first chunk"))),
            (None, Some(h)) => {
                self.ihdr = Some(h.to_vec());
                buf.extend_from_slice(&PNG_SIGNATURE);
                for (kind, data) in chunks.iter().take_while(|c| &c.0 != b"fcTL") {
                    if kind == b"acTL" {
                        if data.len() != 8 {
                            return Err(part(format!("{name}: acTL must hold 8 bytes")));
                        }
                        let mut d = data.to_vec();
                        d[..4].copy_from_slice(&self.total_frames.to_be_bytes());
                        put_chunk(&mut buf, kind, &d);
                    } else {
                        put_chunk(&mut buf, kind, data);
                    }
                }
            }
            (Some(a), Some(b)) if a[..] != *b => {
                return Err(part(format!(
                    "{name}: its IHDR (size or colour type) differs from the first part's"
                )));
            }
            _ => {}
        }
        for (kind, data) in chunks.iter().skip_while(|c| &c.0 != b"fcTL") {
            match kind {
                b"fcTL" | b"fdAT" => {
                    if data.len() < 4 {
                        return Err(part(format!(
                            "{name}: a {} chunk without a sequence number",
                            String::from_utf8_lossy(kind)
                        )));
                    }
                    if kind == b"fcTL" {
                        self.frames += 1;
                    }
                    let mut d = data.to_vec();
                    d[..4].copy_from_slice(&self.seq.to_be_bytes());
                    self.seq += 1;
                    put_chunk(&mut buf, kind, &d);
                }
                b"IDAT" if self.frames == 1 => put_chunk(&mut buf, kind, data),
                b"IDAT" => {
                    let mut d = self.seq.to_be_bytes().to_vec();
                    d.extend_from_slice(data);
                    self.seq += 1;
                    put_chunk(&mut buf, b"fdAT", &d);
                }
                b"IEND" => {}
                _ => put_chunk(&mut buf, kind, data),
            }
        }
        out.write_all(&buf)?;
        Ok(())
    }

    /// Check the frame count and write IEND.
    pub fn finish(self, out: &mut impl Write) -> Result<(), MovieError> {
        if self.frames != self.total_frames {
            return Err(part(format!(
                "the parts hold {} frames but their acTL chunks count {}",
                self.frames, self.total_frames
            )));
        }
        let mut buf = Vec::new();
        put_chunk(&mut buf, b"IEND", &[]);
        out.write_all(&buf)?;
        Ok(())
    }
}
