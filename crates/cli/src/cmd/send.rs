//! `tunnelvis send FILE.tek|- --port PATH [--baud 9600] [--flow xonxoff|rtscts|none]
//! [--data-bits 8 --parity none --stop-bits 1] [--pace] [--timeout 30s] [--resume-from BYTE]`:
//! stream a 4100-series file to a real or emulated 4115 over a serial line ([`wire::Sender`]:
//! chunks, XON/XOFF handled by us and counted, pacing, timeouts). `docs/wire.md`.
//!
//! On a line failure it exits with code 3 ("resumable") and a message that says how many bytes
//! and whole commands were delivered and the exact command that resumes: `--resume-from BYTE`
//! restarts at the command holding BYTE after a state prologue ([`tek4115::resume`]).

use std::io::Read;
use std::path::{Path, PathBuf};

use anyhow::{Context, bail};
use tek4115::resume::{resume_point, whole_commands_before};

use crate::flags::serial::{SerialArgs, shell_word};
use crate::output::{LineFailure, progress_bar, sent_line};

/// Arguments of `tunnelvis send`.
#[derive(clap::Args, Debug)]
pub struct SendArgs {
    /// The .tek stream; `-` reads standard input (to its end, then sends).
    pub input: PathBuf,
    #[command(flatten)]
    pub serial: SerialArgs,
    /// Resume: start at the command that holds this byte of the stream (the number a failed send
    /// printed), after re-sending the state the skipped part set up.
    #[arg(long, value_name = "BYTE")]
    pub resume_from: Option<u64>,
    /// Refuse a stream whose bytes do not all decode as 4100-series commands (by default such
    /// a stream is sent with a warning naming the first bad byte offset).
    #[arg(long)]
    pub strict: bool,
}

/// Run `tunnelvis send`.
pub fn run(args: SendArgs) -> anyhow::Result<()> {
    let Some(port_path) = args.serial.port().map(PathBuf::from) else {
        bail!(
            "send needs --port PATH (a serial device, or the /dev/pts/N of `tunnelvis term --pty`)"
        );
    };
    let port_name = port_path.display().to_string();
    let settings = args.serial.settings();
    settings.validate()?;
    let (name, bytes) = read_input(&args.input)?;
    if let Some(warning) = wire::check_stream(&bytes).warning() {
        if args.strict {
            bail!("{name}: {warning} (--strict sends only streams that decode)");
        }
        eprintln!("warning: {name}: {warning}");
    }

    let (start, prologue) = match args.resume_from {
        None => (0, Vec::new()),
        Some(b) => {
            let b = usize::try_from(b).unwrap_or(usize::MAX);
            let r = resume_point(&bytes, b).with_context(|| name.clone())?;
            eprintln!(
                "resuming {name} at byte {} (the command holding byte {b}; {} whole commands \
                 skipped) after a {}-byte state prologue",
                r.start,
                r.commands_before,
                r.prologue.len()
            );
            (r.start, r.prologue)
        }
    };
    let mut stream = prologue.clone();
    stream.extend_from_slice(&bytes[start..]);

    let port = settings.open(&port_name, wire::PORT_POLL)?;
    let mut sender = wire::Sender::new(port, args.serial.send_options());
    let bar = progress_bar(Some(stream.len() as u64));
    let b = bar.clone();
    sender.on_progress(move |p| {
        b.set_position(p.delivered);
        b.set_message(format!("{} XOFF", p.xoff_pauses));
    });
    match sender.send_all(&stream) {
        Ok(p) => {
            bar.finish_and_clear();
            eprintln!("{}", sent_line(&p, &port_name));
            Ok(())
        }
        Err(e) => {
            bar.abandon();
            // Back to offsets in the file: the prologue delivers no byte of the file.
            let delivered_in_stream = usize::try_from(e.delivered).unwrap_or(usize::MAX);
            let delivered = if delivered_in_stream >= prologue.len() {
                (start + delivered_in_stream - prologue.len()).min(bytes.len())
            } else {
                start
            };
            let commands = whole_commands_before(&bytes, delivered);
            let stdin = args.input.as_os_str() == "-";
            let input = if stdin {
                "-".to_string()
            } else {
                shell_word(&args.input.display().to_string())
            };
            Err(LineFailure {
                message: format!(
                    "{name}: {} on {port_name}\ndelivered: {delivered} of {} bytes, {commands} \
                     whole commands\nresume with: tunnelvis send {input} --port {} {} \
                     --resume-from {delivered}{}",
                    e.failure,
                    bytes.len(),
                    shell_word(&port_name),
                    args.serial.to_flags(),
                    if stdin {
                        "\n(feed it the same stream again on standard input)"
                    } else {
                        ""
                    },
                ),
            }
            .into())
        }
    }
}

fn read_input(path: &Path) -> anyhow::Result<(String, Vec<u8>)> {
    if path.as_os_str() == "-" {
        let mut b = Vec::new();
        std::io::stdin()
            .lock()
            .read_to_end(&mut b)
            .context("cannot read standard input")?;
        Ok(("<stdin>".to_string(), b))
    } else {
        let name = path.display().to_string();
        let b = crate::output::inputs::read_file(path)?;
        Ok((name, b))
    }
}
