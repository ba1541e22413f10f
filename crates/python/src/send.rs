//! [`send`]: a `.tek` stream to a terminal over a serial line from Python, as `tunnelvis send`
//! does it (`wire::Sender`: XON/XOFF handled, optional pacing at the line's character rate, a
//! timeout for a port that takes nothing or a terminal that stays in XOFF).

use std::time::Duration;

use pyo3::prelude::*;
use pyo3::types::PyDict;
use wire::{Flow, LineSettings, Parity, SendOptions, Sender};

use crate::errors::invalid;

/// The longest `timeout`, seconds (the CLI's `--timeout` bound).
const MAX_TIMEOUT_SECONDS: f64 = 1e9;

fn flow(name: &str) -> PyResult<Flow> {
    match name {
        "xonxoff" => Ok(Flow::XonXoff),
        "rtscts" => Ok(Flow::RtsCts),
        "none" => Ok(Flow::None),
        _ => Err(invalid(format!(
            "flow={name:?}: flow control is \"xonxoff\", \"rtscts\" or \"none\""
        ))),
    }
}

fn parity(name: &str) -> PyResult<Parity> {
    match name {
        "none" => Ok(Parity::None),
        "even" => Ok(Parity::Even),
        "odd" => Ok(Parity::Odd),
        _ => Err(invalid(format!(
            "parity={name:?}: parity is \"none\", \"even\" or \"odd\""
        ))),
    }
}

/// send(data, port, baud=9600, flow="xonxoff", data_bits=8, parity="none", stop_bits=1,
/// pace=False, timeout=30.0, strict=False) -> dict
///
/// Write the stream `data` to the serial device `port` (a real line, or the `/dev/pts/N` of
/// `tunnelvis term --pty`) with the CLI's sender. `pace=True` limits the rate to the line's
/// characters per second; `timeout` (seconds) bounds a wait for room or for XON. A stream
/// that does not decode is sent with a warning (`warnings.warn`), or refused with
/// `strict=True`. Returns `delivered`, `commands`, `xoff_pauses`, `paused` (s), `seconds` and
/// `rate` (bytes/s). A line failure raises `OSError` saying how many bytes and whole commands
/// were delivered.
#[pyfunction]
#[pyo3(signature = (data, port, baud = 9600, flow = "xonxoff", data_bits = 8, parity = "none",
    stop_bits = 1, pace = false, timeout = 30.0, strict = false))]
#[allow(clippy::too_many_arguments)]
pub fn send<'py>(
    py: Python<'py>,
    data: Vec<u8>,
    port: String,
    baud: u32,
    flow: &str,
    data_bits: u8,
    parity: &str,
    stop_bits: u8,
    pace: bool,
    timeout: f64,
    strict: bool,
) -> PyResult<Bound<'py, PyDict>> {
    if !(timeout.is_finite() && timeout > 0.0 && timeout <= MAX_TIMEOUT_SECONDS) {
        return Err(invalid(format!(
            "timeout={timeout}: give seconds, more than 0 and at most {MAX_TIMEOUT_SECONDS}"
        )));
    }
    let settings = LineSettings {
        baud,
        flow: self::flow(flow)?,
        data_bits,
        parity: self::parity(parity)?,
        stop_bits,
    };
    settings.validate().map_err(|e| invalid(e.to_string()))?;
    if let Some(warning) = wire::check_stream(&data).warning() {
        if strict {
            return Err(invalid(format!(
                "<bytes>: {warning} (strict=True sends only streams that decode)"
            )));
        }
        let warnings = py.import("warnings")?;
        warnings.call_method1("warn", (format!("<bytes>: {warning}"),))?;
    }
    let options = SendOptions {
        flow: settings.flow,
        pace_bytes_per_second: pace.then(|| settings.bytes_per_second()),
        timeout: Duration::from_secs_f64(timeout),
        ..SendOptions::default()
    };
    let sent = py.detach(|| -> Result<wire::Progress, String> {
        let line = settings
            .open(&port, wire::PORT_POLL)
            .map_err(|e| e.to_string())?;
        Sender::new(line, options)
            .send_all(&data)
            .map_err(|e| format!("<bytes>: {e} on {port}"))
    });
    let progress = sent.map_err(pyo3::exceptions::PyOSError::new_err)?;
    let report = PyDict::new(py);
    report.set_item("delivered", progress.delivered)?;
    report.set_item("commands", progress.commands)?;
    report.set_item("xoff_pauses", progress.xoff_pauses)?;
    report.set_item("paused", progress.paused.as_secs_f64())?;
    report.set_item("seconds", progress.elapsed.as_secs_f64())?;
    report.set_item("rate", progress.rate())?;
    Ok(report)
}
