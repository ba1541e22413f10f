//! The 4100-series protocol from Python (`tunnelvis.tek`): [`decode`] (the command list),
//! [`transcript`] (`tunnelvis transcript`'s text) and [`view`] (`tunnelvis view`'s screen as a
//! [`Picture`]), all over `tek4115`'s decoder, transcript and emulator.
//!
//! The grammar is the CLI's: the stream is read as the terminal reads it (the lenient grammar,
//! whose repairs are warnings with byte offsets) unless `strict=True`, which refuses the first
//! byte the spec's grammar does not allow, with the CLI's `--strict` message.

use pyo3::prelude::*;
use pyo3::types::{PyBytes, PyDict, PyList};
use tek4115::emulator::{DialogStart, Emulator, EmulatorOptions};
use tek4115::{Grammar, TranscriptOptions, write_transcript_with};

use crate::errors::invalid;
use crate::picture::Picture;

/// The name a stream stands under in messages, where the CLI names the `.tek` file.
const STREAM: &str = "<bytes>";

fn grammar(strict: bool) -> Grammar {
    if strict {
        Grammar::Strict
    } else {
        Grammar::Lenient
    }
}

/// The transcript of `data` in `grammar`, one line per decoded item (command, error or
/// warning), each line without its `\n`.
fn transcript_lines(data: &[u8], opts: TranscriptOptions, grammar: Grammar) -> Vec<String> {
    let mut out = Vec::new();
    // writing to a Vec cannot fail
    let _ = write_transcript_with(data, opts, grammar, &mut out);
    String::from_utf8_lossy(&out)
        .lines()
        .map(str::to_owned)
        .collect()
}

/// decode(data, strict=False) -> list[dict]: the commands of a 4100-series stream, in order.
///
/// Each command is a dict with `offset` (of its first byte), `length` (bytes it took),
/// `letters` (the opcode column of the transcript, e.g. `"LF"`, `"GS"`), `name` (the spec's
/// name, e.g. `"SET LINE INDEX"`, as `tek4115::Command::name`), `text` (its transcript line
/// without the letters) and `bytes` (its bytes). In the lenient grammar (the default) a byte the
/// terminal reads its own way is an item with `name` `"WARNING"` and the message in `text`;
/// with `strict=True` the first such byte raises `TunnelvisError` naming its offset.
#[pyfunction(name = "tek_decode")]
#[pyo3(signature = (data, strict = false))]
pub fn decode<'py>(py: Python<'py>, data: &[u8], strict: bool) -> PyResult<Bound<'py, PyList>> {
    let grammar = grammar(strict);
    let (items, lines) = py.detach(|| {
        let items: Vec<_> = tek4115::decoder::iter_with(data, grammar).collect();
        let lines = transcript_lines(data, TranscriptOptions::default(), grammar);
        (items, lines)
    });
    if items.len() != lines.len() {
        return Err(invalid(format!(
            "{STREAM}: the transcript has {} lines for {} decoded items (a tunnelvis bug)",
            lines.len(),
            items.len()
        )));
    }
    let list = PyList::empty(py);
    for (item, line) in items.into_iter().zip(lines) {
        let dict = PyDict::new(py);
        match item {
            Ok(d) => {
                let letters = tek4115::transcript::letters(&d.command);
                let text = line
                    .strip_prefix(letters.as_str())
                    .map_or(line.as_str(), |rest| rest.strip_prefix(' ').unwrap_or(rest));
                dict.set_item("offset", d.offset)?;
                dict.set_item("length", d.len)?;
                dict.set_item("letters", letters.trim_end())?;
                dict.set_item("name", d.command.name())?;
                dict.set_item("text", text)?;
                let end = (d.offset + d.len).min(data.len());
                dict.set_item("bytes", PyBytes::new(py, &data[d.offset.min(end)..end]))?;
            }
            Err(e) if e.is_warning() => {
                dict.set_item("offset", e.offset)?;
                dict.set_item("length", 0)?;
                dict.set_item("letters", "!!")?;
                dict.set_item("name", "WARNING")?;
                dict.set_item("text", e.to_string())?;
                dict.set_item("bytes", PyBytes::new(py, b""))?;
            }
            Err(e) => {
                return Err(invalid(format!(
                    "{STREAM}: {e} (strict decoding: the spec's grammar)"
                )));
            }
        }
        list.append(dict)?;
    }
    Ok(list)
}

/// transcript(data, offsets=False, max_values=None, strict=False) -> str: `tunnelvis
/// transcript`'s listing of the stream, one line per command.
#[pyfunction(name = "tek_transcript")]
#[pyo3(signature = (data, offsets = false, max_values = None, strict = false))]
pub fn transcript(
    py: Python<'_>,
    data: &[u8],
    offsets: bool,
    max_values: Option<usize>,
    strict: bool,
) -> String {
    let opts = TranscriptOptions {
        offsets,
        max_values,
    };
    py.detach(|| {
        let mut out = Vec::new();
        let _ = write_transcript_with(data, opts, grammar(strict), &mut out);
        String::from_utf8_lossy(&out).into_owned()
    })
}

/// view(data, strict=False, dialog=None) -> Picture: the 1280×1024 screen a 4115B shows after
/// the stream (`tunnelvis view`'s PNG). `dialog=None` applies the CLI's rule (alpha text of a
/// 4010/4014 program is drawn on the graphics, of any other stream in the dialog area);
/// `True`/`False` are `--dialog`/`--no-dialog`. With `strict=True` a decode error or a command
/// the emulator does not model raises `TunnelvisError`.
#[pyfunction(name = "tek_view")]
#[pyo3(signature = (data, strict = false, dialog = None))]
pub fn view(
    py: Python<'_>,
    data: Vec<u8>,
    strict: bool,
    dialog: Option<bool>,
) -> PyResult<Picture> {
    let options = EmulatorOptions {
        strict,
        keep_pages: false,
        dialog_area_disabled: dialog == Some(false),
    };
    let screen = py.detach(|| {
        let grammar = Emulator::with_options(options).grammar();
        let start = match dialog {
            Some(true) => DialogStart::Enabled,
            Some(false) => DialogStart::Disabled,
            None => DialogStart::for_stream(&data, grammar),
        };
        let mut emu = Emulator::with_dialog_start(options, start);
        emu.run_stream(&data).map(|()| emu.screen_rgb())
    });
    let screen = screen.map_err(|e| {
        invalid(format!(
            "{STREAM}: emulation stopped (strict=True): {}",
            crate::errors::message(&e)
        ))
    })?;
    Ok(Picture::screen(screen, data))
}
