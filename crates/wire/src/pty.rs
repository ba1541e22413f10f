//! A pseudo-terminal standing in for a serial port (`tunnelvis term --pty`, Linux).
//!
//! The emulated terminal holds the master side; its slave (`/dev/pts/N`) is what a sender opens
//! as its "port". The terminal does not keep the slave open itself, so when the last sender
//! closes it the master reads end-of-line (EIO, POLLHUP): that is how `term --once` knows the
//! sender hung up. Before the first sender opens it, the same state means "no sender yet". The
//! line is put in raw mode (no echo, no CR/LF translation, no IXON) through the master: on Linux
//! the termios calls on a master act on its slave.

use std::io::{self, Read, Write};
use std::os::fd::AsRawFd;
use std::time::Duration;

use nix::fcntl::OFlag;
use nix::poll::{PollFd, PollFlags, poll};
use nix::pty::{PtyMaster, grantpt, posix_openpt, ptsname_r, unlockpt};
use nix::sys::termios::{SetArg, cfmakeraw, tcgetattr, tcsetattr};

/// What a read on the master found.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Incoming {
    /// This many bytes.
    Data(usize),
    /// Nothing within the timeout; a sender is connected.
    Idle,
    /// No sender has the slave open (none yet, or it hung up).
    NoSender,
}

/// The master side of a pseudo-terminal pair in raw mode.
pub struct Pty {
    master: PtyMaster,
    slave_path: String,
}

fn io_err(e: nix::Error) -> io::Error {
    io::Error::from_raw_os_error(e as i32)
}

impl Pty {
    /// Open a new pair, unlock the slave and put the line in raw mode.
    pub fn open() -> io::Result<Self> {
        let master = posix_openpt(OFlag::O_RDWR | OFlag::O_NOCTTY).map_err(io_err)?;
        grantpt(&master).map_err(io_err)?;
        unlockpt(&master).map_err(io_err)?;
        let slave_path = ptsname_r(&master).map_err(io_err)?;
        let mut termios = tcgetattr(master.as_raw_fd()).map_err(io_err)?;
        cfmakeraw(&mut termios);
        tcsetattr(master.as_raw_fd(), SetArg::TCSANOW, &termios).map_err(io_err)?;
        Ok(Self { master, slave_path })
    }

    /// The slave's path, e.g. `/dev/pts/3`.
    pub fn slave_path(&self) -> &str {
        &self.slave_path
    }

    /// Wait up to `timeout` for bytes from the sender and read them into `buf`.
    pub fn read_some(&mut self, buf: &mut [u8], timeout: Duration) -> io::Result<Incoming> {
        let ms = i32::try_from(timeout.as_millis()).unwrap_or(i32::MAX);
        let mut fds = [PollFd::new(self.master.as_raw_fd(), PollFlags::POLLIN)];
        match poll(&mut fds, ms) {
            Ok(0) => return Ok(Incoming::Idle),
            Ok(_) => {}
            Err(nix::errno::Errno::EINTR) => return Ok(Incoming::Idle),
            Err(e) => return Err(io_err(e)),
        }
        let revents = fds[0].revents().unwrap_or(PollFlags::empty());
        if !revents.contains(PollFlags::POLLIN) {
            return Ok(Incoming::NoSender);
        }
        match self.master.read(buf) {
            Ok(0) => Ok(Incoming::NoSender),
            Ok(n) => Ok(Incoming::Data(n)),
            Err(e) if e.raw_os_error() == Some(nix::errno::Errno::EIO as i32) => {
                Ok(Incoming::NoSender)
            }
            Err(e) if e.kind() == io::ErrorKind::Interrupted => Ok(Incoming::Idle),
            Err(e) => Err(e),
        }
    }

    /// Send bytes to the sender (XON/XOFF). Errors when no sender is there are ignored by the
    /// caller: the byte then waits in the slave's input queue.
    pub fn write_all(&mut self, bytes: &[u8]) -> io::Result<()> {
        self.master.write_all(bytes)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::settings::LineSettings;
    use std::time::Instant;

    #[test]
    fn bytes_pass_raw_both_ways_and_a_hang_up_is_seen() {
        let mut pty = Pty::open().unwrap();
        assert!(pty.slave_path().starts_with("/dev/pts/"));
        let mut buf = [0u8; 64];
        // before the first sender opens the slave, Linux reports nothing (or a hang-up)
        assert_ne!(
            pty.read_some(&mut buf, Duration::from_millis(10)).unwrap(),
            Incoming::Data(0)
        );
        let mut port = LineSettings::default()
            .open(pty.slave_path(), Duration::from_millis(200))
            .unwrap();
        // raw: LF stays LF, CR stays CR, DC3 passes
        port.write_all(b"a\nb\r\x13\x7f").unwrap();
        let mut got = Vec::new();
        let t = Instant::now();
        while got.len() < 6 && t.elapsed() < Duration::from_secs(2) {
            if let Incoming::Data(n) = pty.read_some(&mut buf, Duration::from_millis(50)).unwrap() {
                got.extend_from_slice(&buf[..n]);
            }
        }
        assert_eq!(got, b"a\nb\r\x13\x7f");
        pty.write_all(&[crate::XOFF]).unwrap();
        let mut back = [0u8; 4];
        let n = port.read(&mut back).unwrap();
        assert_eq!(&back[..n], &[crate::XOFF]);
        drop(port);
        assert_eq!(
            pty.read_some(&mut buf, Duration::from_millis(200)).unwrap(),
            Incoming::NoSender
        );
    }
}
