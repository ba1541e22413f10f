//! What the sender needs of a line: write with a timeout, read what has arrived, and how many
//! written bytes the driver still holds.

use std::io::{self, Read, Write};
use std::time::Duration;

/// A bidirectional byte line (a serial port, a pseudo-terminal slave, or a test double).
pub trait Line {
    /// Write some of `buf`, waiting at most `timeout` for room. `Ok(0)` when no room came.
    fn write_some(&mut self, buf: &[u8], timeout: Duration) -> io::Result<usize>;
    /// Read what has arrived into `buf`, waiting at most `timeout` for the first byte. `Ok(0)`
    /// when nothing came.
    fn read_some(&mut self, buf: &mut [u8], timeout: Duration) -> io::Result<usize>;
    /// Bytes written but still in the driver's output queue, when the driver says.
    fn unsent(&mut self) -> Option<u64>;
}

fn timed_out_is_zero(r: io::Result<usize>) -> io::Result<usize> {
    match r {
        Err(e) if e.kind() == io::ErrorKind::TimedOut || e.kind() == io::ErrorKind::WouldBlock => {
            Ok(0)
        }
        Err(e) if e.kind() == io::ErrorKind::Interrupted => Ok(0),
        other => other,
    }
}

impl Line for Box<dyn serialport::SerialPort> {
    fn write_some(&mut self, buf: &[u8], timeout: Duration) -> io::Result<usize> {
        self.set_timeout(timeout).map_err(io::Error::from)?;
        timed_out_is_zero(self.write(buf))
    }

    fn read_some(&mut self, buf: &mut [u8], timeout: Duration) -> io::Result<usize> {
        self.set_timeout(timeout).map_err(io::Error::from)?;
        match timed_out_is_zero(self.read(buf)) {
            // A read that returns nothing after poll said "readable": the other side is gone.
            Ok(0) if timeout > Duration::ZERO && self.bytes_to_read().is_err() => Err(
                io::Error::new(io::ErrorKind::BrokenPipe, "the line was closed"),
            ),
            other => other,
        }
    }

    fn unsent(&mut self) -> Option<u64> {
        self.bytes_to_write().ok().map(u64::from)
    }
}
