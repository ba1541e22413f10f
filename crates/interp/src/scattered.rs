//! Scattered samples from a file of either supported format: Tecplot ASCII ([`crate::tecplot`])
//! or delimited text ([`crate::csv`]). The format is detected here, once, for every caller.

use std::path::Path;

use crate::csv::{Table, read_text};
use crate::error::Result;
use crate::samples::{ColumnSpec, RowFilter, Samples};
use crate::tecplot::TecplotData;

/// Whether a file is Tecplot ASCII: its extension is `.tec`, `.plt` or `.dat`, or its first
/// line that is neither blank nor a `#` comment starts with the record `TITLE`, `VARIABLES` or
/// `ZONE` (followed by `=`, a blank, or a `ZONE` key such as `T`/`I`).
pub fn is_tecplot(path: &Path, text: &str) -> bool {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .unwrap_or("")
        .to_ascii_lowercase();
    if matches!(ext.as_str(), "tec" | "plt" | "dat") {
        return true;
    }
    let first = text
        .trim_start_matches('\u{feff}')
        .lines()
        .map(str::trim)
        .find(|l| !l.is_empty() && !l.starts_with('#'))
        .unwrap_or("")
        .to_ascii_uppercase();
    ["TITLE", "VARIABLES", "ZONE"].iter().any(|k| {
        first.starts_with(k)
            && first[k.len()..]
                .trim_start()
                .starts_with(['=', ' ', 'T', 'I'])
    })
}

/// Reads the samples in columns (or Tecplot variables) `spec` of the rows passing every filter,
/// from a Tecplot or delimited-text file ([`is_tecplot`] decides). Errors name the file, line
/// and column.
pub fn read_scattered(path: &Path, spec: &ColumnSpec, filters: &[RowFilter]) -> Result<Samples> {
    let text = read_text(path)?;
    let name = path.display().to_string();
    if is_tecplot(path, &text) {
        TecplotData::parse(&text, &name)?.samples(spec, filters)
    } else {
        Table::parse(&text, &name)?.samples(spec, filters)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn detection_by_extension_or_first_record() {
        assert!(is_tecplot(Path::new("a.TEC"), "x,y,z"));
        assert!(is_tecplot(Path::new("a.txt"), "# c\n\nVARIABLES = x y z\n"));
        assert!(is_tecplot(Path::new("a"), "\u{feff}ZONE I=3\n"));
        assert!(is_tecplot(Path::new("a"), "title = \"t\"\n"));
        assert!(!is_tecplot(Path::new("a.csv"), "x,y,z\n"));
        assert!(!is_tecplot(Path::new("a.csv"), "zones,y,z\n"));
        assert!(!is_tecplot(Path::new("a.csv"), "titles y z\n"));
    }
}
