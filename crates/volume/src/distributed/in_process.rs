//! A [`Communicator`] between threads of one process: every rank a thread, every ordered pair
//! of ranks a channel. Receives block until the message comes; a rank whose thread ended (a
//! failed rank) makes the receives waiting for it an error instead of a hang. Sends never block,
//! so what needs a synchronous send under MPI (a sender that runs ahead) costs memory here, not
//! a deadlock: it is for tests and one-machine runs of the distributed code paths.

use std::collections::VecDeque;
use std::sync::mpsc::{Receiver, Sender, channel};

use super::comm::{CommError, Communicator, Tag};

type Message = (Tag, Vec<u8>);

/// One rank of an in-process job ([`run_in_process`]).
pub struct InProcess {
    rank: usize,
    /// `to[r]`: the channel to rank r.
    to: Vec<Sender<Message>>,
    /// `from[r]`: the channel from rank r, and the messages already taken off it whose tag was
    /// not the one asked for.
    from: Vec<(Receiver<Message>, std::cell::RefCell<VecDeque<Message>>)>,
}

impl Communicator for InProcess {
    fn rank(&self) -> usize {
        self.rank
    }

    fn size(&self) -> usize {
        self.to.len()
    }

    fn send(&self, to: usize, tag: Tag, bytes: &[u8]) -> Result<(), CommError> {
        let channel = self
            .to
            .get(to)
            .ok_or_else(|| self.error(format!("no rank {to}")))?;
        channel
            .send((tag, bytes.to_vec()))
            .map_err(|_| self.error(format!("rank {to} ended before a {tag:?} message")))
    }

    fn receive(&self, from: usize, tag: Tag) -> Result<Vec<u8>, CommError> {
        let (channel, early) = self
            .from
            .get(from)
            .ok_or_else(|| self.error(format!("no rank {from}")))?;
        let mut early = early.borrow_mut();
        if let Some(i) = early.iter().position(|(t, _)| *t == tag) {
            return Ok(early.remove(i).map(|(_, b)| b).unwrap_or_default());
        }
        loop {
            let (t, bytes) = channel
                .recv()
                .map_err(|_| self.error(format!("rank {from} ended before its {tag:?} message")))?;
            if t == tag {
                return Ok(bytes);
            }
            early.push_back((t, bytes));
        }
    }
}

impl InProcess {
    fn error(&self, what: String) -> CommError {
        CommError {
            rank: self.rank,
            what,
        }
    }

    /// The ranks of a job of `size` ranks, each with its channels to the others.
    pub fn job(size: usize) -> Vec<InProcess> {
        // channel s → r: its sender goes to rank s (`to[r]`), its receiver to rank r (`from[s]`)
        let mut senders: Vec<Vec<Sender<Message>>> = (0..size).map(|_| Vec::new()).collect();
        let mut receivers: Vec<Vec<Receiver<Message>>> = (0..size).map(|_| Vec::new()).collect();
        for receiver in receivers.iter_mut() {
            for sender in senders.iter_mut() {
                let (tx, rx) = channel();
                sender.push(tx);
                receiver.push(rx);
            }
        }
        senders
            .into_iter()
            .zip(receivers)
            .enumerate()
            .map(|(rank, (to, from))| InProcess {
                rank,
                to,
                from: from
                    .into_iter()
                    .map(|rx| (rx, std::cell::RefCell::new(VecDeque::new())))
                    .collect(),
            })
            .collect()
    }
}

/// Run `work` on every rank of an in-process job of `size` ranks, each on its own thread, and
/// return what each rank returned, in rank order.
///
/// # Panics
/// When a rank's thread panics (the panic is passed on).
pub fn run_in_process<T: Send>(size: usize, work: impl Fn(InProcess) -> T + Sync) -> Vec<T> {
    let work = &work;
    std::thread::scope(|scope| {
        let handles: Vec<_> = InProcess::job(size)
            .into_iter()
            .map(|comm| scope.spawn(move || work(comm)))
            .collect();
        handles
            .into_iter()
            .map(|h| h.join().unwrap_or_else(|p| std::panic::resume_unwind(p)))
            .collect()
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn messages_match_by_sender_and_tag_in_order() {
        let got = run_in_process(3, |comm| {
            match comm.rank() {
                0 => {
                    // the strip arrives first but the gather is asked for first
                    let a = comm.receive(1, Tag::Gather).unwrap();
                    let b = comm.receive(1, Tag::Strip).unwrap();
                    let c = comm.receive(2, Tag::Gather).unwrap();
                    vec![a, b, c]
                }
                1 => {
                    comm.send(0, Tag::Strip, b"strip").unwrap();
                    comm.send(0, Tag::Gather, b"gather 1").unwrap();
                    Vec::new()
                }
                _ => {
                    comm.send(0, Tag::Gather, b"gather 2").unwrap();
                    Vec::new()
                }
            }
        });
        assert_eq!(
            got[0],
            vec![
                b"gather 1".to_vec(),
                b"strip".to_vec(),
                b"gather 2".to_vec()
            ]
        );
    }

    #[test]
    fn exchanges_pair_up_and_a_finished_rank_is_an_error_not_a_hang() {
        let got = run_in_process(2, |comm| {
            let partner = 1 - comm.rank();
            let swapped = comm
                .exchange(partner, Tag::Strip, &[comm.rank() as u8])
                .unwrap();
            (swapped, comm)
        });
        assert_eq!(got[0].0, vec![1]);
        assert_eq!(got[1].0, vec![0]);
        let mut ranks: Vec<InProcess> = got.into_iter().map(|(_, c)| c).collect();
        let survivor = ranks.remove(0);
        drop(ranks);
        let e = survivor.receive(1, Tag::Gather).unwrap_err();
        assert_eq!(e.rank, 0);
        assert!(e.what.contains("rank 1 ended"), "{e}");
    }
}
