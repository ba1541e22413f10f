//! The MPI job as tunnelvis uses it: the world communicator as a
//! [`volume::distributed::Communicator`] (byte messages of any length between two ranks),
//! agreement on success before communication, and abort on a failure during it.

use anyhow::bail;
use mpi::topology::{Communicator, SimpleCommunicator};
use mpi::traits::{CommunicatorCollectives, Destination, Source};
use std::io::Write;
use volume::distributed::{CommError, Tag};

/// Largest piece of one message: MPI counts are C `int`, so a long byte message goes in pieces
/// of 1 GiB (well below 2³¹ − 1).
const MAX_PIECE: usize = 1 << 30;

/// This process's place in the job.
pub struct Ranks {
    /// Keeps MPI initialised; finalised when dropped.
    _universe: mpi::environment::Universe,
    world: SimpleCommunicator,
    /// This rank, 0 … size − 1.
    pub rank: usize,
    /// Ranks in the job.
    pub size: usize,
}

impl Ranks {
    /// Initialise MPI (funnelled threading: only the main thread calls MPI; rayon's workers
    /// render).
    pub fn init() -> anyhow::Result<Self> {
        let Some((universe, _)) = mpi::initialize_with_threading(mpi::Threading::Funneled) else {
            bail!("--mpi: MPI is already initialised in this process");
        };
        let world = universe.world();
        let (rank, size) = (world.rank() as usize, world.size() as usize);
        Ok(Self {
            _universe: universe,
            world,
            rank,
            size,
        })
    }

    /// Every rank learns whether every rank succeeded (a collective: all ranks call it at the
    /// same point). A rank's own error is returned as it is; if only others failed, the error
    /// names them (their messages are on their standard error).
    ///
    /// On failure every rank prints its error here, then waits for the others, and returns it
    /// marked [`Reported`](super::Reported) (so `main` does not print it again). mpirun ends
    /// the whole job when the first rank exits non-zero; with the barrier, no rank exits
    /// before every rank's message is written.
    pub fn agree<T>(&self, result: anyhow::Result<T>) -> anyhow::Result<T> {
        let ok = [u8::from(result.is_ok())];
        let mut all = vec![0u8; self.size];
        self.world.all_gather_into(&ok[..], &mut all[..]);
        let failed: Vec<usize> = (0..self.size).filter(|&r| all[r] == 0).collect();
        let error = match result {
            Err(e) => e.context(format!("rank {} of {}", self.rank, self.size)),
            Ok(_) if !failed.is_empty() => anyhow::anyhow!(
                "rank {}: stopping because rank(s) {failed:?} failed (see their errors)",
                self.rank
            ),
            Ok(v) => return Ok(v),
        };
        // one write of the whole line: mpirun merges the ranks' standard errors, and pieces
        // written separately interleave
        let line = format!("tunnelvis: error: {error:#}\n");
        let _ = std::io::stderr().write_all(line.as_bytes());
        self.world.barrier();
        Err(error.context(super::Reported))
    }

    /// Wait for every rank.
    pub fn barrier(&self) {
        self.world.barrier();
    }

    /// A failure while ranks talk to each other: say it and end the whole job (MPI_Abort), so
    /// no rank waits for a message that will never come. mpirun exits non-zero.
    pub fn fail(&self, e: anyhow::Error) -> ! {
        eprintln!(
            "tunnelvis: error: rank {} of {}: {e:#}",
            self.rank, self.size
        );
        self.world.abort(1)
    }
}

impl volume::distributed::Communicator for Ranks {
    fn rank(&self) -> usize {
        self.rank
    }

    fn size(&self) -> usize {
        self.size
    }

    /// Send `bytes` to rank `to`: its length, then the bytes in pieces. Synchronous: it returns
    /// when `to` has started receiving, so a fast sender never piles messages up at the
    /// receiver. (A failure of MPI itself aborts the job, so this never returns an error.)
    fn send(&self, to: usize, tag: Tag, bytes: &[u8]) -> Result<(), CommError> {
        let p = self.world.process_at_rank(to as i32);
        let tag = tag.number();
        p.synchronous_send_with_tag(&[bytes.len() as u64][..], tag);
        for piece in bytes.chunks(MAX_PIECE) {
            p.send_with_tag(piece, tag);
        }
        Ok(())
    }

    /// Receive what [`Self::send`] sent from rank `from` with `tag`.
    fn receive(&self, from: usize, tag: Tag) -> Result<Vec<u8>, CommError> {
        let p = self.world.process_at_rank(from as i32);
        let tag = tag.number();
        let (len, _) = p.receive_vec_with_tag::<u64>(tag);
        let len = len.first().copied().unwrap_or(0) as usize;
        let mut out = Vec::with_capacity(len);
        while out.len() < len {
            let (piece, _) = p.receive_vec_with_tag::<u8>(tag);
            out.extend_from_slice(&piece);
        }
        Ok(out)
    }
}
