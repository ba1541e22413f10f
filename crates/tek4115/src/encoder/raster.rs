//! The commands for one screen row of a raster: RASTER WRITE or RUNLENGTH WRITE, by
//! [`RasterEncoding`](super::RasterEncoding).

use super::RasterEncoding;
use crate::command::Command;
use crate::params::{self, EncodeError};
use crate::pixel::{self, SCENE_BITS_PER_PIXEL, pack_pixels, runlength_code};

/// The RUNLENGTH WRITE codes of `(length, colour)` runs; a run the format cannot carry is an
/// error (never left out of the row).
pub(super) fn runlength_codes(
    runs: &[(u16, u8)],
    bpp: pixel::BitsPerPixel,
) -> Result<Vec<i16>, EncodeError> {
    runs.iter()
        .map(|&(len, c)| Ok(runlength_code(u32::from(len), c, bpp)?))
        .collect()
}

/// The commands for one screen row of pixel values (`pixel_size` = pixels per raster element,
/// used by the report's runlength scheme).
pub(super) fn row_commands(
    row: &[u8],
    pixel_size: u64,
    encoding: RasterEncoding,
) -> Result<Vec<Command>, EncodeError> {
    let bpp = SCENE_BITS_PER_PIXEL;
    let count = i16::try_from(row.len()).map_err(|_| EncodeError::ArrayTooLong(row.len()))?;
    let raster_write = || Command::RasterWrite {
        pixel_count: count,
        packed: pack_pixels(row, bpp),
    };
    let codes_of = |runs: &[(u16, u8)]| runlength_codes(runs, bpp);
    Ok(match encoding {
        RasterEncoding::RasterWrite => vec![raster_write()],
        RasterEncoding::Runlength {
            max_runs_per_command: None,
        } => vec![Command::RunlengthWrite(codes_of(&pixel::runs(row, bpp))?)],
        RasterEncoding::Runlength {
            max_runs_per_command: Some(n),
        } => {
            // one run per element: the row's pixels in pieces of `pixel_size`, each split at
            // the maximum run length (only matters for pixel_size > 127)
            let max = u64::from(pixel::max_run_length(bpp));
            let mut runs = Vec::new();
            for chunk in row.chunks(pixel_size.max(1) as usize) {
                let mut left = chunk.len() as u64;
                while left > 0 {
                    let l = left.min(max);
                    runs.push((l as u16, chunk[0]));
                    left -= l;
                }
            }
            codes_of(&runs)?
                .chunks(n.max(1))
                .map(|c| Command::RunlengthWrite(c.to_vec()))
                .collect()
        }
        RasterEncoding::Auto => {
            // sizes by arithmetic (ESC + 2 opcode bytes + parameters), build only the winner
            let codes = codes_of(&pixel::runs(row, bpp))?;
            let chars = pixel::packed_len(row.len(), bpp);
            let rl_len = 3
                + params::int_len(codes.len() as i16)
                + codes.iter().map(|&c| params::int_len(c)).sum::<usize>();
            let rp_len = 3 + params::int_len(count) + params::int_len(chars as i16) + chars;
            if rl_len <= rp_len {
                vec![Command::RunlengthWrite(codes)]
            } else {
                vec![raster_write()]
            }
        }
    })
}
