//! Line settings of an RS-232 connection and opening a port with them.
//!
//! A 4115 is driven at 9600–38400 baud, 8 data bits, no parity, 1 stop bit, XON/XOFF
//! ("flagging", protocol spec §7). Software flow control is done by [`crate::Sender`] itself,
//! never by the kernel's IXON, so the port is opened without it; `rtscts` is the kernel's
//! hardware flow control (CRTSCTS).

use std::time::Duration;

/// Flow control on the line.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Flow {
    /// XON/XOFF (DC1/DC3) handled by the sender (the 4115's "flagging").
    #[default]
    XonXoff,
    /// RTS/CTS hardware handshake, by the serial driver.
    RtsCts,
    /// None: the sender writes as fast as the port takes bytes.
    None,
}

impl Flow {
    /// The flag value: `xonxoff`, `rtscts` or `none`.
    pub fn as_str(self) -> &'static str {
        match self {
            Flow::XonXoff => "xonxoff",
            Flow::RtsCts => "rtscts",
            Flow::None => "none",
        }
    }
}

/// Parity bit.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Parity {
    /// No parity bit.
    #[default]
    None,
    /// Even parity.
    Even,
    /// Odd parity.
    Odd,
}

impl Parity {
    /// The flag value: `none`, `even` or `odd`.
    pub fn as_str(self) -> &'static str {
        match self {
            Parity::None => "none",
            Parity::Even => "even",
            Parity::Odd => "odd",
        }
    }
}

/// Everything `--baud --flow --data-bits --parity --stop-bits` say.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct LineSettings {
    /// Bits per second.
    pub baud: u32,
    /// Flow control.
    pub flow: Flow,
    /// Data bits per character, 5..=8.
    pub data_bits: u8,
    /// Parity.
    pub parity: Parity,
    /// Stop bits, 1 or 2.
    pub stop_bits: u8,
}

impl Default for LineSettings {
    /// 9600 baud, XON/XOFF, 8N1: the period's VAX-to-4115 line.
    fn default() -> Self {
        Self {
            baud: 9600,
            flow: Flow::XonXoff,
            data_bits: 8,
            parity: Parity::None,
            stop_bits: 1,
        }
    }
}

/// Why a port could not be opened.
#[derive(Debug, thiserror::Error)]
pub enum OpenError {
    /// A setting the serial driver cannot represent.
    #[error("{0}")]
    Setting(String),
    /// The driver refused (no such device, busy, permission).
    #[error("cannot open {path}: {reason}")]
    Open {
        /// The port.
        path: String,
        /// The driver's error: in the message, and deliberately not the error's `source`
        /// (an error chain printed with `{:#}` would say it twice: "No such file or
        /// directory: No such file or directory").
        reason: serialport::Error,
    },
}

impl LineSettings {
    /// Bits on the wire per character: start bit + data bits + parity bit + stop bits (10 for
    /// 8N1).
    pub fn bits_per_character(&self) -> u32 {
        1 + u32::from(self.data_bits)
            + u32::from(self.parity != Parity::None)
            + u32::from(self.stop_bits)
    }

    /// Characters per second the line carries at its baud rate (960 at 9600 8N1).
    pub fn bytes_per_second(&self) -> f64 {
        f64::from(self.baud) / f64::from(self.bits_per_character())
    }

    /// Check the values (data bits 5..=8, stop bits 1..=2, baud > 0).
    pub fn validate(&self) -> Result<(), OpenError> {
        if self.baud == 0 {
            return Err(OpenError::Setting("--baud must be positive".into()));
        }
        if !(5..=8).contains(&self.data_bits) {
            return Err(OpenError::Setting(format!(
                "--data-bits {}: 5, 6, 7 or 8",
                self.data_bits
            )));
        }
        if !(1..=2).contains(&self.stop_bits) {
            return Err(OpenError::Setting(format!(
                "--stop-bits {}: 1 or 2",
                self.stop_bits
            )));
        }
        Ok(())
    }

    /// Open `path` (a serial device, or a pseudo-terminal's slave such as `/dev/pts/3`) with
    /// these settings, in raw mode, with `timeout` for each read and write.
    pub fn open(
        &self,
        path: &str,
        timeout: Duration,
    ) -> Result<Box<dyn serialport::SerialPort>, OpenError> {
        self.validate()?;
        let data_bits = match self.data_bits {
            5 => serialport::DataBits::Five,
            6 => serialport::DataBits::Six,
            7 => serialport::DataBits::Seven,
            _ => serialport::DataBits::Eight,
        };
        let parity = match self.parity {
            Parity::None => serialport::Parity::None,
            Parity::Even => serialport::Parity::Even,
            Parity::Odd => serialport::Parity::Odd,
        };
        let stop_bits = if self.stop_bits == 2 {
            serialport::StopBits::Two
        } else {
            serialport::StopBits::One
        };
        let flow = match self.flow {
            // XON/XOFF is ours: the kernel must pass DC1/DC3 through (no IXON).
            Flow::XonXoff | Flow::None => serialport::FlowControl::None,
            Flow::RtsCts => serialport::FlowControl::Hardware,
        };
        serialport::new(path, self.baud)
            .data_bits(data_bits)
            .parity(parity)
            .stop_bits(stop_bits)
            .flow_control(flow)
            .timeout(timeout)
            .open()
            .map_err(|reason| OpenError::Open {
                path: path.to_string(),
                reason,
            })
    }

    /// The flags that reproduce these settings (for the resume command line).
    pub fn to_flags(&self) -> String {
        format!(
            "--baud {} --flow {} --data-bits {} --parity {} --stop-bits {}",
            self.baud,
            self.flow.as_str(),
            self.data_bits,
            self.parity.as_str(),
            self.stop_bits
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn eight_n_one_is_ten_bits_and_9600_baud_is_960_bytes_per_second() {
        let s = LineSettings::default();
        assert_eq!(s.bits_per_character(), 10);
        assert_eq!(s.bytes_per_second(), 960.0);
        let s7e2 = LineSettings {
            data_bits: 7,
            parity: Parity::Even,
            stop_bits: 2,
            ..s
        };
        assert_eq!(s7e2.bits_per_character(), 11);
    }

    #[test]
    fn a_missing_port_is_said_once() {
        let Err(e) = LineSettings::default().open(
            "/dev/tunnelvis-no-such-port",
            std::time::Duration::from_secs(1),
        ) else {
            panic!("opened a port that does not exist");
        };
        let mut chain = format!("{e}");
        let mut source = std::error::Error::source(&e);
        while let Some(s) = source {
            chain.push_str(&format!(": {s}"));
            source = s.source();
        }
        assert!(
            chain.starts_with("cannot open /dev/tunnelvis-no-such-port: "),
            "{chain}"
        );
        let reason = chain.trim_start_matches("cannot open /dev/tunnelvis-no-such-port: ");
        assert!(
            !reason.is_empty() && !reason.contains(": "),
            "said twice: {chain}"
        );
    }

    #[test]
    fn bad_settings_are_refused_with_the_flag_named() {
        let s = LineSettings {
            data_bits: 9,
            ..Default::default()
        };
        assert!(
            s.validate()
                .unwrap_err()
                .to_string()
                .contains("--data-bits 9")
        );
        let s = LineSettings {
            stop_bits: 3,
            ..Default::default()
        };
        assert!(
            s.validate()
                .unwrap_err()
                .to_string()
                .contains("--stop-bits 3")
        );
    }

    /// The exact words of the default line (the resume line of `term` prints them); the round
    /// trip through the CLI's parser is `flags::serial::tests::flags_round_trip_the_settings`.
    #[test]
    fn default_settings_print_as_these_flags() {
        assert_eq!(
            LineSettings::default().to_flags(),
            "--baud 9600 --flow xonxoff --data-bits 8 --parity none --stop-bits 1"
        );
    }
}
