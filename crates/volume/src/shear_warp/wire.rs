//! The wire form of a [`ShearWarpPart`] (a rank's slab of a distributed shear-warp render), so
//! that parts rendered apart are composed by [`super::compose_parts`] to the same bits.
//!
//! Little-endian: `runs`, `samples`, the node count (u64 each); per node its run range
//! (u64 start, end), the image's width, height and changed rows (u64 start, end), then the
//! changed rows' pixels of ΣIᵣ, Iₜ, B, hit, T_in (f32 each, in that order; pixels outside the
//! changed rows are the identity and are not sent).

use super::ShearWarpPart;
use super::composite::RayImage;
use super::geometry::ShearGeometry;
use crate::bricks::FoldTree;
use crate::error::VolumeError;
use crate::rotated::RotatedOptions;
use crate::view::ViewGrid;
use formats::source::Dims;

/// Append the wire form of `part`.
pub fn encode_part(part: &ShearWarpPart, out: &mut Vec<u8>) {
    let height = part.nodes.first().map_or(0, |(_, i)| {
        i.reflected.len().checked_div(i.width).unwrap_or(0)
    });
    encode_part_rows(part, 0..height, out);
}

/// Append the wire form of `part` with its images cut to the rows `window` (a strip, sent
/// to the rank that composes it: its images are then [`RayImage::window`]s).
pub fn encode_part_rows(part: &ShearWarpPart, window: std::ops::Range<usize>, out: &mut Vec<u8>) {
    let put = |v: usize, out: &mut Vec<u8>| out.extend_from_slice(&(v as u64).to_le_bytes());
    put(part.runs, out);
    put(part.samples as usize, out);
    put(part.nodes.len(), out);
    for (node, image) in &part.nodes {
        let image = &image.window(window.clone());
        let range = node.range();
        let height = image.reflected.len().checked_div(image.width).unwrap_or(0);
        for v in [
            range.start,
            range.end,
            image.width,
            height,
            image.rows.start,
            image.rows.end,
        ] {
            put(v, out);
        }
        let pixels = image.rows.start * image.width..image.rows.end * image.width;
        for values in [
            &image.reflected,
            &image.transmitted,
            &image.returned,
            &image.hit,
            &image.hit_light,
        ] {
            for v in &values[pixels.clone()] {
                out.extend_from_slice(&v.to_le_bytes());
            }
        }
    }
}

/// Read a part of the view of `options` over a `dims` lattice from its wire form; a short, long
/// or inconsistent message (another view's runs or image size) is an error naming what is
/// wrong and at which byte.
pub fn decode_part(
    bytes: &[u8],
    dims: Dims,
    options: &RotatedOptions,
) -> Result<ShearWarpPart, VolumeError> {
    let grid = ViewGrid::new(dims, &options.view)?;
    let geometry = ShearGeometry::new(&grid);
    decode_part_sized(bytes, geometry.runs(), geometry.image)
}

/// Read a part of a view of `runs` runs whose images are `image` = [width, height] pixels (a
/// whole intermediate image, or a strip's window of it).
pub fn decode_part_sized(
    bytes: &[u8],
    runs_expected: usize,
    image_expected: [usize; 2],
) -> Result<ShearWarpPart, VolumeError> {
    let mut at = 0usize;
    let bad = |what: String| VolumeError::InvalidView(format!("shear-warp part: {what}"));
    let take = |n: usize, at: &mut usize| -> Result<&[u8], VolumeError> {
        let end = at
            .checked_add(n)
            .filter(|&e| e <= bytes.len())
            .ok_or_else(|| {
                bad(format!(
                    "message ends at byte {} before {n} more",
                    bytes.len()
                ))
            })?;
        let out = &bytes[*at..end];
        *at = end;
        Ok(out)
    };
    let word = |at: &mut usize| -> Result<usize, VolumeError> {
        let b = take(8, at)?;
        usize::try_from(u64::from_le_bytes(b.try_into().expect("8 bytes")))
            .map_err(|_| bad(format!("a count too large at byte {}", *at - 8)))
    };
    let runs = word(&mut at)?;
    if runs != runs_expected {
        return Err(bad(format!("{runs} runs for a view of {runs_expected}")));
    }
    let samples = word(&mut at)? as u64;
    let count = word(&mut at)?;
    let tree = FoldTree::new(runs);
    let mut nodes = Vec::new();
    for _ in 0..count {
        let start_byte = at;
        let [start, end, width, height, row_start, row_end] = [(); 6].map(|_| word(&mut at));
        let (start, end, width, height) = (start?, end?, width?, height?);
        let rows = row_start?..row_end?;
        let node = match tree.nodes_within(start..end).as_slice() {
            [n] if n.range() == (start..end) => *n,
            _ => {
                return Err(bad(format!(
                    "runs {start}..{end} at byte {start_byte} are no node of a {runs}-run fold"
                )));
            }
        };
        if [width, height] != image_expected || rows.start > rows.end || rows.end > height {
            return Err(bad(format!(
                "rows {rows:?} of a {width}×{height} image at byte {start_byte}"
            )));
        }
        let mut image = RayImage::identity(width, height);
        image.rows = rows.clone();
        let pixels = rows.start * width..rows.end * width;
        for values in [
            &mut image.reflected,
            &mut image.transmitted,
            &mut image.returned,
            &mut image.hit,
            &mut image.hit_light,
        ] {
            let raw = take(4 * pixels.len(), &mut at)?;
            for (v, b) in values[pixels.clone()].iter_mut().zip(raw.chunks_exact(4)) {
                *v = f32::from_le_bytes(b.try_into().expect("4 bytes"));
            }
        }
        nodes.push((node, image));
    }
    if at != bytes.len() {
        return Err(bad(format!(
            "{} bytes after the last node (at byte {at})",
            bytes.len() - at
        )));
    }
    Ok(ShearWarpPart {
        runs,
        nodes,
        samples,
    })
}
