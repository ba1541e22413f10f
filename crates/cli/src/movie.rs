//! Joining movie parts written by `animate --frames A..B` (report Ch. 5.3, split across
//! machines) into the file one whole run writes, byte for byte.
//!
//! * GIF (89a): every part is header + logical screen + global palette + loop extension,
//!   then its frames (graphic control extension, image descriptor, LZW data), then the trailer
//!   0x3B. The parts' headers must be identical; the movie is the first header, every part's
//!   frames in order, one trailer.
//! * APNG: every part is IHDR, acTL, then per frame fcTL + IDAT (its first frame) or fcTL +
//!   fdAT, then IEND. The movie keeps the first part's chunks before its first fcTL with acTL's
//!   frame count set to the total, renumbers every fcTL/fdAT sequence number from 0, turns each
//!   later part's IDAT into fdAT (the same zlib stream behind a sequence number), recomputes
//!   the CRCs and ends with IEND — exactly what the png writer emits for the whole sequence.
//! * `.tek`: the per-frame streams each start with PAGE, so the parts concatenate.

use anyhow::{Context, bail};
use std::io::Write;
use std::path::PathBuf;

/// Split a GIF into (header through the loop extension, frame blocks), checking its structure.
fn gif_parts(name: &str, b: &[u8]) -> anyhow::Result<(usize, usize)> {
    let bad = |at: usize, what: &str| anyhow::anyhow!("{name}: byte offset {at}: {what}");
    if b.len() < 13 || &b[..6] != b"GIF89a" && &b[..6] != b"GIF87a" {
        bail!("{name}: not a GIF (expected GIF89a at byte 0)");
    }
    let packed = b[10];
    let mut pos = 13;
    if packed & 0x80 != 0 {
        pos += 3 * (1usize << ((packed & 7) + 1));
    }
    let skip_sub_blocks = |mut p: usize| -> anyhow::Result<usize> {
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
pub fn join_gif(names: &[PathBuf], blobs: &[Vec<u8>]) -> anyhow::Result<Vec<u8>> {
    let mut out = Vec::new();
    let mut join = GifJoin::default();
    for (name, b) in names.iter().zip(blobs) {
        join.push(&name.display().to_string(), b, &mut out)?;
    }
    join.finish(&mut out)?;
    Ok(out)
}

/// The GIF join of [`join_gif`] one part at a time, written as it goes (`animate --mpi`: rank 0
/// receives the frames in order and never holds more than one).
#[derive(Debug, Default)]
pub struct GifJoin {
    /// The first part's header (through the loop extension), once written.
    header: Option<Vec<u8>>,
}

impl GifJoin {
    /// Append the part `bytes` (named `name` in errors): its header the first time, then its
    /// frames.
    pub fn push(&mut self, name: &str, bytes: &[u8], out: &mut impl Write) -> anyhow::Result<()> {
        let (start, end) = gif_parts(name, bytes)?;
        match &self.header {
            None => {
                out.write_all(&bytes[..start])?;
                self.header = Some(bytes[..start].to_vec());
            }
            Some(h) if h[..] != bytes[..start] => bail!(
                "{name}: its GIF header (size, palette or loop) differs from the first part's"
            ),
            Some(_) => {}
        }
        out.write_all(&bytes[start..end])?;
        Ok(())
    }

    /// Write the trailer.
    pub fn finish(self, out: &mut impl Write) -> anyhow::Result<()> {
        out.write_all(&[0x3B])?;
        Ok(())
    }
}

const PNG_SIGNATURE: [u8; 8] = [0x89, b'P', b'N', b'G', 0x0D, 0x0A, 0x1A, 0x0A];

/// (type, data) of every chunk, CRCs checked.
fn png_chunks<'a>(name: &str, b: &'a [u8]) -> anyhow::Result<Vec<([u8; 4], &'a [u8])>> {
    if b.len() < 8 || b[..8] != PNG_SIGNATURE {
        bail!("{name}: not a PNG (no signature at byte 0)");
    }
    let mut pos = 8;
    let mut out = Vec::new();
    while pos < b.len() {
        let head = b
            .get(pos..pos + 8)
            .with_context(|| format!("{name}: byte offset {pos}: chunk header cut short"))?;
        let len = u32::from_be_bytes([head[0], head[1], head[2], head[3]]) as usize;
        let kind = [head[4], head[5], head[6], head[7]];
        let data = b
            .get(pos + 8..pos + 8 + len)
            .with_context(|| format!("{name}: byte offset {pos}: chunk data cut short"))?;
        let crc = b
            .get(pos + 8 + len..pos + 12 + len)
            .with_context(|| format!("{name}: byte offset {pos}: chunk CRC cut short"))?;
        let mut h = crc32fast::Hasher::new();
        h.update(&kind);
        h.update(data);
        if h.finalize().to_be_bytes() != crc {
            bail!(
                "{name}: byte offset {pos}: CRC mismatch in chunk {:?}",
                String::from_utf8_lossy(&kind)
            );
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
pub fn join_apng(names: &[PathBuf], blobs: &[Vec<u8>]) -> anyhow::Result<Vec<u8>> {
    let parsed: Vec<_> = names
        .iter()
        .zip(blobs)
        .map(|(n, b)| png_chunks(&n.display().to_string(), b))
        .collect::<anyhow::Result<_>>()?;
    let mut total_frames = 0u32;
    let mut ihdr: Option<&[u8]> = None;
    for (name, chunks) in names.iter().zip(&parsed) {
        let actl = chunks
            .iter()
            .find(|c| &c.0 == b"acTL")
            .with_context(|| format!("{}: not an animated PNG (no acTL)", name.display()))?;
        if actl.1.len() != 8 {
            bail!("{}: acTL must hold 8 bytes", name.display());
        }
        total_frames += u32::from_be_bytes([actl.1[0], actl.1[1], actl.1[2], actl.1[3]]);
        let h = chunks.first().filter(|c| &c.0 == b"IHDR").map(|c| c.1);
        match (ihdr, h) {
            (_, None) => bail!("{}: IHDR is not the first chunk", name.display()),
            (None, Some(h)) => ihdr = Some(h),
            (Some(a), Some(b)) if a != b => {
                bail!(
                    "{}: its IHDR (size or colour type) differs from the first part's",
                    name.display()
                )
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
    pub fn push(&mut self, name: &str, bytes: &[u8], out: &mut impl Write) -> anyhow::Result<()> {
        let chunks = png_chunks(name, bytes)?;
        let mut buf = Vec::new();
        let h = chunks.first().filter(|c| &c.0 == b"IHDR").map(|c| c.1);
        match (&self.ihdr, h) {
            (_, None) => bail!("{name}: IHDR is not the first chunk"),
            (None, Some(h)) => {
                self.ihdr = Some(h.to_vec());
                buf.extend_from_slice(&PNG_SIGNATURE);
                for (kind, data) in chunks.iter().take_while(|c| &c.0 != b"fcTL") {
                    if kind == b"acTL" {
                        if data.len() != 8 {
                            bail!("{name}: acTL must hold 8 bytes");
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
                bail!("{name}: its IHDR (size or colour type) differs from the first part's")
            }
            _ => {}
        }
        for (kind, data) in chunks.iter().skip_while(|c| &c.0 != b"fcTL") {
            match kind {
                b"fcTL" | b"fdAT" => {
                    if data.len() < 4 {
                        bail!(
                            "{name}: a {} chunk without a sequence number",
                            String::from_utf8_lossy(kind)
                        );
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
    pub fn finish(self, out: &mut impl Write) -> anyhow::Result<()> {
        if self.frames != self.total_frames {
            bail!(
                "the parts hold {} frames but their acTL chunks count {}",
                self.frames,
                self.total_frames
            );
        }
        let mut buf = Vec::new();
        put_chunk(&mut buf, b"IEND", &[]);
        out.write_all(&buf)?;
        Ok(())
    }
}

/// The movie one frame part at a time (the parts `animate::frame_part` makes, in order): a GIF,
/// an APNG of a known number of frames, or a `.tek` stream, whose parts concatenate. Both
/// `animate` and `animate --mpi` write their movies through it (`MoviePlan::join` makes it).
#[derive(Debug)]
pub enum MovieJoin {
    /// A GIF ([`GifJoin`]).
    Gif(GifJoin),
    /// An APNG ([`ApngJoin`]).
    Apng(ApngJoin),
    /// A `.tek` stream, with its running size and command count.
    Tek(crate::output::StreamSummary),
}

impl MovieJoin {
    /// Append the part `bytes` (named `name` in errors; `commands`: its `.tek` command count).
    pub fn push(
        &mut self,
        name: &str,
        bytes: &[u8],
        commands: u64,
        out: &mut impl Write,
    ) -> anyhow::Result<()> {
        match self {
            Self::Gif(j) => j.push(name, bytes, out),
            Self::Apng(j) => j.push(name, bytes, out),
            Self::Tek(summary) => {
                summary.bytes += bytes.len() as u64;
                summary.commands += commands;
                out.write_all(bytes).map_err(anyhow::Error::from)
            }
        }
    }

    /// End the movie: the GIF trailer or IEND; a `.tek` stream returns its summary.
    pub fn finish(
        self,
        out: &mut impl Write,
    ) -> anyhow::Result<Option<crate::output::StreamSummary>> {
        match self {
            Self::Gif(j) => j.finish(out).map(|()| None),
            Self::Apng(j) => j.finish(out).map(|()| None),
            Self::Tek(summary) => Ok(Some(summary)),
        }
    }
}
