//! The serial-line flags every command that writes `.tek` can take (`--port PATH` instead of
//! `-o`), and `send`/`term` too. One flatten in a command's `Args`:
//!
//! ```ignore
//! #[arg(short, long, required_unless_present = "port", conflicts_with = "port")]
//! pub output: Option<PathBuf>,
//! #[command(flatten)]
//! pub serial: crate::flags::serial::SerialArgs,
//! ```
//!
//! then `Destination::for_tek(args.output.as_deref(), &args.serial)?` (`output::destination`).

use std::path::PathBuf;
use std::time::Duration;

use anyhow::bail;
use clap::ValueEnum;
use wire::{Flow, LineSettings, Parity, SendOptions};

/// `--port PATH` and the line settings (what `term --port` needs too).
#[derive(clap::Args, Debug, Clone, PartialEq, Eq)]
pub struct LineArgs {
    /// The serial port: a real 4115's line, or the `/dev/pts/N` that `tunnelvis term --pty`
    /// prints. For a command that writes `.tek`, the stream is sent there instead of to a file.
    #[arg(long, value_name = "PATH")]
    pub port: Option<PathBuf>,
    /// Line speed, bits per second.
    #[arg(long, default_value_t = 9600)]
    pub baud: u32,
    /// Flow control: XON/XOFF (DC1/DC3, handled by tunnelvis), RTS/CTS, none.
    #[arg(long, value_enum, default_value = "xonxoff")]
    pub flow: FlowArg,
    /// Data bits per character (5–8).
    #[arg(long, default_value_t = 8)]
    pub data_bits: u8,
    /// Parity bit.
    #[arg(long, value_enum, default_value = "none")]
    pub parity: ParityArg,
    /// Stop bits (1 or 2).
    #[arg(long, default_value_t = 1)]
    pub stop_bits: u8,
}

/// The sender's flags: the line ([`LineArgs`]) plus pacing and the timeout.
#[derive(clap::Args, Debug, Clone, PartialEq, Eq)]
pub struct SerialArgs {
    #[command(flatten)]
    pub line: LineArgs,
    /// Limit the rate to what the baud rate carries (baud / bits per character), for lines that
    /// do not limit it themselves (a pseudo-terminal never does).
    #[arg(long)]
    pub pace: bool,
    /// Give up when the port takes nothing, or the terminal holds XOFF, this long (e.g. 30s,
    /// 500ms, 2m).
    #[arg(long, default_value = "30s", value_parser = parse_duration)]
    pub timeout: Duration,
}

/// `--flow`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum FlowArg {
    /// DC1/DC3 software flow control (the 4115's "flagging").
    Xonxoff,
    /// RTS/CTS hardware handshake.
    Rtscts,
    /// No flow control.
    None,
}

/// `--parity`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ParityArg {
    /// No parity bit.
    None,
    /// Even.
    Even,
    /// Odd.
    Odd,
}

impl LineArgs {
    /// The line settings.
    pub fn settings(&self) -> LineSettings {
        LineSettings {
            baud: self.baud,
            flow: match self.flow {
                FlowArg::Xonxoff => Flow::XonXoff,
                FlowArg::Rtscts => Flow::RtsCts,
                FlowArg::None => Flow::None,
            },
            data_bits: self.data_bits,
            parity: match self.parity {
                ParityArg::None => Parity::None,
                ParityArg::Even => Parity::Even,
                ParityArg::Odd => Parity::Odd,
            },
            stop_bits: self.stop_bits,
        }
    }
}

impl SerialArgs {
    /// The line settings.
    pub fn settings(&self) -> LineSettings {
        self.line.settings()
    }

    /// The port, if given.
    pub fn port(&self) -> Option<&std::path::Path> {
        self.line.port.as_deref()
    }

    /// The sender's options.
    pub fn send_options(&self) -> SendOptions {
        let settings = self.settings();
        SendOptions {
            flow: settings.flow,
            pace_bytes_per_second: self.pace.then(|| settings.bytes_per_second()),
            timeout: self.timeout,
            ..SendOptions::default()
        }
    }

    /// The flags that reproduce these settings, for a resume command line.
    pub fn to_flags(&self) -> String {
        let mut s = self.settings().to_flags();
        if self.pace {
            s.push_str(" --pace");
        }
        s.push_str(&format!(" --timeout {}", format_duration(self.timeout)));
        s
    }
}

/// The longest duration [`parse_duration`] accepts, in seconds (about 31 years: far beyond any
/// line timeout, and well inside what `std::time::Duration` and the timers hold).
pub const MAX_DURATION_SECONDS: f64 = 1e9;

/// `30s`, `500ms`, `2m`, `1h`, or plain seconds (`30`, `0.5`), positive and at most
/// [`MAX_DURATION_SECONDS`].
pub fn parse_duration(s: &str) -> anyhow::Result<Duration> {
    let t = s.trim();
    let (num, unit) = match t.find(|c: char| c.is_ascii_alphabetic()) {
        Some(i) => t.split_at(i),
        None => (t, "s"),
    };
    let v: f64 = match num.trim().parse() {
        Ok(v) => v,
        Err(_) => bail!("{s:?}: expected a duration such as 30s, 500ms or 2m"),
    };
    let seconds = match unit {
        "ms" => v / 1000.0,
        "s" => v,
        "m" | "min" => v * 60.0,
        "h" => v * 3600.0,
        _ => bail!("{s:?}: unknown unit {unit:?}; use ms, s, m or h"),
    };
    if seconds.is_nan() || seconds <= 0.0 {
        bail!("{s:?}: a duration must be positive");
    }
    if seconds > MAX_DURATION_SECONDS {
        bail!("{s:?}: a duration is at most {MAX_DURATION_SECONDS}s (about 31 years)");
    }
    Ok(Duration::from_secs_f64(seconds))
}

/// The shortest form [`parse_duration`] reads back to the same value.
pub fn format_duration(d: Duration) -> String {
    if d.subsec_nanos() == 0 {
        format!("{}s", d.as_secs())
    } else {
        format!("{}ms", d.as_millis().max(1))
    }
}

/// A path as a shell word (single-quoted when it holds anything but `[A-Za-z0-9_./:=+-]`).
pub fn shell_word(s: &str) -> String {
    let plain = !s.is_empty()
        && s.chars()
            .all(|c| c.is_ascii_alphanumeric() || "_./:=+-,".contains(c));
    if plain {
        s.to_string()
    } else {
        format!("'{}'", s.replace('\'', r"'\''"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn durations_parse_and_format_back() {
        assert_eq!(parse_duration("30s").unwrap(), Duration::from_secs(30));
        assert_eq!(parse_duration("500ms").unwrap(), Duration::from_millis(500));
        assert_eq!(parse_duration("2m").unwrap(), Duration::from_secs(120));
        assert_eq!(parse_duration("1.5").unwrap(), Duration::from_millis(1500));
        assert!(parse_duration("x").is_err());
        assert!(parse_duration("-1s").is_err());
        assert!(parse_duration("3d").is_err());
        let e = parse_duration("99999999999999s").unwrap_err().to_string();
        assert!(e.contains("at most 1000000000s"), "{e}");
        assert!(
            parse_duration("400000h")
                .unwrap_err()
                .to_string()
                .contains("at most")
        );
        for d in ["30s", "500ms", "1ms", "7s"] {
            assert_eq!(format_duration(parse_duration(d).unwrap()), d);
        }
    }

    /// A command line of the serial flags only.
    #[derive(clap::Parser, Debug)]
    struct Line {
        #[command(flatten)]
        serial: SerialArgs,
    }

    /// Every setting, printed by `to_flags` (wire's `LineSettings::to_flags` plus pacing and
    /// the timeout) and parsed back by these flags, is the same setting.
    #[test]
    fn flags_round_trip_the_settings() {
        use clap::Parser;
        let mut seen = 0;
        for flow in [FlowArg::Xonxoff, FlowArg::Rtscts, FlowArg::None] {
            for parity in [ParityArg::None, ParityArg::Even, ParityArg::Odd] {
                for (baud, data_bits, stop_bits) in [(9600, 8, 1), (300, 7, 2), (115_200, 5, 1)] {
                    for (pace, timeout) in [
                        (false, Duration::from_secs(30)),
                        (true, Duration::from_millis(1500)),
                    ] {
                        let args = SerialArgs {
                            line: LineArgs {
                                port: None,
                                baud,
                                flow,
                                data_bits,
                                parity,
                                stop_bits,
                            },
                            pace,
                            timeout,
                        };
                        let flags = args.to_flags();
                        let words = std::iter::once("tunnelvis").chain(flags.split(' '));
                        let back = Line::try_parse_from(words)
                            .unwrap_or_else(|e| panic!("{flags}: {e}"))
                            .serial;
                        assert_eq!(back, args, "{flags}");
                        assert_eq!(back.settings(), args.settings(), "{flags}");
                        seen += 1;
                    }
                }
            }
        }
        assert_eq!(seen, 54);
    }

    #[test]
    fn shell_words_are_quoted_only_when_needed() {
        assert_eq!(shell_word("/dev/pts/3"), "/dev/pts/3");
        assert_eq!(shell_word("my file.tek"), "'my file.tek'");
        assert_eq!(shell_word("it's"), r"'it'\''s'");
    }
}
