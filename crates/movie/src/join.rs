//! The movie one frame part at a time: a GIF, an APNG of a known number of frames, or a `.tek`
//! stream, whose parts (each frame's stream, beginning with PAGE) concatenate. A whole run, a
//! distributed run and the assembly of parts written separately all write their movies
//! through it, so all three give the same bytes.

use std::io::Write;
use std::path::PathBuf;

use crate::apng::{ApngJoin, join_apng};
use crate::error::MovieError;
use crate::gif::{GifJoin, join_gif};
use crate::kind::MovieKind;

/// The size of a `.tek` movie so far.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct TekTally {
    /// Bytes written.
    pub bytes: u64,
    /// Commands written.
    pub commands: u64,
}

/// A movie being joined from its frames' parts, in order.
#[derive(Debug)]
pub enum MovieJoin {
    /// A GIF ([`GifJoin`]).
    Gif(GifJoin),
    /// An APNG ([`ApngJoin`]).
    Apng(ApngJoin),
    /// A `.tek` stream, with its running size and command count.
    Tek(TekTally),
}

impl MovieJoin {
    /// The join of a movie of `kind` with `frames` frames; `None` for numbered PNGs, which each
    /// frame writes itself.
    pub fn new(kind: &MovieKind, frames: u32) -> Option<Self> {
        match kind {
            MovieKind::Gif => Some(Self::Gif(GifJoin::default())),
            MovieKind::Apng => Some(Self::Apng(ApngJoin::new(frames))),
            MovieKind::Tek => Some(Self::Tek(TekTally::default())),
            MovieKind::Pngs(_) => None,
        }
    }

    /// Append the part `bytes` (named `name` in errors; `commands`: its `.tek` command count).
    pub fn push(
        &mut self,
        name: &str,
        bytes: &[u8],
        commands: u64,
        out: &mut impl Write,
    ) -> Result<(), MovieError> {
        match self {
            Self::Gif(j) => j.push(name, bytes, out),
            Self::Apng(j) => j.push(name, bytes, out),
            Self::Tek(tally) => {
                tally.bytes += bytes.len() as u64;
                tally.commands += commands;
                Ok(out.write_all(bytes)?)
            }
        }
    }

    /// End the movie: the GIF trailer or IEND; a `.tek` stream returns its tally.
    pub fn finish(self, out: &mut impl Write) -> Result<Option<TekTally>, MovieError> {
        match self {
            Self::Gif(j) => j.finish(out).map(|()| None),
            Self::Apng(j) => j.finish(out).map(|()| None),
            Self::Tek(tally) => Ok(Some(tally)),
        }
    }
}

/// Join whole part files (`names` in errors, their bytes `blobs`, in movie order) into one
/// movie of `kind`, as the run that rendered every frame would have written it.
pub fn assemble(
    kind: &MovieKind,
    names: &[PathBuf],
    blobs: &[Vec<u8>],
) -> Result<Vec<u8>, MovieError> {
    match kind {
        MovieKind::Gif => join_gif(names, blobs),
        MovieKind::Apng => join_apng(names, blobs),
        MovieKind::Tek => Ok(blobs.concat()),
        MovieKind::Pngs(_) => Err(MovieError::Kind(
            "--assemble writes one movie (.gif, .png or .tek)".into(),
        )),
    }
}
