//! Library errors as Python exceptions with the CLI's messages: the CLI prints an error and its
//! causes joined by `": "` (anyhow's `{:#}`); so does [`message`]. Errors whose root cause is an
//! I/O error raise `OSError`, every other one [`TunnelvisError`] (a `ValueError`).

use pyo3::PyErr;
use pyo3::exceptions::{PyOSError, PyValueError};

pyo3::create_exception!(
    tunnelvis,
    TunnelvisError,
    PyValueError,
    "An input tunnelvis rejects (bad data, options or files), with the CLI's message."
);

/// The error and its causes joined by `": "`, as the CLI prints them (`tunnelvis: error: …`).
pub fn message(error: &(dyn std::error::Error + 'static)) -> String {
    let mut text = error.to_string();
    let mut source = error.source();
    while let Some(cause) = source {
        text.push_str(": ");
        text.push_str(&cause.to_string());
        source = cause.source();
    }
    text
}

/// Whether `error` or one of its causes is an I/O error.
fn is_io(error: &(dyn std::error::Error + 'static)) -> bool {
    let mut current = Some(error);
    while let Some(e) = current {
        if e.is::<std::io::Error>() {
            return true;
        }
        current = e.source();
    }
    false
}

/// A library error as a Python exception: `OSError` for I/O, [`TunnelvisError`] otherwise.
pub fn to_py(error: impl std::error::Error + 'static) -> PyErr {
    let text = message(&error);
    if is_io(&error) {
        PyOSError::new_err(text)
    } else {
        TunnelvisError::new_err(text)
    }
}

/// A [`TunnelvisError`] with `text` (an option the CLI would reject while parsing its flags).
pub fn invalid(text: impl Into<String>) -> PyErr {
    TunnelvisError::new_err(text.into())
}
