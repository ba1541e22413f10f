//! Every file the CLI writes goes through this module, so that no output is ever lost or left
//! half-written:
//!
//! - [`atomic::AtomicFile`] writes to a temporary file in the destination's folder and renames it into
//!   place only after every byte was written and flushed ([`atomic::AtomicFile::commit`]; synced
//!   to disk first when [`atomic::SYNC_ENV`] asks for it, see [`atomic::sync_requested`]). A kill, a full disk or
//!   an error mid-way leaves the previous file untouched (the temporary file is removed on
//!   drop).
//! - [`Destination`] is what `-o` names: a path, or `-` for standard output (written directly,
//!   never renamed: for `tunnelvis … -o - | tunnelvis send -`); or, for `.tek` writers,
//!   `--port PATH` (send while rendering, through [`wire::Sender`] with the serial flags of
//!   [`crate::flags::serial::SerialArgs`]). A line failure is a [`LineFailure`]: exit code 3,
//!   "resumable".
//! - [`check_output`] validates the path, its extension and its folder *before* long work starts.
//! - [`write_png`] encodes a PNG through a checked writer (the `image` crate's `save` does not
//!   surface a failing final flush).
//! - [`StreamSummary`] is the one summary line every `.tek` writer prints: bytes, commands and the
//!   time on a serial line at 9600 and 38400 baud (bytes × 10 / baud: 8 data bits plus start and
//!   stop bit).
//!
//! | file | idea |
//! |---|---|
//! | [`atomic`] | [`atomic::AtomicFile`]: temporary file + rename, optional sync ([`atomic::SYNC_ENV`]) |
//! | [`destination`] | [`Destination`], [`destination::OutputWriter`], [`write_with`], [`check_output`] |
//! | [`group`] | [`group::FileGroup`]: a multi-file output, checked before work, renamed only when every part is complete |
//! | [`inputs`] | inputs read by the CLI are regular files ([`inputs::read_file`]); an output never overwrites an input ([`inputs::check_not_inputs`]: resolved path, device + inode) |
//! | [`interrupt`] | temporaries in flight; SIGINT/SIGTERM remove them and exit 130/143 |
//! | [`port`] | [`port::PortWriter`]: a `.tek` stream sent while it is produced, [`LineFailure`], the send's progress bar |
//! | [`png`] | [`encode_png`], [`write_png`] |
//! | [`summary`] | the lines the CLI prints about what it wrote: [`StreamSummary`], a reader's notices |

pub mod atomic;
pub mod destination;
pub mod group;
pub mod inputs;
pub mod interrupt;
pub mod png;
pub mod port;
pub mod summary;

pub use destination::{Destination, check_output, extension, write_with};
pub use png::{encode_png, write_png};
pub use port::{EXIT_RESUMABLE, LineFailure, progress_bar, sent_line};
pub use summary::{StreamSummary, print_notice};

/// A fresh scratch folder for the output tests.
#[cfg(test)]
fn scratch(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("tunnelvis-output-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}
