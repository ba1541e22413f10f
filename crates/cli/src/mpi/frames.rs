//! `animate --mpi`: a movie's frames over the ranks (issue 14, deliverable 2).
//!
//! Frame f of the rendered range A..B belongs to rank (f − A) mod N (round robin: neighbouring
//! frames, which cost about the same, go to different ranks). Each rank renders its frames in
//! order and encodes each as the one-frame part `animate --frames f..f+1` would write
//! ([`crate::cmd::animate::frame_part`]); numbered PNGs (`frames/%04d.png`) are written by
//! their rank directly. For a GIF, APNG or `.tek` movie rank 0 walks the frames in order,
//! taking its own and receiving the others' from their ranks (a synchronous send: a rank holds
//! at most one encoded frame, rank 0 one at a time), and joins them with the streaming joins of
//! `animate --assemble` ([`crate::movie::MovieJoin`]: [`crate::movie::GifJoin`],
//! [`crate::movie::ApngJoin`], concatenation for `.tek`), as the single process does with its
//! own frames: the movie is byte for byte the single-process one.

use anyhow::Context;
use std::io::Write;

use super::comm::{Ranks, tag};
use crate::cmd::animate::{self, AnimateArgs, MoviePlan};
use crate::output::Destination;

/// The rank that renders frame `n`.
pub fn owner(plan: &MoviePlan, n: usize, ranks: usize) -> usize {
    (n - plan.range.start) % ranks
}

/// Run `tunnelvis animate --mpi`.
pub fn run(args: AnimateArgs) -> anyhow::Result<()> {
    if args.assemble {
        anyhow::bail!("--assemble joins part files on one machine: run it without --mpi");
    }
    let ranks = Ranks::init()?;
    let plan = ranks.agree(animate::plan(&args))?;
    let start = std::time::Instant::now();
    let root = ranks.rank == 0;
    // Rank 0 opens the movie before any frame is rendered (a bad -o fails at once, everywhere).
    let opened = if root && !plan.numbered_pngs() {
        Destination::from_arg(&plan.out_path).create().map(Some)
    } else {
        Ok(None)
    };
    let mut out = ranks.agree(opened)?;
    let mut join = plan.join();
    let mut received = 0u64;
    for n in plan.range.clone() {
        let from = owner(&plan, n, ranks.size);
        let part = if from == ranks.rank {
            let part = plan
                .render(&args, n)
                .and_then(|image| {
                    animate::frame_part(&plan.out_path, n, args.fps, &args.volume, &image)
                })
                .unwrap_or_else(|e| ranks.fail(e));
            match part {
                Some((bytes, commands)) if !root => {
                    // the .tek command count travels in front of the frame
                    let mut message = commands.to_le_bytes().to_vec();
                    message.extend_from_slice(&bytes);
                    ranks.send(0, tag::FRAME, &message);
                    None
                }
                part => part,
            }
        } else if root && !plan.numbered_pngs() {
            let mut message = ranks.receive(from, tag::FRAME);
            received += message.len() as u64;
            let head: [u8; 8] = message
                .get(..8)
                .and_then(|h| h.try_into().ok())
                .unwrap_or_else(|| {
                    ranks.fail(anyhow::anyhow!("frame {n} from rank {from}: empty message"))
                });
            let bytes = message.split_off(8);
            Some((bytes, u64::from_le_bytes(head)))
        } else {
            None
        };
        if let (Some((bytes, commands)), Some(w), Some(join)) = (part, out.as_mut(), join.as_mut())
        {
            let name = format!("frame {n} (rank {from})");
            join.push(&name, &bytes, commands, w)
                .with_context(|| format!("cannot write {}", plan.out_path.display()))
                .unwrap_or_else(|e| ranks.fail(e));
        }
    }
    let finished = match (out, join) {
        (Some(mut w), Some(join)) => join.finish(&mut w).and_then(|summary| {
            w.flush()?;
            w.finish()?;
            Ok(summary)
        }),
        _ => Ok(None),
    };
    let summary = ranks.agree(finished)?;
    ranks.barrier();
    if root {
        let seconds = start.elapsed().as_secs_f64();
        let range = &plan.range;
        eprintln!(
            "animate: {} frames ({}..{} of {}) in {seconds:.2} s ({:.2} frames/s) → {}{}",
            range.len(),
            range.start,
            range.end,
            plan.total,
            range.len() as f64 / seconds.max(1e-9),
            plan.out_path.display(),
            animate::peak_memory_kib()
                .map(|k| format!("; peak memory {:.1} MiB (rank 0)", k as f64 / 1024.0))
                .unwrap_or_default()
        );
        eprintln!(
            "animate --mpi: {} ranks, frame f on rank (f − {}) mod {}; rank 0 received {received} bytes",
            ranks.size, range.start, ranks.size
        );
        if let Some(s) = summary {
            eprintln!("{}", s.line());
        }
    }
    Ok(())
}
