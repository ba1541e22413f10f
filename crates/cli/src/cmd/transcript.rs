//! `tunnelvis transcript IN.tek`: list the commands of a 4100-series stream, one per line
//! (opcode letters, name, decoded parameters), via [`tek4115::transcript::write_transcript`].
//!
//! The stream is decoded as the terminal reads it (the lenient grammar): bytes it has to read
//! specially (8-bit bytes, xy bytes out of order, stray control bytes, ANSI sequences cut short)
//! or skip appear as `!! WARNING byte offset N: expected …, found …; <what was done>` lines in
//! stream order, a count goes to stderr, and the exit status is 0. With `--strict` the stream is
//! decoded strictly: bytes that do not decode appear as `!! ERROR byte offset N: …` lines;
//! everything is printed, then the command exits non-zero if there was any error (so scripts
//! notice), naming the count and the first offset.

use std::io::{self, Read, Write};
use std::path::PathBuf;

use anyhow::Context;
use tek4115::Grammar;
use tek4115::transcript::{TranscriptOptions, write_transcript_with};

/// Arguments of `tunnelvis transcript`.
#[derive(clap::Args, Debug)]
pub struct TranscriptArgs {
    /// The .tek stream to list; `-` reads standard input.
    pub input: PathBuf,
    /// Start every line with the command's decimal byte offset.
    #[arg(long)]
    pub offsets: bool,
    /// Show at most N values of long arrays (raster pixels, runs, colour-map entries).
    #[arg(long, value_name = "N")]
    pub max_values: Option<usize>,
    /// Decode strictly: list bytes the spec's grammar refuses (8-bit bytes, xy bytes out of
    /// order, control bytes inside commands, ANSI sequences read as unknown commands) as errors
    /// and exit non-zero, instead of reading them as the terminal does with a warning.
    #[arg(long)]
    pub strict: bool,
}

/// Run `tunnelvis transcript`.
pub fn run(args: TranscriptArgs) -> anyhow::Result<()> {
    let (name, bytes) = if args.input.as_os_str() == "-" {
        let mut b = Vec::new();
        io::stdin()
            .lock()
            .read_to_end(&mut b)
            .context("cannot read standard input")?;
        ("<stdin>".to_string(), b)
    } else {
        let name = args.input.display().to_string();
        let b = crate::output::inputs::read_file(&args.input)?;
        (name, b)
    };
    let opts = TranscriptOptions {
        offsets: args.offsets,
        max_values: args.max_values,
    };
    let stdout = io::stdout();
    let mut out = io::BufWriter::new(stdout.lock());
    let grammar = if args.strict {
        Grammar::Strict
    } else {
        Grammar::Lenient
    };
    let stats = match write_transcript_with(&bytes, opts, grammar, &mut out) {
        Ok(s) => s,
        // `tunnelvis transcript x.tek | head` is not an error
        Err(e) if e.kind() == io::ErrorKind::BrokenPipe => return Ok(()),
        Err(e) => return Err(e).context("cannot write the transcript"),
    };
    match out.flush() {
        Err(e) if e.kind() != io::ErrorKind::BrokenPipe => {
            return Err(e).context("cannot write the transcript");
        }
        _ => {}
    }
    if stats.warnings > 0 {
        let first = tek4115::decoder::iter_with(&bytes, grammar)
            .find_map(|r| r.err())
            .map(|e| e.to_string())
            .unwrap_or_default();
        eprintln!(
            "{name}: {} (bytes read as the terminal reads them; --strict refuses them); first: \
             {first}",
            if stats.warnings == 1 {
                "1 warning".to_string()
            } else {
                format!("{} warnings", stats.warnings)
            },
        );
    }
    if stats.errors > 0 {
        let first = tek4115::decoder::iter(&bytes)
            .find_map(|r| r.err())
            .map(|e| e.to_string())
            .unwrap_or_default();
        anyhow::bail!(
            "{name}: {} of {} items did not decode; first: {first}",
            stats.errors,
            stats.errors + stats.commands
        );
    }
    Ok(())
}
