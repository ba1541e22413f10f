//! `tunnelvis transcript IN.tek`: list the commands of a 4100-series stream, one per line
//! (opcode letters, name, decoded parameters), via [`tek4115::transcript::write_transcript`].
//!
//! Bytes that do not decode appear as `!! ERROR byte offset N: expected …, found …` lines in
//! stream order; everything is printed, then the command exits non-zero if there was any error
//! (so scripts notice), naming the count and the first offset.

use std::io::{self, Read, Write};
use std::path::PathBuf;

use anyhow::Context;
use tek4115::transcript::{TranscriptOptions, write_transcript};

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
        let b = std::fs::read(&args.input).with_context(|| format!("cannot read {name}"))?;
        (name, b)
    };
    let opts = TranscriptOptions {
        offsets: args.offsets,
        max_values: args.max_values,
    };
    let stdout = io::stdout();
    let mut out = io::BufWriter::new(stdout.lock());
    let stats = match write_transcript(&bytes, opts, &mut out) {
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
