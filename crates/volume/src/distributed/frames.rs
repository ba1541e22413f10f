//! A movie's frames over the ranks, round robin: frame f of the rendered range A..B belongs to
//! rank (f − A) mod N ([`frame_owner`]: neighbouring frames, which cost about the same, go to
//! different ranks). Each rank renders and encodes its frames in order; rank 0 walks the frames
//! in order, taking its own and receiving the others' from their ranks, and hands each to the
//! movie's join. A rank holds at most one encoded frame, rank 0 one at a time (under MPI the
//! send is synchronous), so the movie is joined exactly as one process joins its own frames.

use std::ops::Range;

use super::comm::{Communicator, Tag};
use super::error::DistributedError;

/// The rank that renders frame `n` of a range starting at `first`, over `ranks` ranks.
pub fn frame_owner(first: usize, n: usize, ranks: usize) -> usize {
    (n - first) % ranks.max(1)
}

/// One encoded frame: the bytes of its one-frame movie part and, for a `.tek` part, its command
/// count.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FramePart {
    /// The part's bytes.
    pub bytes: Vec<u8>,
    /// Commands in a `.tek` part (0 otherwise).
    pub commands: u64,
}

impl FramePart {
    /// The wire form: the command count (u64, little-endian), then the bytes.
    fn encode(&self) -> Vec<u8> {
        let mut message = self.commands.to_le_bytes().to_vec();
        message.extend_from_slice(&self.bytes);
        message
    }

    fn decode(mut message: Vec<u8>) -> Option<Self> {
        let head: [u8; 8] = message.get(..8)?.try_into().ok()?;
        let bytes = message.split_off(8);
        Some(Self {
            bytes,
            commands: u64::from_le_bytes(head),
        })
    }
}

/// Render the frames `frames` round robin over the ranks of `comm`: `render(n)` renders and
/// encodes frame n on its owner (`None` when the frame wrote itself, e.g. a numbered PNG);
/// with `to_rank_0` every part goes to rank 0, where `deliver(n, owner, part)` gets the parts in
/// frame order. Returns the bytes rank 0 received (0 elsewhere). The first error of any
/// callback or message ends this rank's part of the run.
pub fn round_robin<E: From<DistributedError>>(
    comm: &dyn Communicator,
    frames: Range<usize>,
    to_rank_0: bool,
    render: &mut dyn FnMut(usize) -> Result<Option<FramePart>, E>,
    deliver: &mut dyn FnMut(usize, usize, FramePart) -> Result<(), E>,
) -> Result<u64, E> {
    let (rank, size) = (comm.rank(), comm.size());
    let root = rank == 0;
    let mut received = 0u64;
    for n in frames.clone() {
        let from = frame_owner(frames.start, n, size);
        let part = if from == rank {
            match render(n)? {
                Some(part) if !root => {
                    comm.send(0, Tag::Frame, &part.encode())
                        .map_err(DistributedError::from)?;
                    None
                }
                part => part,
            }
        } else if root && to_rank_0 {
            let message = comm
                .receive(from, Tag::Frame)
                .map_err(DistributedError::from)?;
            received += message.len() as u64;
            Some(FramePart::decode(message).ok_or_else(|| {
                DistributedError::Malformed(format!("frame {n} from rank {from}: empty message"))
            })?)
        } else {
            None
        };
        if let Some(part) = part {
            deliver(n, from, part)?;
        }
    }
    Ok(received)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::distributed::run_in_process;

    #[test]
    fn rank_0_gets_every_frame_in_order_from_its_owner() {
        for ranks in 1..=4 {
            let runs = run_in_process(ranks, |comm| {
                let mut delivered = Vec::new();
                let mut rendered = Vec::new();
                let received = round_robin::<DistributedError>(
                    &comm,
                    3..10,
                    true,
                    &mut |n| {
                        rendered.push(n);
                        Ok(Some(FramePart {
                            bytes: vec![n as u8; n],
                            commands: n as u64 * 10,
                        }))
                    },
                    &mut |n, from, part| {
                        delivered.push((n, from, part));
                        Ok(())
                    },
                )
                .unwrap();
                (rendered, delivered, received)
            });
            for (rank, (rendered, _, _)) in runs.iter().enumerate() {
                let want: Vec<usize> = (3..10).filter(|n| (n - 3) % ranks == rank).collect();
                assert_eq!(
                    rendered, &want,
                    "{ranks} ranks: rank {rank} renders its own"
                );
            }
            let (_, delivered, received) = &runs[0];
            assert_eq!(delivered.len(), 7);
            for (i, (n, from, part)) in delivered.iter().enumerate() {
                assert_eq!(*n, 3 + i);
                assert_eq!(*from, (n - 3) % ranks);
                assert_eq!(part.bytes, vec![*n as u8; *n]);
                assert_eq!(part.commands, *n as u64 * 10);
            }
            let remote: u64 = (3..10)
                .filter(|n| (n - 3) % ranks != 0)
                .map(|n| 8 + n as u64)
                .sum();
            assert_eq!(*received, remote);
            assert!(runs[1..].iter().all(|r| r.1.is_empty() && r.2 == 0));
        }
    }

    #[test]
    fn a_failing_rank_ends_the_run_with_an_error_everywhere() {
        let runs = run_in_process(3, |comm| {
            round_robin::<DistributedError>(
                &comm,
                0..6,
                true,
                &mut |n| {
                    if n == 4 {
                        Err(DistributedError::Malformed("frame 4 failed".into()))
                    } else {
                        Ok(Some(FramePart {
                            bytes: vec![1],
                            commands: 0,
                        }))
                    }
                },
                &mut |_, _, _| Ok(()),
            )
        });
        assert!(
            runs[1]
                .as_ref()
                .is_err_and(|e| e.to_string() == "frame 4 failed")
        );
        assert!(
            runs[0].is_err(),
            "rank 0 waits for frame 4 and learns that rank 1 ended"
        );
    }
}
