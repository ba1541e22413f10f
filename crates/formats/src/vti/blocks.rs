//! VTK binary blocks: an uncompressed block is one header integer (its byte count) then the
//! bytes; a zlib block set is `[nblocks, block_size, last_block_size, csize₁ … csizeₙ]` then the
//! compressed blocks (`last_block_size = 0` means the last block is full). In base64 the header
//! and the data are separate base64 streams (what VTK writes); one joint stream is also read.

use super::xml::Parser;
use crate::error::FormatError;
use crate::samples::{Endian, ScalarType};
use base64::Engine;
use std::io::Read;

/// Deflate's largest expansion: a 258-byte match costs at least two bits, so one compressed byte
/// inflates to at most ≈ 1032 bytes (zlib technical details). Bounds what a block may reserve.
const MAX_DEFLATE_RATIO: usize = 1032;

/// How the binary blocks of a file are laid out (`<VTKFile byte_order header_type compressor>`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) struct BlockFormat {
    /// Byte order of the header words and the samples.
    pub(super) order: Endian,
    /// `header_type="UInt64"` (else UInt32).
    pub(super) header64: bool,
    /// `compressor="vtkZLibDataCompressor"`.
    pub(super) zlib: bool,
}

impl BlockFormat {
    fn header_size(&self) -> usize {
        if self.header64 { 8 } else { 4 }
    }
    fn header_word(&self, b: &[u8]) -> u64 {
        let word = if self.header64 {
            ScalarType::U64
        } else {
            ScalarType::U32
        };
        let mut a = [0u8; 8];
        let n = word.size().min(b.len());
        match self.order {
            Endian::Little => {
                a[..n].copy_from_slice(&b[..n]);
                u64::from_le_bytes(a)
            }
            Endian::Big => {
                a[8 - n..].copy_from_slice(&b[..n]);
                u64::from_be_bytes(a)
            }
        }
    }
}

/// Base64 without whitespace.
fn b64(p: &Parser, at: usize, s: &[u8]) -> Result<Vec<u8>, FormatError> {
    base64::engine::general_purpose::STANDARD
        .decode(s)
        .map_err(|e| p.err(at, format!("invalid base64: {e}")))
}

pub(super) fn strip_ws(s: &[u8]) -> Vec<u8> {
    s.iter()
        .copied()
        .filter(|c| !c.is_ascii_whitespace())
        .collect()
}

/// Parse a (header, data) block from raw bytes; returns the uncompressed data.
pub(super) fn decode_raw_block(
    p: &Parser,
    f: &BlockFormat,
    at: usize,
    b: &[u8],
    need: usize,
) -> Result<Vec<u8>, FormatError> {
    let h = f.header_size();
    let word = |i: usize| -> Result<u64, FormatError> {
        b.get(i * h..(i + 1) * h)
            .map(|s| f.header_word(s))
            .ok_or_else(|| p.err(at, "binary block header is truncated"))
    };
    if !f.zlib {
        let n = word(0)? as usize;
        let data = b
            .get(h..h.saturating_add(n))
            .ok_or_else(|| p.err(at, format!("block says {n} bytes, but the file ends first")))?;
        return Ok(data.to_vec());
    }
    let nblocks = word(0)? as usize;
    let block = word(1)? as usize;
    let last = word(2)? as usize;
    if nblocks > b.len() / h {
        return Err(p.err(at, format!("block header claims {nblocks} blocks")));
    }
    let mut sizes = Vec::with_capacity(nblocks);
    for i in 0..nblocks {
        sizes.push(word(3 + i)? as usize);
    }
    let pos = ((3 + nblocks) * h).min(b.len());
    decompress_blocks(p, at, &b[pos..], &sizes, block, last, need)
}

fn decompress_blocks(
    p: &Parser,
    at: usize,
    data: &[u8],
    sizes: &[usize],
    block: usize,
    last: usize,
    need: usize,
) -> Result<Vec<u8>, FormatError> {
    let total_expected = if sizes.is_empty() {
        0
    } else {
        block
            .saturating_mul(sizes.len() - 1)
            .saturating_add(if last == 0 { block } else { last })
    };
    if total_expected < need {
        return Err(p.err(
            at,
            format!("compressed blocks hold {total_expected} bytes, the array needs {need}"),
        ));
    }
    // Reserve no more than the compressed bytes can inflate to.
    let mut out = Vec::with_capacity(need.min(data.len().saturating_mul(MAX_DEFLATE_RATIO)));
    let mut pos = 0usize;
    for (n, &cs) in sizes.iter().enumerate() {
        let chunk = data.get(pos..pos.saturating_add(cs)).ok_or_else(|| {
            p.err(
                at,
                format!("compressed block {n} ({cs} bytes) runs past the end of the data"),
            )
        })?;
        pos += cs;
        let expect = if n + 1 == sizes.len() && last != 0 {
            last
        } else {
            block
        };
        let before = out.len();
        flate2::read::ZlibDecoder::new(chunk)
            .take(expect as u64 + 1)
            .read_to_end(&mut out)
            .map_err(|e| p.err(at, format!("zlib block {n}: {e}")))?;
        if out.len() - before != expect {
            return Err(p.err(
                at,
                format!(
                    "zlib block {n} inflates to {} bytes, expected {expect}",
                    out.len() - before
                ),
            ));
        }
        if out.len() >= need {
            break;
        }
    }
    Ok(out)
}

/// Base64 block: header and data as separate streams (VTK), or one joint stream.
pub(super) fn decode_base64_block(
    p: &Parser,
    f: &BlockFormat,
    at: usize,
    text: &[u8],
    need: usize,
) -> Result<Vec<u8>, FormatError> {
    let h = f.header_size();
    let chars = |bytes: usize| bytes.div_ceil(3) * 4;
    // Separate streams: decode the header's own base64 first.
    let separate = || -> Result<Vec<u8>, FormatError> {
        let first = text.get(..chars(3 * h).min(text.len())).unwrap_or(&[]);
        let words = if f.zlib {
            let head = b64(p, at, first)?;
            if head.len() < 3 * h {
                return Err(p.err(at, "binary block header is truncated"));
            }
            let nb = f.header_word(&head[..h]) as usize;
            if nb > text.len() {
                return Err(p.err(at, format!("block header claims {nb} blocks")));
            }
            3 + nb
        } else {
            1
        };
        let hl = chars(words * h);
        let head = b64(
            p,
            at,
            text.get(..hl)
                .ok_or_else(|| p.err(at, "binary block header is truncated"))?,
        )?;
        if head.len() < words * h {
            return Err(p.err(at, "binary block header is truncated"));
        }
        let body = b64(p, at, &text[hl..])?;
        if f.zlib {
            let nb = f.header_word(&head[..h]) as usize;
            let block = f.header_word(&head[h..2 * h]) as usize;
            let last = f.header_word(&head[2 * h..3 * h]) as usize;
            let sizes: Vec<usize> = (0..nb)
                .map(|i| f.header_word(&head[(3 + i) * h..(4 + i) * h]) as usize)
                .collect();
            decompress_blocks(p, at, &body, &sizes, block, last, need)
        } else {
            let n = f.header_word(&head[..h]) as usize;
            body.get(..n).map(|d| d.to_vec()).ok_or_else(|| {
                p.err(
                    at,
                    format!("block says {n} bytes, but only {} follow", body.len()),
                )
            })
        }
    };
    match separate() {
        Ok(v) if v.len() >= need => Ok(v),
        first_try => {
            // One joint stream.
            match b64(p, at, text).and_then(|all| decode_raw_block(p, f, at, &all, need)) {
                Ok(v) if v.len() >= need => Ok(v),
                Ok(v) => Err(p.err(at, format!("{} bytes of data, expected {need}", v.len()))),
                Err(e) => Err(first_try.err().unwrap_or(e)),
            }
        }
    }
}
