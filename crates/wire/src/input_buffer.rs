//! The emulated terminal's input buffer (`tunnelvis term --buffer BYTES --drain BYTES_PER_S`).
//!
//! A 4115 takes bytes off the line into an input queue and draws from it at its own speed; with
//! flagging on it sends XOFF (DC3) when the queue is ¾ full and XON (DC1) when it has drained to
//! ¼ (the thresholds of the issue; the real terminal's are not documented in our sources, and
//! its queue size is set by SET QUEUE SIZE). [`InputBuffer`] is that queue; [`DrainClock`] says
//! how many bytes the drawing has consumed by now.

use std::collections::VecDeque;
use std::time::{Duration, Instant};

use crate::{XOFF, XON};

/// A flow-control byte the terminal must send.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FlowSignal {
    /// Stop (DC3).
    Xoff,
    /// Go on (DC1).
    Xon,
}

impl FlowSignal {
    /// The byte on the line.
    pub fn byte(self) -> u8 {
        match self {
            FlowSignal::Xoff => XOFF,
            FlowSignal::Xon => XON,
        }
    }
}

/// The terminal's input queue with XOFF/XON thresholds.
#[derive(Debug, Clone)]
pub struct InputBuffer {
    queue: VecDeque<u8>,
    capacity: usize,
    xoff_level: usize,
    xon_level: usize,
    held: bool,
    /// XOFFs sent.
    pub xoffs: u64,
    /// XONs sent.
    pub xons: u64,
    /// Most bytes ever queued at once.
    pub high_water: usize,
}

/// The largest input buffer `term --buffer` takes: 16 MiB, 256 times the 64 KiB that SET QUEUE
/// SIZE can give a 4115 (protocol spec §7); the CLI refuses more before it starts.
pub const MAX_CAPACITY: usize = 16 << 20;

/// Bytes reserved up front; the queue grows as bytes arrive, up to its capacity.
const INITIAL_RESERVE: usize = 1 << 16;

impl InputBuffer {
    /// A queue of `capacity` bytes (at least 4): XOFF when it holds ¾ of that (rounded up), XON
    /// when it is back to ¼ (rounded down). Memory is taken as bytes arrive (at most 64 KiB is
    /// reserved up front), so a large capacity costs only what the sender actually queues.
    pub fn new(capacity: usize) -> Self {
        let capacity = capacity.max(4);
        Self {
            queue: VecDeque::with_capacity(capacity.min(INITIAL_RESERVE)),
            capacity,
            xoff_level: (capacity / 4 * 3 + (capacity % 4 * 3).div_ceil(4)),
            xon_level: capacity / 4,
            held: false,
            xoffs: 0,
            xons: 0,
            high_water: 0,
        }
    }

    /// Capacity in bytes.
    pub fn capacity(&self) -> usize {
        self.capacity
    }

    /// Bytes queued.
    pub fn len(&self) -> usize {
        self.queue.len()
    }

    /// Nothing queued.
    pub fn is_empty(&self) -> bool {
        self.queue.is_empty()
    }

    /// Free bytes: the most the line may deliver now.
    pub fn room(&self) -> usize {
        self.capacity.saturating_sub(self.queue.len())
    }

    /// XOFF was sent and no XON yet.
    pub fn is_held(&self) -> bool {
        self.held
    }

    /// Queue bytes from the line; bytes beyond the capacity are queued too (nothing is lost)
    /// and the excess is returned (a real terminal would have overrun).
    pub fn push(&mut self, bytes: &[u8]) -> usize {
        let over = bytes.len().saturating_sub(self.room());
        self.queue.extend(bytes);
        self.high_water = self.high_water.max(self.queue.len());
        over
    }

    /// Take up to `n` bytes for the drawing, oldest first.
    pub fn take(&mut self, n: usize) -> Vec<u8> {
        let n = n.min(self.queue.len());
        self.queue.drain(..n).collect()
    }

    /// Take everything queued.
    pub fn take_all(&mut self) -> Vec<u8> {
        self.queue.drain(..).collect()
    }

    /// The flow-control byte to send now, if a threshold was crossed (counted).
    pub fn flow(&mut self) -> Option<FlowSignal> {
        if !self.held && self.queue.len() >= self.xoff_level {
            self.held = true;
            self.xoffs += 1;
            Some(FlowSignal::Xoff)
        } else if self.held && self.queue.len() <= self.xon_level {
            self.held = false;
            self.xons += 1;
            Some(FlowSignal::Xon)
        } else {
            None
        }
    }

    /// Send XOFF now whatever the level (the terminal is shutting down), unless already held.
    pub fn hold(&mut self) -> Option<FlowSignal> {
        if self.held {
            return None;
        }
        self.held = true;
        self.xoffs += 1;
        Some(FlowSignal::Xoff)
    }
}

/// Bytes per second the drawing consumes, as a credit that grows with time.
#[derive(Debug, Clone)]
pub struct DrainClock {
    rate: f64,
    credit: f64,
    cap: f64,
    last: Instant,
}

impl DrainClock {
    /// Drain `rate` bytes per second; unused credit is capped at `cap` bytes (an idle terminal
    /// does not save up drawing time).
    pub fn new(rate: f64, cap: usize) -> Self {
        Self {
            rate: rate.max(1.0),
            credit: 0.0,
            cap: cap.max(1) as f64,
            last: Instant::now(),
        }
    }

    /// Whole bytes the drawing may take now (the credit is spent by [`DrainClock::spend`]).
    pub fn allowance(&mut self) -> usize {
        let now = Instant::now();
        let dt = now.duration_since(self.last).as_secs_f64();
        self.last = now;
        self.credit = (self.credit + dt * self.rate).min(self.cap);
        self.credit.floor() as usize
    }

    /// Spend `n` bytes of credit.
    pub fn spend(&mut self, n: usize) {
        self.credit = (self.credit - n as f64).max(0.0);
    }

    /// Time until one more byte of credit.
    pub fn time_per_byte(&self) -> Duration {
        Duration::from_secs_f64(1.0 / self.rate)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_huge_capacity_reserves_little_and_keeps_its_thresholds() {
        // with_capacity(10¹²) used to abort before the first byte arrived
        let mut b = InputBuffer::new(1_000_000_000_000);
        assert_eq!(b.capacity(), 1_000_000_000_000);
        assert_eq!(b.xoff_level, 750_000_000_000);
        assert_eq!(b.xon_level, 250_000_000_000);
        assert_eq!(b.push(b"abc"), 0);
        assert_eq!(b.len(), 3);
        let max = InputBuffer::new(usize::MAX);
        assert_eq!(
            max.xoff_level,
            (usize::MAX as u128 * 3).div_ceil(4) as usize
        );
        for c in 4..64 {
            assert_eq!(InputBuffer::new(c).xoff_level, (c * 3).div_ceil(4), "{c}");
        }
    }

    #[test]
    fn xoff_at_three_quarters_xon_at_one_quarter_counted() {
        let mut b = InputBuffer::new(2048);
        assert_eq!(b.push(&[0; 1535]), 0);
        assert_eq!(b.flow(), None);
        b.push(&[0; 1]);
        assert_eq!(b.flow(), Some(FlowSignal::Xoff));
        assert_eq!(b.flow(), None, "sent once");
        b.take(1536 - 513);
        assert_eq!(b.flow(), None);
        b.take(1);
        assert_eq!(b.len(), 512);
        assert_eq!(b.flow(), Some(FlowSignal::Xon));
        assert_eq!((b.xoffs, b.xons), (1, 1));
        assert_eq!(FlowSignal::Xoff.byte(), 0x13);
        assert_eq!(FlowSignal::Xon.byte(), 0x11);
    }

    #[test]
    fn nothing_is_lost_past_the_capacity() {
        let mut b = InputBuffer::new(8);
        assert_eq!(b.push(b"0123456789"), 2);
        assert_eq!(b.take_all(), b"0123456789");
        assert_eq!(b.high_water, 10);
        assert_eq!(b.room(), 8);
    }

    #[test]
    fn drain_credit_grows_with_time_and_is_capped() {
        let mut d = DrainClock::new(10_000.0, 100);
        std::thread::sleep(Duration::from_millis(30));
        let a = d.allowance();
        assert_eq!(a, 100, "capped");
        d.spend(100);
        assert_eq!(d.allowance(), 0);
    }
}
