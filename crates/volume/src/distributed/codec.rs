//! The wire forms of a distributed render's messages, all little-endian: a column's (R, T, B,
//! hit) ([`COLUMN_BYTES`]), a rotated ray's slab part (its runs, hit distance and crossings), a
//! composed ray ([`RAY_BYTES`]) and a rank's statistics ([`RankStats::BYTES`]). Every decoder
//! checks the length it is given and fails, never panics, on a short or long message.

use super::error::DistributedError;
use crate::particles::{ColumnSegment, SlabColumn};
use crate::rotated::{RayResult, SlabRay};

/// Bytes of one column on the wire: R, T, B (f64 each) and the hit depth (u32, `u32::MAX` for
/// none).
pub const COLUMN_BYTES: usize = 28;

/// The wire form of a hit-free column's depth.
const NO_HIT_WIRE: u32 = u32::MAX;

fn malformed(what: String) -> DistributedError {
    DistributedError::Malformed(what)
}

fn f64_at(bytes: &[u8], at: usize) -> f64 {
    let mut b = [0u8; 8];
    b.copy_from_slice(&bytes[at..at + 8]);
    f64::from_le_bytes(b)
}

/// Append `columns` in the wire form ([`COLUMN_BYTES`] each).
pub fn encode_columns(columns: &[SlabColumn], out: &mut Vec<u8>) {
    out.reserve(columns.len() * COLUMN_BYTES);
    for c in columns {
        out.extend_from_slice(&c.segment.reflected.to_le_bytes());
        out.extend_from_slice(&c.segment.transmitted.to_le_bytes());
        out.extend_from_slice(&c.segment.returned.to_le_bytes());
        out.extend_from_slice(&c.hit.unwrap_or(NO_HIT_WIRE).to_le_bytes());
    }
}

/// Read columns in the wire form; `bytes` must hold a whole number of them.
pub fn decode_columns(bytes: &[u8]) -> Result<Vec<SlabColumn>, DistributedError> {
    if !bytes.len().is_multiple_of(COLUMN_BYTES) {
        return Err(malformed(format!(
            "a column message of {} bytes is not a whole number of {COLUMN_BYTES}-byte columns",
            bytes.len()
        )));
    }
    Ok(bytes
        .chunks_exact(COLUMN_BYTES)
        .map(|c| {
            let hit = u32::from_le_bytes([c[24], c[25], c[26], c[27]]);
            SlabColumn {
                segment: ColumnSegment {
                    reflected: f64_at(c, 0),
                    transmitted: f64_at(c, 8),
                    returned: f64_at(c, 16),
                },
                hit: (hit != NO_HIT_WIRE).then_some(hit),
            }
        })
        .collect())
}

/// Bytes of a pixel's part on the wire besides its runs: the run count (u32), the hit distance
/// (f64, +∞ for none) and the cubes crossed in the slab (u64).
pub const PART_FIXED_BYTES: usize = 4 + 8 + 8;

/// Append the slab parts `parts` (one per pixel, in picture order) in the wire form: per pixel
/// the run count n (u32), n runs of [`COLUMN_BYTES`] each ([`encode_columns`]), the hit
/// distance (f64) and the cubes crossed (u64).
pub fn encode_parts(parts: &[SlabRay], out: &mut Vec<u8>) {
    out.reserve(
        parts
            .iter()
            .map(|p| PART_FIXED_BYTES + p.runs.len() * COLUMN_BYTES)
            .sum(),
    );
    for p in parts {
        out.extend_from_slice(&(p.runs.len() as u32).to_le_bytes());
        encode_columns(&p.runs, out);
        out.extend_from_slice(&p.hit.to_le_bytes());
        out.extend_from_slice(&p.crossings.to_le_bytes());
    }
}

/// Read `pixels` slab parts in the wire form of [`encode_parts`]; the bytes must hold exactly
/// them.
pub fn decode_parts(bytes: &[u8], pixels: usize) -> Result<Vec<SlabRay>, DistributedError> {
    let mut at = 0usize;
    let mut take = |n: usize| -> Result<&[u8], DistributedError> {
        let piece = bytes
            .get(at..at.saturating_add(n))
            .ok_or_else(|| malformed("a message of slab parts is cut short".into()))?;
        at += n;
        Ok(piece)
    };
    let mut out = Vec::with_capacity(pixels.min(bytes.len() / PART_FIXED_BYTES));
    for _ in 0..pixels {
        let count = u32::from_le_bytes(take(4)?.try_into().expect("4 bytes")) as usize;
        let runs = decode_columns(take(count.saturating_mul(COLUMN_BYTES))?)?;
        let hit = f64::from_le_bytes(take(8)?.try_into().expect("8 bytes"));
        let crossings = u64::from_le_bytes(take(8)?.try_into().expect("8 bytes"));
        out.push(SlabRay {
            runs,
            hit,
            crossings,
        });
    }
    if at != bytes.len() {
        return Err(malformed(format!(
            "a message of slab parts has {} bytes after its {pixels} pixels",
            bytes.len() - at
        )));
    }
    Ok(out)
}

/// Bytes of one composed ray result on the wire: ΣIᵣ, hit distance and surface light (f64).
pub const RAY_BYTES: usize = 24;

/// Append ray results in the wire form ([`RAY_BYTES`] each).
pub fn encode_rays(rays: &[RayResult], out: &mut Vec<u8>) {
    for r in rays {
        out.extend_from_slice(&r.reflected.to_le_bytes());
        out.extend_from_slice(&r.hit.to_le_bytes());
        out.extend_from_slice(&r.surface_light.to_le_bytes());
    }
}

/// Read ray results in the wire form; `bytes` must hold a whole number of them.
pub fn decode_rays(bytes: &[u8]) -> Result<Vec<RayResult>, DistributedError> {
    if !bytes.len().is_multiple_of(RAY_BYTES) {
        return Err(malformed(format!(
            "a ray message of {} bytes is not a whole number of {RAY_BYTES}-byte rays",
            bytes.len()
        )));
    }
    Ok(bytes
        .chunks_exact(RAY_BYTES)
        .map(|c| RayResult {
            reflected: f64_at(c, 0),
            hit: f64_at(c, 8),
            surface_light: f64_at(c, 16),
        })
        .collect())
}

/// What one rank did, sent to rank 0 with its composed strip (each path fills the counters that
/// apply to it).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct RankStats {
    /// Planes of the volume this rank read.
    pub planes_read: u64,
    /// Fold-tree nodes this rank rendered (axis-aligned views along z).
    pub nodes: u64,
    /// Cubes of the serial march in this rank's composed strip (rotated views).
    pub samples: u64,
    /// Bytes this rank sent in the exchange.
    pub bytes_sent: u64,
    /// Seconds reading and rendering (or marching).
    pub render_seconds: f64,
    /// Seconds of the exchange and the strip's composition.
    pub exchange_seconds: f64,
}

impl RankStats {
    /// Bytes of the wire form.
    pub const BYTES: usize = 48;

    /// Append the wire form ([`Self::BYTES`]).
    pub fn encode(&self, out: &mut Vec<u8>) {
        for w in [self.planes_read, self.nodes, self.samples, self.bytes_sent] {
            out.extend_from_slice(&w.to_le_bytes());
        }
        out.extend_from_slice(&self.render_seconds.to_le_bytes());
        out.extend_from_slice(&self.exchange_seconds.to_le_bytes());
    }

    /// Read the wire form from the start of `b`.
    pub fn decode(b: &[u8]) -> Result<Self, DistributedError> {
        if b.len() < Self::BYTES {
            return Err(malformed("a rank's statistics are cut short".into()));
        }
        let word = |i: usize| {
            let mut w = [0u8; 8];
            w.copy_from_slice(&b[i * 8..i * 8 + 8]);
            w
        };
        Ok(Self {
            planes_read: u64::from_le_bytes(word(0)),
            nodes: u64::from_le_bytes(word(1)),
            samples: u64::from_le_bytes(word(2)),
            bytes_sent: u64::from_le_bytes(word(3)),
            render_seconds: f64::from_le_bytes(word(4)),
            exchange_seconds: f64::from_le_bytes(word(5)),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn columns_round_trip_through_the_wire_form() {
        let columns = vec![
            SlabColumn::IDENTITY,
            SlabColumn {
                segment: ColumnSegment {
                    reflected: 0.123_456_789_012_345_6,
                    transmitted: 1e-300,
                    returned: 0.5,
                },
                hit: Some(0),
            },
            SlabColumn {
                segment: ColumnSegment {
                    reflected: f64::MIN_POSITIVE,
                    transmitted: 0.999,
                    returned: 1.0,
                },
                hit: Some(4_000_000_000),
            },
        ];
        let mut bytes = Vec::new();
        encode_columns(&columns, &mut bytes);
        assert_eq!(bytes.len(), columns.len() * COLUMN_BYTES);
        assert_eq!(decode_columns(&bytes).unwrap(), columns);
        assert!(decode_columns(&bytes[1..]).is_err());
    }

    #[test]
    fn parts_rays_and_stats_round_trip_through_the_wire_form() {
        let parts = vec![
            SlabRay::MISSED,
            SlabRay {
                runs: vec![
                    SlabColumn::IDENTITY,
                    SlabColumn {
                        segment: ColumnSegment {
                            reflected: 0.25,
                            transmitted: 1e-300,
                            returned: 0.5,
                        },
                        hit: Some(0),
                    },
                ],
                hit: 12.375,
                crossings: 77,
            },
        ];
        let mut bytes = Vec::new();
        encode_parts(&parts, &mut bytes);
        assert_eq!(bytes.len(), 2 * PART_FIXED_BYTES + 2 * COLUMN_BYTES);
        assert_eq!(decode_parts(&bytes, 2).unwrap(), parts);
        assert!(decode_parts(&bytes[..bytes.len() - 1], 2).is_err());
        assert!(decode_parts(&bytes, 1).is_err());
        // a run count far beyond the message is an error, not an allocation
        let mut huge = u32::MAX.to_le_bytes().to_vec();
        huge.extend_from_slice(&[0; 16]);
        assert!(decode_parts(&huge, 1).is_err());
        let rays = vec![
            RayResult::EMPTY,
            RayResult {
                reflected: 0.1,
                hit: 3.5,
                surface_light: 0.7,
            },
        ];
        let mut bytes = Vec::new();
        encode_rays(&rays, &mut bytes);
        assert_eq!(decode_rays(&bytes).unwrap(), rays);
        assert!(decode_rays(&bytes[1..]).is_err());
        let stats = RankStats {
            planes_read: 64,
            nodes: 3,
            samples: 1 << 40,
            bytes_sent: 12345,
            render_seconds: 0.25,
            exchange_seconds: 1e-3,
        };
        let mut bytes = Vec::new();
        stats.encode(&mut bytes);
        assert_eq!(bytes.len(), RankStats::BYTES);
        assert_eq!(RankStats::decode(&bytes).unwrap(), stats);
        assert!(RankStats::decode(&bytes[..47]).is_err());
    }
}
