//! `animate --mpi`: the driver of a movie's frames round robin over the ranks
//! (`volume::distributed::frames`). Each rank renders its frames in order and encodes each as
//! the one-frame part `animate --frames f..f+1` would write
//! ([`crate::job::movie::MovieJob::frame_part`]); numbered PNGs are written by their rank to
//! temporaries, and each rank renames its frames into place only after every rank has rendered
//! all of its own (a rank that fails ends the job first, so no frame is replaced).
//! For a GIF, APNG or `.tek` movie rank 0 joins the parts in order with the join the single
//! process uses (`movie::MovieJoin`): the movie is byte for byte the single-process one.

use anyhow::Context;
use std::io::Write;
use volume::distributed::frames::{FramePart, round_robin};

use super::comm::Ranks;
use crate::job::movie::{EncodedFrame, MovieJob, Tracer, peak_memory_kib, tek_summary};
use crate::output::Destination;
use crate::output::group::FileGroup;

/// Run `tunnelvis animate --mpi` of the checked movie (its error agreed by the ranks).
pub fn run(plan: anyhow::Result<MovieJob>) -> anyhow::Result<()> {
    let ranks = Ranks::init()?;
    let plan = ranks.agree(plan)?;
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
    let mut tracer = Tracer::default();
    let mut frame_files = FileGroup::new();
    let received = round_robin::<anyhow::Error>(
        &ranks,
        plan.range.clone(),
        !plan.numbered_pngs(),
        &mut |n| {
            let frame = plan.render(&mut tracer, n)?;
            Ok(match plan.frame_part(n, &frame)? {
                EncodedFrame::Part(bytes, commands) => Some(FramePart { bytes, commands }),
                EncodedFrame::File(file) => {
                    frame_files.push(file);
                    None
                }
            })
        },
        &mut |n, from, part| {
            if let (Some(w), Some(join)) = (out.as_mut(), join.as_mut()) {
                let name = format!("frame {n} (rank {from})");
                join.push(&name, &part.bytes, part.commands, w)
                    .with_context(|| format!("cannot write {}", plan.out_path.display()))?;
            }
            Ok(())
        },
    )
    .unwrap_or_else(|e| ranks.fail(e));
    let finished = match (out, join) {
        (Some(mut w), Some(join)) => {
            join.finish(&mut w)
                .map_err(anyhow::Error::from)
                .and_then(|summary| {
                    w.flush()?;
                    w.finish()?;
                    Ok(summary)
                })
        }
        _ => Ok(None),
    };
    let summary = ranks.agree(finished)?;
    // every rank has rendered all its frames: now each renames its numbered PNGs into place
    ranks.agree(frame_files.commit())?;
    ranks.barrier();
    if root {
        let seconds = start.elapsed().as_secs_f64();
        let range = &plan.range;
        eprintln!(
            "animate: {} frames ({}..{} of {}) in {seconds:.2} s ({:.2} frames/s) → {}{}",
            range.len(),
            range.start,
            range.end,
            plan.total(),
            range.len() as f64 / seconds.max(1e-9),
            plan.out_path.display(),
            peak_memory_kib()
                .map(|k| format!("; peak memory {:.1} MiB (rank 0)", k as f64 / 1024.0))
                .unwrap_or_default()
        );
        eprintln!(
            "animate --mpi: {} ranks, frame f on rank (f − {}) mod {}; rank 0 received {received} bytes",
            ranks.size, range.start, ranks.size
        );
        if let Some(s) = summary {
            eprintln!("{}", tek_summary(s).line());
        }
    }
    Ok(())
}
