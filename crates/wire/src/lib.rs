//! # wire — the serial line between tunnelvis and a Tektronix 4115 (issue 11)
//!
//! The transports of the design card ("transports (file, serial)") in a crate of their own, so
//! that the protocol crate `tek4115` stays platform-independent (it is also built by the fuzz
//! targets): this crate alone links `serialport` and, on Linux, `nix` for pseudo-terminals.
//! See `docs/wire.md`.
//!
//! - [`settings`]: line settings (baud, data bits, parity, stop bits, flow control) and opening
//!   a port with them; the time one character takes.
//! - [`line`]: the [`Line`] trait (write with a timeout, read what has arrived) for a serial
//!   port and for a test double.
//! - [`sender`]: [`Sender`], an `io::Write` that sends in chunks, honours XOFF/XON itself
//!   (counting the pauses), paces to the baud rate, times out, and counts the bytes and whole
//!   commands delivered, so a failure can say where to resume.
//! - [`input_buffer`]: the emulated terminal's input buffer with its XOFF-at-¾ / XON-at-¼
//!   thresholds and the drawing-speed drain.
//! - [`stream_check`]: whether a stream decodes as 4100-series commands (`send` warns with the
//!   first bad offset, `--strict` refuses).
//! - [`pty`]: a pseudo-terminal whose slave side stands in for a serial port (Linux).
//!
//! Flow control bytes are those of the 4100 series' "flagging" (§7 of the protocol spec):
//! DC3 (0x13, XOFF) stops the host, DC1 (0x11, XON) lets it go on. No 4100-series command byte
//! is below 0x20, so they never collide with the stream.

pub mod input_buffer;
pub mod line;
#[cfg(target_os = "linux")]
pub mod pty;
pub mod sender;
pub mod settings;
pub mod stream_check;

pub use input_buffer::{DrainClock, FlowSignal, InputBuffer};
pub use line::Line;
pub use sender::{PORT_POLL, Progress, SendError, SendFailure, SendOptions, Sender};
pub use settings::{Flow, LineSettings, Parity};
pub use stream_check::{StreamCheck, check_stream};

/// The serial driver crate, re-exported for callers that name its types.
pub use serialport;

/// An open serial port (or pseudo-terminal slave), as [`LineSettings::open`] returns it.
pub type Port = Box<dyn serialport::SerialPort>;

/// XON, DC1: the terminal can take more.
pub const XON: u8 = 0x11;
/// XOFF, DC3: the terminal's buffer is filling; stop sending.
pub const XOFF: u8 = 0x13;
