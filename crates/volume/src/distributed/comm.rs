//! The communicator a distributed render talks through: ranks 0 … size − 1 sending byte
//! messages to each other, matched by sender and [`Tag`]. An MPI job implements it (the CLI's
//! `mpi` feature, over rsmpi), and so does [`super::InProcess`] (threads of one process), which
//! the exactness tests use.

/// What a message carries: one tag per kind of message, so no message of one phase matches a
/// receive of another.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Tag {
    /// An encoded movie frame, to rank 0.
    Frame,
    /// A picture strip of fold-tree node values, to the strip's owner.
    Strip,
    /// A composed strip (with the rank's statistics), to rank 0.
    Gather,
    /// A picture strip of rotated-view ray parts (runs per slab), to the strip's owner.
    RayParts,
    /// A strip of a shear-warp slab's intermediate images, to the strip's owner.
    SlabImages,
}

impl Tag {
    /// The tag's number on the wire (MPI tags are non-negative `int`s).
    pub fn number(self) -> i32 {
        match self {
            Self::Frame => 1,
            Self::Strip => 2,
            Self::Gather => 3,
            Self::RayParts => 4,
            Self::SlabImages => 5,
        }
    }
}

/// A message that could not be delivered (a rank of an in-process job ended early).
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("rank {rank}: {what}")]
pub struct CommError {
    /// The rank that failed to send or receive.
    pub rank: usize,
    /// What went wrong.
    pub what: String,
}

/// Byte messages between the ranks of a job.
pub trait Communicator {
    /// This rank, 0 … size − 1.
    fn rank(&self) -> usize;
    /// Ranks in the job.
    fn size(&self) -> usize;
    /// Send `bytes` to rank `to` with `tag`.
    fn send(&self, to: usize, tag: Tag, bytes: &[u8]) -> Result<(), CommError>;
    /// Receive the next message rank `from` sent with `tag` (messages of one sender and tag
    /// arrive in the order they were sent).
    fn receive(&self, from: usize, tag: Tag) -> Result<Vec<u8>, CommError>;

    /// Swap messages with `partner` (both call it): the lower rank sends first, the higher
    /// receives first, so two blocking sends never wait for each other.
    fn exchange(&self, partner: usize, tag: Tag, bytes: &[u8]) -> Result<Vec<u8>, CommError> {
        if self.rank() < partner {
            self.send(partner, tag, bytes)?;
            self.receive(partner, tag)
        } else {
            let got = self.receive(partner, tag)?;
            self.send(partner, tag, bytes)?;
            Ok(got)
        }
    }
}
