//! # tek4115 — the Tektronix 4100-series (4115B) host protocol
//!
//! Everything tunnelvis shows on a terminal ends up as 4100-series command bytes. This crate
//! knows the protocol alone (it never depends on the producers). Byte-level reference:
//! `docs/tek4100-protocol.md` (cited as §n); what we emit and every choice on its open
//! questions: `docs/protocol.md`.
//!
//! - [`command`]: the typed [`Command`] enum, parameter value types ([`Xy`], [`Real`]) and the
//!   stream mode rule ([`StreamMode`]).
//! - [`opcode`]: the opcode table (opcode bytes, names, parameter types).
//! - [`params`]: byte encodings and nom parsers of integers, reals, xy addresses (with byte
//!   omission), integer and character arrays (§2).
//! - [`pixel`]: packed pixel arrays, runlength codes, and the pixel-viewport beam order (Q3).
//! - [`color_mode`]: SET COLOR MODE codes and colour conversions (Q7).
//! - [`encoder`]: [`Encoder`] writes commands to any `io::Write`, merging draws into GS vector
//!   runs; [`encode_scene`] turns a [`scene::Scene`] into a stream.
//! - [`decoder`]: a streaming nom parser from bytes back to commands, resynchronising on
//!   garbage ([`decode`], [`StreamDecoder`]).
//! - [`transcript`](mod@transcript): a readable one-command-per-line listing for snapshot tests and users.
//! - [`resume`]: where to restart a stream part-way and the state prologue to send first.
//! - [`emulator`]: executes commands on a 1280×1024, 8-plane framebuffer and renders a PNG.
//!
//! ```
//! use tek4115::{Command, Encoder, EncoderOptions, TranscriptOptions, Xy, decode, transcript};
//!
//! let mut enc = Encoder::new(Vec::new(), EncoderOptions::compact());
//! enc.command(&Command::SetLineIndex(5))?;
//! enc.polyline(&[Xy::new(0, 0), Xy::new(4, 0), Xy::new(4, 4)])?; // one GS vector run
//! let bytes = enc.finish()?;
//! assert_eq!(bytes, b"\x1bML5\x1d\x20\x60\x60\x20\x40\x41\x61\x41\x1f");
//! let cmds: Vec<Command> = decode(&bytes).into_iter().map(|r| r.map(|d| d.command)).collect::<Result<_, _>>()?;
//! assert_eq!(cmds[2], Command::VectorAddress(Xy::new(0, 0)));
//! assert_eq!(transcript(&bytes, TranscriptOptions::default()).lines().nth(3), Some("   VECTOR DRAW (4, 0)"));
//! # Ok::<(), Box<dyn std::error::Error>>(())
//! ```

mod clip;
pub mod color_mode;
pub mod command;
pub mod coords;
pub mod decoder;
pub mod emulator;
pub mod encoder;
pub mod opcode;
pub mod params;
pub mod pixel;
pub mod resume;
pub mod scene_encoder;
pub mod transcript;

pub use command::{ColorMapEntry, Command, Real, StreamMode, Xy, lower_vectors};
pub use coords::{DEFAULT_WINDOW, Window};
pub use decoder::{
    DecodeError, Decoded, Decoding, Grammar, Severity, StreamDecoder, decode, decode_lenient,
    decode_strict, decode_with,
};
pub use encoder::{
    ColorCoordinates, EncodeStats, Encoder, EncoderOptions, RasterEncoding, XyOmission,
};
pub use scene_encoder::{SceneEncodeOptions, encode_scene};
pub use transcript::{TranscriptOptions, transcript, write_transcript_with};
