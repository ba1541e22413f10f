//! The last phase of a distributed render: every rank sends its statistics and its part of the
//! picture to rank 0, which joins the parts in rank order.

use std::time::Instant;

use super::codec::RankStats;
use super::comm::{Communicator, Tag};
use super::error::DistributedError;

/// Everything rank 0 gathers: the ranks' parts joined in rank order, and the report.
#[derive(Debug, Clone, PartialEq)]
pub struct Gathered<T> {
    /// The parts of ranks 0, 1, … in order.
    pub parts: Vec<T>,
    /// The ranks' statistics and what the gather cost.
    pub report: GatherReport,
}

/// The ranks' statistics, the bytes rank 0 received and the seconds the gather took.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct GatherReport {
    /// Each rank's statistics, in rank order.
    pub stats: Vec<RankStats>,
    /// Bytes rank 0 received.
    pub bytes: u64,
    /// Seconds the gather took on rank 0.
    pub seconds: f64,
}

impl GatherReport {
    /// The largest value of `f` over the ranks (the slowest rank's time, the most planes …).
    pub fn max(&self, f: impl Fn(&RankStats) -> f64) -> f64 {
        self.stats.iter().map(f).fold(0.0, f64::max)
    }
}

/// Reads the part of rank `r` from its wire form.
pub type DecodePart<'a, T> = dyn Fn(&[u8], usize) -> Result<Vec<T>, DistributedError> + 'a;

/// How a part goes on the wire: its items' size and its encoder and decoder (the decoder gets
/// the sending rank, to check what it must).
pub struct PartCodec<'a, T> {
    /// Bytes of one item on the wire (a capacity hint).
    pub item_bytes: usize,
    /// Append the part's wire form.
    pub encode: &'a (dyn Fn(&[T], &mut Vec<u8>) + 'a),
    /// Read the part of rank `r` from its wire form.
    pub decode: &'a DecodePart<'a, T>,
}

/// Send this rank's statistics and part to rank 0. Rank 0 gets the [`Gathered`] parts; every
/// other rank gets `None` once its message is sent. A malformed part is an error naming its
/// rank.
pub fn gather_on_rank_0<T: Clone>(
    comm: &dyn Communicator,
    stats: RankStats,
    part: Vec<T>,
    codec: &PartCodec<'_, T>,
) -> Result<Option<Gathered<T>>, DistributedError> {
    let start = Instant::now();
    if comm.rank() != 0 {
        let mut message = Vec::with_capacity(RankStats::BYTES + part.len() * codec.item_bytes);
        stats.encode(&mut message);
        (codec.encode)(&part, &mut message);
        comm.send(0, Tag::Gather, &message)?;
        return Ok(None);
    }
    let mut gathered = Gathered {
        parts: part,
        report: GatherReport {
            stats: vec![stats],
            bytes: 0,
            seconds: 0.0,
        },
    };
    for r in 1..comm.size() {
        let got = comm.receive(r, Tag::Gather)?;
        gathered.report.bytes += got.len() as u64;
        let (s, part) = (|| {
            let s = RankStats::decode(&got)?;
            Ok::<_, DistributedError>((s, (codec.decode)(&got[RankStats::BYTES..], r)?))
        })()
        .map_err(|e| e.within(format!("the part of rank {r}")))?;
        gathered.report.stats.push(s);
        gathered.parts.extend_from_slice(&part);
    }
    gathered.report.seconds = start.elapsed().as_secs_f64();
    Ok(Some(gathered))
}
