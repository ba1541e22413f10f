//! The lines the CLI prints about what it wrote and read: the one summary line of every `.tek`
//! writer ([`StreamSummary`]) and the readers' notices ([`print_notice`]).

/// Baud rates every `.tek` summary reports.
pub const SUMMARY_BAUD_RATES: [u32; 2] = [9600, 38400];

/// The size of a written `.tek` stream and its time on a serial line.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct StreamSummary {
    /// Bytes in the stream.
    pub bytes: u64,
    /// Commands in the stream.
    pub commands: u64,
}

impl StreamSummary {
    /// Seconds on a line at `baud` (10 bits per byte).
    pub fn seconds_at(&self, baud: u32) -> f64 {
        self.bytes as f64 * 10.0 / f64::from(baud.max(1))
    }

    /// The summary line, e.g.
    /// `stream: 143728 bytes, 1034 commands; 149.7 s at 9600 baud, 37.4 s at 38400 baud`.
    pub fn line(&self) -> String {
        let times: Vec<String> = SUMMARY_BAUD_RATES
            .iter()
            .map(|&b| format!("{:.1} s at {b} baud", self.seconds_at(b)))
            .collect();
        format!(
            "stream: {} bytes, {} command{}; {}",
            self.bytes,
            self.commands,
            if self.commands == 1 { "" } else { "s" },
            times.join(", ")
        )
    }
}

/// Print a reader's notice on stderr: a surplus as a warning, a resampling's report as it is.
pub fn print_notice(notice: formats::Notice) {
    match notice {
        formats::Notice::Surplus(w) => eprintln!("tunnelvis: warning: {w}"),
        formats::Notice::Resampled(r) => eprintln!("{r}"),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn summary_line_states_bytes_commands_and_line_times() {
        let s = StreamSummary {
            bytes: 143_728,
            commands: 1034,
        };
        assert_eq!(
            s.line(),
            "stream: 143728 bytes, 1034 commands; 149.7 s at 9600 baud, 37.4 s at 38400 baud"
        );
    }
}
