//! Delimited text tables (CSV, TSV, semicolon or whitespace separated) for scattered samples and
//! grids.
//!
//! Reading rules: an optional UTF-8 byte-order mark is skipped; blank lines and lines whose
//! first non-blank character is `#` are ignored; the first remaining line is the header (column
//! names). The delimiter is `,` if the header has one, else `;`, else a tab if the header has
//! tabs and no spaces (TSV), else runs of whitespace. Fields may be double-quoted (`""` inside quotes is a quote). A first line made
//! only of numbers is taken as data, with columns named `x, y, z, col4, col5, …`.
//! Errors name the file, the 1-based line and the 1-based character column of the field.
//!
//! Grid files ([`write_grid_csv`], [`read_grid_csv`]) have one row per node, header `x,y,z`,
//! written **x fastest** (all nodes of the first y, then the next y); `z` is `NaN` (written) or
//! empty/`NaN` (read) where the node has no value. Numbers are written in Rust's shortest
//! round-trip form, so writing and reading a grid gives back the same bits. Reading accepts the
//! rows in any order and checks that they form a complete lattice.
//!
//! Two readers apply these rules: [`Table`] keeps every row's fields (for taps, filters and
//! `info`); [`GridText`] reads a grid without them — lines split by the `csv` crate, numbers
//! parsed by `fast-float2`, chunks of lines on all cores, rows already in lattice order placed
//! without sorting — with the same values and the same errors (lines with quotes or non-ASCII
//! text go through the table's own splitter). A repeated column name is found in one pass over
//! the header (a hash of the case-folded names), so a header of millions of columns costs its
//! length.

use std::collections::HashMap;
use std::path::Path;

use crate::error::{Error, Result};
use crate::grid::Grid;
use rayon::prelude::*;

use crate::samples::{ColumnSpec, RowFilter, Sample, Samples, parse_number};

/// Reads a whole text file. Errors name the file; bytes that are not UTF-8 are reported at
/// their 1-based line and column (counted in bytes from the line start), a directory as such.
pub fn read_text(path: &Path) -> Result<String> {
    let io = |source| Error::Io {
        path: path.into(),
        source,
    };
    if path.is_dir() {
        return Err(io(std::io::Error::new(
            std::io::ErrorKind::IsADirectory,
            "is a directory, not a file",
        )));
    }
    // a FIFO would block the read until a writer comes, a device never ends (issue 23)
    if std::fs::metadata(path).is_ok_and(|m| !m.is_file()) {
        return Err(io(crate::error::not_regular()));
    }
    let bytes = std::fs::read(path).map_err(io)?;
    String::from_utf8(bytes).map_err(|e| {
        let upto = &e.as_bytes()[..e.utf8_error().valid_up_to()];
        let line = upto.iter().filter(|&&b| b == b'\n').count() + 1;
        let column = upto.iter().rev().take_while(|&&b| b != b'\n').count() + 1;
        Error::Parse {
            file: path.display().to_string(),
            line,
            column,
            message: "not valid UTF-8 text".into(),
        }
    })
}

/// One field of a data line and the character column where it starts.
#[derive(Debug, Clone, PartialEq)]
pub struct Field {
    /// The text, trimmed, quotes removed.
    pub text: String,
    /// 1-based character column.
    pub column: usize,
}

/// A data line.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    /// 1-based line number in the file.
    pub line: usize,
    /// The fields.
    pub fields: Vec<Field>,
}

/// A parsed text table: header names and data rows.
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    /// File name used in error messages.
    pub file: String,
    /// Column names.
    pub header: Vec<String>,
    /// Data rows in file order.
    pub rows: Vec<Row>,
}

#[derive(Clone, Copy, PartialEq)]
enum Delimiter {
    Char(char),
    Whitespace,
}

fn split_fields(line: &str, delim: Delimiter, file: &str, line_no: usize) -> Result<Vec<Field>> {
    if line.is_ascii() && !line.contains('"') {
        return Ok(split_plain_ascii(line, delim));
    }
    split_fields_general(line, delim, file, line_no)
}

/// [`split_fields_general`] for the common line: ASCII (so a byte index is a character index)
/// and without quotes (so no field can fail). It walks the bytes in place instead of
/// collecting the characters and pushing them one by one; the fields, their trimming and their
/// columns are the same (a unit test compares both on many lines).
fn split_plain_ascii(line: &str, delim: Delimiter) -> Vec<Field> {
    let bytes = line.as_bytes();
    let n = bytes.len();
    let mut fields = Vec::with_capacity(4);
    let is_ws = |c: u8| c == b' ' || c == b'\t' || c == b'\r';
    let mut k = 0;
    match delim {
        Delimiter::Whitespace => loop {
            while k < n && is_ws(bytes[k]) {
                k += 1;
            }
            if k == n {
                break;
            }
            let start = k;
            while k < n && !is_ws(bytes[k]) {
                k += 1;
            }
            fields.push(Field {
                text: line[start..k].trim().to_string(),
                column: start + 1,
            });
        },
        Delimiter::Char(d) => {
            // an ASCII line holds no non-ASCII delimiter: one field, as the general walk finds
            let d = u8::try_from(d).ok().filter(u8::is_ascii);
            loop {
                while k < n
                    && (bytes[k] == b' '
                        || bytes[k] == b'\r'
                        || (bytes[k] == b'\t' && d != Some(b'\t')))
                {
                    k += 1;
                }
                let start = k;
                while k < n && Some(bytes[k]) != d {
                    k += 1;
                }
                fields.push(Field {
                    text: line[start..k].trim().to_string(),
                    column: start + 1,
                });
                if k >= n {
                    break;
                }
                k += 1; // the delimiter
            }
        }
    }
    fields
}

/// Splits one line into fields: any characters, quoted fields with `""` escapes.
fn split_fields_general(
    line: &str,
    delim: Delimiter,
    file: &str,
    line_no: usize,
) -> Result<Vec<Field>> {
    let chars: Vec<char> = line.chars().collect();
    let mut fields = Vec::new();
    let mut k = 0;
    let n = chars.len();
    let is_ws = |c: char| c == ' ' || c == '\t' || c == '\r';
    loop {
        if delim == Delimiter::Whitespace {
            while k < n && is_ws(chars[k]) {
                k += 1;
            }
            if k == n {
                break;
            }
        } else {
            while k < n
                && (chars[k] == ' '
                    || chars[k] == '\r'
                    || (chars[k] == '\t' && delim != Delimiter::Char('\t')))
            {
                k += 1;
            }
        }
        let start = k;
        let mut text = String::new();
        if k < n && chars[k] == '"' {
            k += 1;
            loop {
                if k == n {
                    return Err(Error::Parse {
                        file: file.into(),
                        line: line_no,
                        column: start + 1,
                        message: "unterminated quoted field".into(),
                    });
                }
                if chars[k] == '"' {
                    if k + 1 < n && chars[k + 1] == '"' {
                        text.push('"');
                        k += 2;
                        continue;
                    }
                    k += 1;
                    break;
                }
                text.push(chars[k]);
                k += 1;
            }
            while k < n && is_ws(chars[k]) {
                k += 1;
            }
            let at_end = match delim {
                Delimiter::Whitespace => true,
                Delimiter::Char(d) => k == n || chars[k] == d,
            };
            if !at_end {
                return Err(Error::Parse {
                    file: file.into(),
                    line: line_no,
                    column: k + 1,
                    message: "unexpected text after a closing quote".into(),
                });
            }
        } else {
            while k < n {
                let c = chars[k];
                let stop = match delim {
                    Delimiter::Whitespace => is_ws(c),
                    Delimiter::Char(d) => c == d,
                };
                if stop {
                    break;
                }
                text.push(c);
                k += 1;
            }
            text = text.trim().to_string();
        }
        fields.push(Field {
            text,
            column: start + 1,
        });
        match delim {
            Delimiter::Whitespace => {}
            Delimiter::Char(_) => {
                if k >= n {
                    break;
                }
                k += 1; // the delimiter
            }
        }
    }
    Ok(fields)
}

/// The lines of `text` numbered from `first`, without their line break (`\n`, and a `\r`
/// before it), skipping blank lines and lines whose first non-blank character is `#`.
fn data_lines(text: &str, first: usize) -> impl Iterator<Item = (usize, &str)> {
    text.lines()
        .enumerate()
        .map(move |(k, l)| (k + first, l))
        .filter(|(_, l)| {
            let t = l.trim();
            !t.is_empty() && !t.starts_with('#')
        })
}

/// A column name compared and hashed ignoring ASCII case (as `eq_ignore_ascii_case`).
#[derive(Clone, Copy)]
struct Folded<'a>(&'a str);

impl PartialEq for Folded<'_> {
    fn eq(&self, other: &Self) -> bool {
        self.0.eq_ignore_ascii_case(other.0)
    }
}

impl Eq for Folded<'_> {}

impl std::hash::Hash for Folded<'_> {
    fn hash<H: std::hash::Hasher>(&self, state: &mut H) {
        for b in self.0.bytes() {
            state.write_u8(b.to_ascii_lowercase());
        }
        state.write_u8(0xff);
    }
}

/// A table's header line, parsed (module docs): the rules shared by [`Table`] and
/// [`GridText`].
struct Header<'a> {
    /// The text after the byte-order mark.
    text: &'a str,
    names: Vec<String>,
    delim: Delimiter,
    /// Byte offset in `text` of the line after the header line.
    body: usize,
    /// Line number of that line.
    first_body_line: usize,
    /// The header line itself as a data row, when it is all numbers.
    data_header: Option<Row>,
}

impl<'a> Header<'a> {
    fn parse(text: &'a str, file: &str) -> Result<Self> {
        let text = text.strip_prefix('\u{feff}').unwrap_or(text);
        // the first line that is neither blank nor a comment, with the offset after it
        let mut offset = 0;
        let mut found = None;
        for (k, raw) in text.split_inclusive('\n').enumerate() {
            let line = raw.strip_suffix('\n').unwrap_or(raw);
            let line = line.strip_suffix('\r').unwrap_or(line);
            offset += raw.len();
            let t = line.trim();
            if !t.is_empty() && !t.starts_with('#') {
                found = Some((k + 1, line));
                break;
            }
        }
        let Some((hline, head)) = found else {
            return Err(Error::Parse {
                file: file.into(),
                line: 1,
                column: 1,
                message: "no header line: the file is empty".into(),
            });
        };
        // Tabs delimit only a header without spaces (a TSV); a header mixing tabs and spaces is
        // whitespace-separated.
        let delim = if head.contains(',') {
            Delimiter::Char(',')
        } else if head.contains(';') {
            Delimiter::Char(';')
        } else if head.contains('\t') && !head.trim().contains(' ') {
            Delimiter::Char('\t')
        } else {
            Delimiter::Whitespace
        };
        let head_fields = split_fields(head, delim, file, hline)?;
        let all_numeric = head_fields.iter().all(|f| parse_number(&f.text).is_some());
        let (names, data_header): (Vec<String>, _) = if all_numeric {
            let names = (0..head_fields.len())
                .map(|k| match k {
                    0 => "x".to_string(),
                    1 => "y".to_string(),
                    2 => "z".to_string(),
                    _ => format!("col{}", k + 1),
                })
                .collect();
            let row = Row {
                line: hline,
                fields: head_fields,
            };
            (names, Some(row))
        } else {
            // names seen so far, folded as eq_ignore_ascii_case folds them: one pass, so a
            // header of millions of columns costs its length, not its length squared
            let mut seen: HashMap<Folded, usize> = HashMap::with_capacity(head_fields.len());
            for (k, f) in head_fields.iter().enumerate() {
                let key = Folded(f.text.trim());
                if let Some(&first) = seen.get(&key) {
                    return Err(Error::Parse {
                        file: file.into(),
                        line: hline,
                        column: f.column,
                        message: format!(
                            "column {} {:?} repeats column {} {:?} (names are compared ignoring case)",
                            k + 1,
                            f.text,
                            first + 1,
                            head_fields[first].text
                        ),
                    });
                }
                seen.insert(key, k);
            }
            drop(seen);
            (head_fields.into_iter().map(|f| f.text).collect(), None)
        };
        Ok(Self {
            text,
            names,
            delim,
            body: offset,
            first_body_line: hline + 1,
            data_header,
        })
    }
}

/// `fields` of a data line with the fields past the header's `width` removed: empty ones
/// (trailing delimiters) are dropped, any other is an error (it belongs to no column).
fn check_width(
    mut fields: Vec<Field>,
    width: usize,
    file: &str,
    line: usize,
) -> Result<Vec<Field>> {
    if fields.len() > width {
        if let Some(extra) = fields[width..].iter().find(|f| !f.text.is_empty()) {
            return Err(too_many_fields(
                file,
                line,
                extra.column,
                fields.len(),
                width,
            ));
        }
        fields.truncate(width);
    }
    Ok(fields)
}

fn too_many_fields(file: &str, line: usize, column: usize, fields: usize, width: usize) -> Error {
    Error::Parse {
        file: file.into(),
        line,
        column,
        message: format!("the line has {fields} fields but the header names {width} columns"),
    }
}

/// Field `col` of `row`, or the error naming the column and where the line ends.
fn row_field<'a>(file: &str, header: &[String], row: &'a Row, col: usize) -> Result<&'a Field> {
    row.fields.get(col).ok_or_else(|| Error::Parse {
        file: file.into(),
        line: row.line,
        column: row
            .fields
            .last()
            .map_or(1, |f| f.column + f.text.chars().count()),
        message: format!(
            "missing field {:?} (column {} of {}); the line has {} fields",
            header[col],
            col + 1,
            header.len(),
            row.fields.len()
        ),
    })
}

/// The number in field `f` (at `line`) of column `name`: finite, or NaN for an empty or `NaN`
/// field when `allow_missing`.
fn field_number(
    file: &str,
    name: &str,
    line: usize,
    f: &Field,
    allow_missing: bool,
) -> Result<f64> {
    number_at(
        file,
        name,
        line,
        f.column,
        &f.text,
        allow_missing,
        parse_number(&f.text),
    )
}

/// [`field_number`] with the parse already made (`parsed`).
fn number_at(
    file: &str,
    name: &str,
    line: usize,
    column: usize,
    text: &str,
    allow_missing: bool,
    parsed: Option<f64>,
) -> Result<f64> {
    if allow_missing && (text.is_empty() || text.eq_ignore_ascii_case("nan")) {
        return Ok(f64::NAN);
    }
    let err = |message: String| Error::Parse {
        file: file.into(),
        line,
        column,
        message,
    };
    match parsed {
        Some(v) if v.is_nan() => Err(err(format!("{name} is NaN; a value is required here"))),
        Some(v) if v.is_infinite() => Err(err(format!("{name} is infinite"))),
        Some(v) => Ok(v),
        None => Err(err(format!(
            "expected a number for {name:?}, found {text:?}"
        ))),
    }
}

/// A number as [`parse_number`] reads it, parsed by `fast-float2` first (the same grammar for
/// decimal numbers, `inf` and `nan`; anything it refuses, such as Fortran `D` exponents, goes to
/// [`parse_number`]).
fn fast_number(text: &[u8]) -> Option<f64> {
    match fast_float2::parse::<f64, _>(text) {
        Ok(v) => Some(v),
        Err(_) => std::str::from_utf8(text).ok().and_then(parse_number),
    }
}

/// The whitespace `str::trim` removes, for ASCII text.
fn is_blank(b: u8) -> bool {
    matches!(b, b' ' | b'\t' | b'\n' | b'\x0b' | b'\x0c' | b'\r')
}

fn trim_blank(mut b: &[u8]) -> &[u8] {
    while let [first, rest @ ..] = b {
        if !is_blank(*first) {
            break;
        }
        b = rest;
    }
    while let [rest @ .., last] = b {
        if !is_blank(*last) {
            break;
        }
        b = rest;
    }
    b
}

/// A delimited text file's header and text, for reading a grid without building a [`Table`]
/// of rows: the grid CSV path of the map commands (`tunnelvis mesh`, `contour`), where the
/// file can be large. The same rules, values and errors as [`Table::parse`] followed by
/// [`grid_from_table`].
///
/// Data lines are split by the `csv` crate (one record per line, no quoting) and numbers
/// parsed by `fast-float2`; a line with a quote or a non-ASCII byte goes through
/// [`Table`]'s own field splitter, so quoted fields and their errors are exactly the table's.
/// Errors name the file, the 1-based line and the 1-based character column of the field.
pub struct GridText<'a> {
    /// File name used in error messages.
    pub file: String,
    /// Column names (as [`Table::header`]).
    pub header: Vec<String>,
    head: Header<'a>,
}

impl<'a> GridText<'a> {
    /// Parses the header of `text`; `file` names it in errors.
    pub fn parse(text: &'a str, file: &str) -> Result<Self> {
        let mut head = Header::parse(text, file)?;
        Ok(Self {
            file: file.into(),
            header: std::mem::take(&mut head.names),
            head,
        })
    }

    /// The value column besides `x` and `y` (as [`grid_value_column`]).
    pub fn value_column(&self, x: &str, y: &str) -> Result<String> {
        value_column_of(&self.file, &self.header, x, y)
    }

    /// The grid with node columns `spec` (as [`grid_from_table`]).
    pub fn grid(&self, spec: &ColumnSpec) -> Result<Grid> {
        let file = self.file.as_str();
        let header = &self.header;
        let col = |name: &str| column_of(file, header, name);
        let cols = [col(&spec.x)?, col(&spec.y)?, col(&spec.z)?];
        let width = header.len();
        let mut nodes = Vec::new();
        if let Some(first) = &self.head.data_header {
            nodes.push(self.row_node(&cols, first)?);
        }
        let body = &self.head.text[self.head.body..];
        let first_line = self.head.first_body_line;
        let delim = match self.head.delim {
            Delimiter::Char(d) if d.is_ascii() => d as u8,
            delim => {
                // runs of whitespace: the table's splitter, line by line
                for (line_no, line) in data_lines(body, first_line) {
                    let fields = check_width(
                        split_fields(line, delim, file, line_no)?,
                        width,
                        file,
                        line_no,
                    )?;
                    nodes.push(self.row_node(
                        &cols,
                        &Row {
                            line: line_no,
                            fields,
                        },
                    )?);
                }
                return assemble_grid(file, nodes);
            }
        };
        // chunks of whole lines, each with its first line number, read in parallel; the first
        // error in file order is the one reported
        let chunks = line_chunks(body, first_line, rayon::current_num_threads());
        let parts: Vec<Result<Vec<Node>>> = chunks
            .par_iter()
            .map(|&(chunk, line)| self.chunk_nodes(&cols, delim, chunk, line))
            .collect();
        for part in parts {
            nodes.extend(part?);
        }
        assemble_grid(file, nodes)
    }

    /// The nodes of `chunk`, whole data lines starting at line `first_line`, split at `delim`
    /// (module docs of [`GridText`]).
    fn chunk_nodes(
        &self,
        cols: &[usize; 3],
        delim: u8,
        chunk: &str,
        first_line: usize,
    ) -> Result<Vec<Node>> {
        let (file, header) = (self.file.as_str(), &self.header);
        let width = header.len();
        let mut nodes = Vec::with_capacity(chunk.len() / 24);
        // the csv reader drops a byte-order mark at the start of its input: a chunk whose first
        // line starts with one goes through the table's splitter (which keeps it, as a table
        // does), the rest through the reader
        let (chunk, first_line) = if chunk.starts_with('\u{feff}') {
            let end = chunk.find('\n').map_or(chunk.len(), |k| k + 1);
            for (line_no, line) in data_lines(&chunk[..end], first_line) {
                let fields = split_fields(line, self.head.delim, file, line_no)?;
                let fields = check_width(fields, width, file, line_no)?;
                nodes.push(self.row_node(
                    cols,
                    &Row {
                        line: line_no,
                        fields,
                    },
                )?);
            }
            (&chunk[end..], first_line + 1)
        } else {
            (chunk, first_line)
        };
        let skip_tab = delim != b'\t';
        let bytes = chunk.as_bytes();
        let mut reader = ::csv::ReaderBuilder::new()
            .has_headers(false)
            .flexible(true)
            .quoting(false)
            .delimiter(delim)
            .terminator(::csv::Terminator::Any(b'\n'))
            .from_reader(bytes);
        let mut record = ::csv::ByteRecord::new();
        loop {
            let more = reader
                .read_byte_record(&mut record)
                .map_err(|e| Error::Parse {
                    file: file.into(),
                    line: first_line,
                    column: 1,
                    message: format!("cannot split the text: {e}"),
                })?;
            if !more {
                break;
            }
            let (mut start, mut line_no) = record.position().map_or((0, first_line), |p| {
                (p.byte() as usize, first_line + p.line() as usize - 1)
            });
            // the reader skips empty lines but reports the record where they begin
            while chunk.as_bytes().get(start) == Some(&b'\n') {
                start += 1;
                line_no += 1;
            }
            let all = record.as_slice();
            if !all.is_ascii() || all.contains(&b'"') {
                // quotes or non-ASCII text: the table's splitter decides, with its errors
                let end = chunk[start..].find('\n').map_or(chunk.len(), |k| start + k);
                let line = chunk[start..end]
                    .strip_suffix('\r')
                    .unwrap_or(&chunk[start..end]);
                let t = line.trim();
                if t.is_empty() || t.starts_with('#') {
                    continue;
                }
                let fields = split_fields(line, self.head.delim, file, line_no)?;
                let fields = check_width(fields, width, file, line_no)?;
                nodes.push(self.row_node(
                    cols,
                    &Row {
                        line: line_no,
                        fields,
                    },
                )?);
                continue;
            }
            // a blank line is one blank field; a comment starts its first field with #
            let lead = record
                .get(0)
                .and_then(|f| f.iter().find(|&&b| !is_blank(b)));
            if lead == Some(&b'#') || (lead.is_none() && record.len() == 1) {
                continue;
            }
            // a plain ASCII line: fields straight from the record, columns from their offsets
            let n = record.len();
            let mut offset = 0;
            let mut located: [(usize, &[u8]); 3] = [(0, &[]); 3];
            let mut last = (1, 0);
            for (k, field) in record.iter().enumerate() {
                let lead = field
                    .iter()
                    .take_while(|&&b| b == b' ' || b == b'\r' || (skip_tab && b == b'\t'))
                    .count();
                let text = trim_blank(&field[lead..]);
                let column = offset + lead + 1;
                if k >= width && !text.is_empty() {
                    return Err(too_many_fields(file, line_no, column, n, width));
                }
                for (slot, &c) in cols.iter().enumerate() {
                    if c == k {
                        located[slot] = (column, text);
                    }
                }
                if k < width {
                    last = (column, text.len());
                }
                offset += field.len() + 1;
            }
            let mut v = [0.0; 3];
            for (slot, &c) in cols.iter().enumerate() {
                if c >= n.min(width) {
                    return Err(Error::Parse {
                        file: file.into(),
                        line: line_no,
                        column: last.0 + last.1,
                        message: format!(
                            "missing field {:?} (column {} of {}); the line has {} fields",
                            header[c],
                            c + 1,
                            width,
                            n.min(width)
                        ),
                    });
                }
                let (column, text) = located[slot];
                let missing = slot == 2 && (text.is_empty() || text.eq_ignore_ascii_case(b"nan"));
                v[slot] = match fast_number(text) {
                    _ if missing => f64::NAN,
                    Some(x) if x.is_finite() => x,
                    parsed => {
                        // ASCII bytes are UTF-8; the table's messages
                        let text = std::str::from_utf8(text).unwrap_or_default();
                        number_at(file, &header[c], line_no, column, text, slot == 2, parsed)?
                    }
                };
            }
            nodes.push((v[0], v[1], v[2], line_no));
        }
        Ok(nodes)
    }

    /// The node of a row split by [`Table`]'s splitter.
    fn row_node(&self, cols: &[usize; 3], row: &Row) -> Result<Node> {
        let mut v = [0.0; 3];
        for (k, &c) in cols.iter().enumerate() {
            let f = row_field(&self.file, &self.header, row, c)?;
            v[k] = field_number(&self.file, &self.header[c], row.line, f, k == 2)?;
        }
        Ok((v[0], v[1], v[2], row.line))
    }
}

/// A grid node as read: x, y, z and its line.
type Node = (f64, f64, f64, usize);

/// Smallest chunk of a grid file read on its own thread.
const MIN_CHUNK_BYTES: usize = 1 << 20;

/// `text` cut at line breaks into about `parts` chunks of at least [`MIN_CHUNK_BYTES`], each
/// with the number of its first line (`first` for the first).
fn line_chunks(text: &str, first: usize, parts: usize) -> Vec<(&str, usize)> {
    let target = (text.len() / parts.max(1)).max(MIN_CHUNK_BYTES);
    let mut out = Vec::new();
    let (mut start, mut line) = (0, first);
    while start < text.len() {
        let cut = (start + target).min(text.len());
        let end = text.as_bytes()[cut..]
            .iter()
            .position(|&b| b == b'\n')
            .map_or(text.len(), |k| cut + k + 1);
        let chunk = &text[start..end];
        out.push((chunk, line));
        line += chunk.bytes().filter(|&b| b == b'\n').count();
        start = end;
    }
    out
}

/// Index of column `name` in `header` (case-insensitive).
fn column_of(file: &str, header: &[String], name: &str) -> Result<usize> {
    header
        .iter()
        .position(|h| h.trim().eq_ignore_ascii_case(name.trim()))
        .ok_or_else(|| Error::MissingColumn {
            file: file.into(),
            name: name.into(),
            available: header.to_vec(),
        })
}

impl Table {
    /// Parses `text`; `file` names it in errors.
    pub fn parse(text: &str, file: &str) -> Result<Self> {
        let head = Header::parse(text, file)?;
        let width = head.names.len();
        let mut rows = Vec::new();
        if let Some(first) = head.data_header {
            rows.push(first);
        }
        for (line_no, line) in data_lines(&head.text[head.body..], head.first_body_line) {
            let fields = split_fields(line, head.delim, file, line_no)?;
            rows.push(Row {
                line: line_no,
                fields: check_width(fields, width, file, line_no)?,
            });
        }
        Ok(Self {
            file: file.into(),
            header: head.names,
            rows,
        })
    }

    /// Reads and parses a file.
    pub fn read(path: &Path) -> Result<Self> {
        let text = read_text(path)?;
        Self::parse(&text, &path.display().to_string())
    }

    /// Index of the column `name` (case-insensitive).
    pub fn column(&self, name: &str) -> Result<usize> {
        column_of(&self.file, &self.header, name)
    }

    fn field<'a>(&self, row: &'a Row, col: usize) -> Result<&'a Field> {
        row_field(&self.file, &self.header, row, col)
    }

    fn number(&self, row: &Row, col: usize, allow_missing: bool) -> Result<f64> {
        let f = self.field(row, col)?;
        field_number(&self.file, &self.header[col], row.line, f, allow_missing)
    }

    /// Rows passing every filter.
    fn filtered_rows<'a>(&'a self, filters: &[RowFilter]) -> Result<Vec<&'a Row>> {
        let cols: Vec<usize> = filters
            .iter()
            .map(|f| self.column(&f.column))
            .collect::<Result<_>>()?;
        let mut out = Vec::new();
        for row in &self.rows {
            let mut keep = true;
            for (f, &c) in filters.iter().zip(&cols) {
                keep &= f.accepts(&self.field(row, c)?.text);
            }
            if keep {
                out.push(row);
            }
        }
        Ok(out)
    }

    /// The scattered samples in columns `spec`, from rows passing all `filters`. Every x, y and
    /// z must be a finite number.
    pub fn samples(&self, spec: &ColumnSpec, filters: &[RowFilter]) -> Result<Samples> {
        let (cx, cy, cz) = (
            self.column(&spec.x)?,
            self.column(&spec.y)?,
            self.column(&spec.z)?,
        );
        let mut points = Vec::new();
        let mut origins = Vec::new();
        for row in self.filtered_rows(filters)? {
            points.push(Sample {
                x: self.number(row, cx, false)?,
                y: self.number(row, cy, false)?,
                z: self.number(row, cz, false)?,
            });
            origins.push(format!("{}:{}", self.file, row.line));
        }
        Samples::with_origins(points, origins)
    }
}

/// Reads scattered samples from a delimited text file (see the module docs).
pub fn read_samples_csv(path: &Path, spec: &ColumnSpec, filters: &[RowFilter]) -> Result<Samples> {
    Table::read(path)?.samples(spec, filters)
}

/// Writes a grid as CSV (header `x,y,z`, x fastest, `NaN` for missing values; see the module
/// docs) into `w`, row by row. The caller owns the file (the CLI writes it atomically).
pub fn write_grid_csv(grid: &Grid, w: &mut impl std::io::Write) -> std::io::Result<()> {
    write_grid_csv_named(grid, "z", w)
}

/// The value name a grid header may carry: a name that is empty or would break the header
/// (comma, quote, line break) or collide with `x`/`y` is written as `z`.
fn header_value_name(value_name: &str) -> &str {
    let name = value_name.trim();
    if name.is_empty()
        || name.contains([',', '"', '\n', '\r', '\t'])
        || name.eq_ignore_ascii_case("x")
        || name.eq_ignore_ascii_case("y")
    {
        "z"
    } else {
        name
    }
}

/// [`write_grid_csv`] with the value column called `value_name` (header `x,y,<value_name>`), so
/// a grid of `cp` stays `cp` through `grid` and `refine` (and a contour map's default title).
/// A name that is empty or would break the header (comma, quote, line break) is written as `z`.
pub fn write_grid_csv_named(
    grid: &Grid,
    value_name: &str,
    w: &mut impl std::io::Write,
) -> std::io::Result<()> {
    writeln!(w, "x,y,{}", header_value_name(value_name))?;
    for (j, &y) in grid.y().iter().enumerate() {
        for (i, &x) in grid.x().iter().enumerate() {
            let z = grid.z(i, j);
            if z.is_nan() {
                writeln!(w, "{x},{y},NaN")?;
            } else {
                writeln!(w, "{x},{y},{z}")?;
            }
        }
    }
    Ok(())
}

/// A grid as CSV text (what [`write_grid_csv`] writes).
pub fn grid_to_csv(grid: &Grid) -> String {
    grid_to_csv_named(grid, "z")
}

/// A grid as CSV text with the value column called `value_name` ([`write_grid_csv_named`]).
pub fn grid_to_csv_named(grid: &Grid, value_name: &str) -> String {
    let mut bytes = Vec::with_capacity(grid.nx() * grid.ny() * 40 + 8 + value_name.len());
    write_grid_csv_named(grid, value_name, &mut bytes).expect("writing to memory cannot fail");
    String::from_utf8(bytes).expect("the CSV is UTF-8")
}

/// The value column of a grid table whose node columns are `x` and `y`: the only other column,
/// or, when there are several, the one called `z`. This is how a grid written by
/// [`grid_to_csv_named`] is read back without being told its value name.
pub fn grid_value_column(table: &Table, x: &str, y: &str) -> Result<String> {
    value_column_of(&table.file, &table.header, x, y)
}

/// [`grid_value_column`] of a header.
fn value_column_of(file: &str, header: &[String], x: &str, y: &str) -> Result<String> {
    let (cx, cy) = (column_of(file, header, x)?, column_of(file, header, y)?);
    let others: Vec<&String> = header
        .iter()
        .enumerate()
        .filter(|&(i, _)| i != cx && i != cy)
        .map(|(_, h)| h)
        .collect();
    match others[..] {
        [one] => Ok(one.trim().to_string()),
        _ => others
            .iter()
            .find(|h| h.trim().eq_ignore_ascii_case("z"))
            .map(|h| h.trim().to_string())
            .ok_or_else(|| Error::Parse {
                file: file.into(),
                line: 1,
                column: 1,
                message: format!(
                    "cannot tell the grid's value column: besides {x:?} and {y:?} the header has {others:?} (want exactly one, or one called z)"
                ),
            }),
    }
}

/// A grid from a parsed table with node columns `spec` (rows in any order; a complete lattice
/// is required; empty or `NaN` z means missing).
pub fn grid_from_table(table: &Table, spec: &ColumnSpec) -> Result<Grid> {
    let (cx, cy, cz) = (
        table.column(&spec.x)?,
        table.column(&spec.y)?,
        table.column(&spec.z)?,
    );
    let mut nodes = Vec::with_capacity(table.rows.len());
    for row in &table.rows {
        nodes.push((
            table.number(row, cx, false)?,
            table.number(row, cy, false)?,
            table.number(row, cz, true)?,
            row.line,
        ));
    }
    assemble_grid(&table.file, nodes)
}

/// The lattice of `nodes` `(x, y, z, line)` (any order; complete, without duplicates).
fn assemble_grid(file: &str, nodes: Vec<Node>) -> Result<Grid> {
    if let Some(grid) = lattice_in_order(&nodes) {
        return Ok(grid);
    }
    let distinct = |k: usize| {
        let mut v: Vec<f64> = nodes
            .iter()
            .map(|n| if k == 0 { n.0 } else { n.1 })
            .collect();
        // equal under total_cmp means equal bits: an unstable sort gives the same vector
        v.sort_unstable_by(f64::total_cmp);
        v.dedup();
        v
    };
    let (xs, ys) = (distinct(0), distinct(1));
    if nodes.is_empty() {
        return Err(Error::Parse {
            file: file.into(),
            line: 1,
            column: 1,
            message: "the grid file has no nodes".into(),
        });
    }
    // Index every node first: the lattice `xs × ys` can be far larger than the file (n rows
    // can name n distinct x and n distinct y), so nothing of size nx·ny is allocated before the
    // rows are known to fill it exactly.
    let nx = xs.len();
    let lattice = nx.checked_mul(ys.len());
    // Node (i, j) of the lattice of every node: both searches succeed, xs and ys were built
    // from these very values.
    let index = |x: f64, y: f64| {
        (
            xs.partition_point(|&t| t < x),
            ys.partition_point(|&t| t < y),
        )
    };
    let duplicate = |x: f64, y: f64, line: usize, first_line: usize| Error::DuplicateNode {
        file: file.into(),
        line,
        first_line,
        x,
        y,
    };
    if let Some(size) = lattice.filter(|&l| l <= nodes.len()) {
        // The lattice is no larger than the file: a dense table of first lines (0 = none yet)
        // finds the same first duplicate as the map below, without hashing every node.
        let mut first_line_at = vec![0usize; size];
        let mut z = vec![f64::NAN; nodes.len()];
        for &(x, y, v, line) in &nodes {
            let (i, j) = index(x, y);
            let slot = &mut first_line_at[j * nx + i];
            if *slot != 0 {
                return Err(duplicate(x, y, line, *slot));
            }
            *slot = line;
            z[j * nx + i] = v;
        }
        // no duplicate among nodes.len() ≥ nx·ny nodes: exactly the full lattice
        return Grid::new(xs, ys, z);
    }
    let mut line_of: HashMap<(usize, usize), usize> = HashMap::with_capacity(nodes.len());
    for &(x, y, _, line) in &nodes {
        let (i, j) = index(x, y);
        if let Some(&first_line) = line_of.get(&(i, j)) {
            return Err(duplicate(x, y, line, first_line));
        }
        line_of.insert((i, j), line);
    }
    // Distinct nodes: complete exactly when their count is nx·ny (never more).
    if lattice != Some(nodes.len()) {
        // Fewer nodes than lattice points, so a missing one is among the first nodes.len() + 1.
        let k = (0..=nodes.len())
            .find(|&k| !line_of.contains_key(&(k % nx, k / nx)))
            .unwrap_or(0);
        // the row whose x or y is shared by the fewest others: a jittered or stray node
        let mut count_x: HashMap<u64, usize> = HashMap::new();
        let mut count_y: HashMap<u64, usize> = HashMap::new();
        for n in &nodes {
            *count_x.entry(n.0.to_bits()).or_default() += 1;
            *count_y.entry(n.1.to_bits()).or_default() += 1;
        }
        let line = nodes
            .iter()
            .min_by_key(|n| count_x[&n.0.to_bits()].min(count_y[&n.1.to_bits()]))
            .map_or(1, |n| n.3);
        return Err(Error::IncompleteLattice {
            file: file.into(),
            line,
            x: xs[k % nx],
            y: ys[(k / nx).min(ys.len() - 1)],
            nx,
            ny: ys.len(),
            rows: nodes.len(),
        });
    }
    let mut z = vec![f64::NAN; nodes.len()];
    for &(x, y, v, _) in &nodes {
        let i = xs.partition_point(|&t| t < x);
        let j = ys.partition_point(|&t| t < y);
        z[j * nx + i] = v;
    }
    Grid::new(xs, ys, z)
}

/// The grid of `nodes` when they are already in lattice order — x strictly increasing along
/// the first row, every row repeating those x at one y, the rows' y strictly increasing, as
/// [`write_grid_csv`] writes them — without sorting or searching; `None` otherwise (then the
/// general assembly decides, with its errors). Such nodes have no duplicate and no gap, so the
/// grid is the one the general assembly makes.
fn lattice_in_order(nodes: &[Node]) -> Option<Grid> {
    let first_y = nodes.first()?.1;
    let nx = nodes
        .iter()
        .take_while(|n| n.1.to_bits() == first_y.to_bits())
        .count();
    if !nodes.len().is_multiple_of(nx) {
        return None;
    }
    let xs: Vec<f64> = nodes[..nx].iter().map(|n| n.0).collect();
    if xs.windows(2).any(|w| w[0] >= w[1]) {
        return None;
    }
    let mut ys = Vec::with_capacity(nodes.len() / nx);
    for row in nodes.chunks_exact(nx) {
        let y = row[0].1;
        if ys.last().is_some_and(|&last| last >= y) {
            return None;
        }
        if row
            .iter()
            .zip(&xs)
            .any(|(n, &x)| n.0.to_bits() != x.to_bits() || n.1.to_bits() != y.to_bits())
        {
            return None;
        }
        ys.push(y);
    }
    Grid::new(xs, ys, nodes.iter().map(|n| n.2).collect()).ok()
}

/// Reads a grid CSV written by [`write_grid_csv`] or by another program (see the module docs).
pub fn read_grid_csv(path: &Path, spec: &ColumnSpec) -> Result<Grid> {
    grid_from_table(&Table::read(path)?, spec)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::samples::RowFilter;

    /// The grid read through [`GridText`] (csv crate, fast-float2) and through a [`Table`].
    fn both_ways(text: &str) -> (Result<Grid>, Result<Grid>) {
        let spec = ColumnSpec::default();
        let table = Table::parse(text, "g.csv").and_then(|t| grid_from_table(&t, &spec));
        let fast = GridText::parse(text, "g.csv").and_then(|g| g.grid(&spec));
        (table, fast)
    }

    #[test]
    fn grid_text_reads_what_the_table_reads_with_the_same_errors() {
        let same = |text: &str| {
            let (t, f) = both_ways(text);
            match (&t, &f) {
                (Ok(a), Ok(b)) => {
                    assert_eq!((a.x(), a.y()), (b.x(), b.y()), "{text:?}");
                    let bits =
                        |g: &Grid| g.values().iter().map(|v| v.to_bits()).collect::<Vec<_>>();
                    assert_eq!(bits(a), bits(b), "{text:?}");
                }
                (Err(a), Err(b)) => assert_eq!(a.to_string(), b.to_string(), "{text:?}"),
                _ => panic!("{text:?}: table {t:?}, fast {f:?}"),
            }
            t
        };
        for ok in [
            "x,y,z\n0,0,1\n1,0,2\n0,1,3\n1,1,4\n",
            "\u{feff}# a grid\n\nx,y,z\r\n 0 , 0 ,1\r\n1,0,\r\n  # c\n0,1,NaN\n1,1,4e-3\n",
            "x;y;z\n0;0;1\n1;0;2\n0;1;3\n1;1;1.5D2\n",
            "x\ty\tz\n0\t0\t1\n1\t0\t2\n0\t1\t3\n1\t1\t4\n",
            "x y z\n0 0 1\n1   0 2\n\t0 1 3\n1 1 4\n",
            "0,0,1\n1,0,2\n0,1,3\n1,1,4\n",
            "\"x\",\"y\",\"z\"\n\"0\",0,1\n1,0,2\n0,1,3\n1,1,\"4\"\n",
            "x,y,z,\n0,0,1,,\n1,0,2\n0,1,3,\n1,1,inf0\n",
            "x,y,z\n0,0,1\n1,0,2\n0,1,3\n1,1,+.5\n",
            "x,y,z\n1,1,4\n0,1,3\n1,0,2\n0,0,nan\n",
            "x,y,zé\n0,0,1\n1,0,2\n0,1,3\n1,1,4\n",
        ] {
            let _ = same(ok);
        }
        for bad in [
            "x,y,z\n0,0,1\n1,abc,2\n",
            "\n# c\nx,y,z\r\n\n0,0,1\r\n  # c\r\n\r\n1,0,x\r\n",
            "x,y,z\n\n\n0,0,1\n   \n1,0\n",
            "x,y,z\n0,0,1\n\n\n1,0,x\n",
            // the tap_header fuzz target's finding: empty lines before a non-ASCII line with
            // too many fields (the grid reader took the empty line for the record and skipped it)
            "x,y,z\n0,0,10\n\n11,,,)1,,z\u{feff}& b1!,4\0\0\0,x2\0\0\0\0\0\x30\n",
            // its second: a data line starting with a byte-order mark (the csv reader dropped it)
            "# c\n\nx\ty\tz\tx_prm_m\n\u{feff}9\t3\t1\n",
            "x,y,z\n0,0,1\n1,NaN,2\n",
            "x,y,z\n0,0,1\n1,inf,2\n",
            "x,y,z\n0,0,1\n1,0\n",
            "x,y,z\n0,0,1\n1,0,2,3\n",
            "x,y,z\n0,0,1\n0,0,2\n",
            "x,y,z\n0,0,1\n1,0,2\n0,1,3\n",
            "x,y,z\n0,0,\"1\n",
            "x,y,z\n0,0,\"1\"2\n",
            "x,y,z\n0,0,1\n1,é,2\n",
            "x,y,z\n",
            "x,y,q\n0,0,1\n",
            "# only a comment\n",
            "x,y,x\n0,0,1\n",
        ] {
            assert!(same(bad).is_err(), "{bad:?}");
        }
    }

    /// A file of several chunks (read on several threads): the same grid, and an error in a
    /// late chunk names its own line.
    #[test]
    fn a_large_grid_in_chunks_reads_the_same_with_the_same_line_numbers() {
        let g = Grid::from_fn(
            linspace_for_test(0.0, 1.0, 400),
            linspace_for_test(-1.0, 1.0, 300),
            |x, y| (7.0 * x).sin() * y + 1.0 / 3.0,
        )
        .unwrap();
        let mut text = grid_to_csv(&g);
        assert!(text.len() > 3 * MIN_CHUNK_BYTES, "{}", text.len());
        assert!(line_chunks(&text, 2, 4).len() >= 3);
        let (t, f) = both_ways(&text);
        assert_eq!(t.unwrap(), f.unwrap());
        // a comment line early on shifts every later line; then a bad value near the end
        text.insert_str(6, "# moved\n\n");
        let at = text.len() - 200;
        let line_start = text[..at].rfind('\n').unwrap() + 1;
        text.insert_str(line_start, "0.5,oops,1\n");
        let want = text[..line_start].matches('\n').count() + 1;
        let (t, f) = both_ways(&text);
        let (t, f) = (t.unwrap_err().to_string(), f.unwrap_err().to_string());
        assert_eq!(t, f);
        assert!(f.starts_with(&format!("g.csv:{want}:5:")), "{f}");
    }

    fn linspace_for_test(a: f64, b: f64, n: usize) -> Vec<f64> {
        (0..n)
            .map(|k| a + (b - a) * k as f64 / (n - 1) as f64)
            .collect()
    }

    /// A header of a million columns is read in one pass (the repeated-name check was
    /// quadratic: about 5·10¹¹ comparisons), and a repeat among them is still found.
    #[test]
    fn a_header_of_a_million_columns_is_read_in_linear_time() {
        let n = 1_000_000;
        let mut text: String = (0..n).map(|k| format!("c{k},")).collect();
        text.push_str("x,y\n");
        let started = std::time::Instant::now();
        let head = GridText::parse(&text, "wide.csv").unwrap();
        assert_eq!(head.header.len(), n + 2);
        let t = Table::parse(&text, "wide.csv").unwrap();
        assert_eq!(t.header.len(), n + 2);
        text.push_str("1,2\n");
        assert!(Table::parse(&text, "wide.csv").is_ok());
        let repeated = format!("{}C7\n", &text[..text.find("x,y").unwrap()]);
        let e = GridText::parse(&repeated, "wide.csv")
            .err()
            .unwrap()
            .to_string();
        assert!(e.contains("repeats column 8 \"c7\""), "{e}");
        // generous: linear work is well under a second even on a loaded machine
        assert!(started.elapsed().as_secs() < 120, "{:?}", started.elapsed());
    }

    /// The `tap_header` fuzz target's first finding (a fault of the target's own bound, kept as a
    /// regression): a whitespace header whose fields are separated by tabs, a space and a bare
    /// carriage return, with NUL bytes inside names: both readers see the same seven names.
    #[test]
    fn a_header_split_at_a_bare_carriage_return() {
        let text = "# c\n\nx\ty\t:\tx_planform_m\0\0\x01\0\0\t\0a\r\0b\x01\0 \0c\n1\t2\t3\t4\n";
        let t = Table::parse(text, "f.txt").unwrap();
        let g = GridText::parse(text, "f.txt").unwrap();
        assert_eq!(t.header, g.header);
        assert_eq!(t.header.len(), 7);
        let (a, b) = both_ways(text);
        assert_eq!(a.unwrap_err().to_string(), b.unwrap_err().to_string());
    }

    #[test]
    fn fast_numbers_are_the_table_numbers() {
        for t in [
            "0",
            "-0",
            "1",
            "+1",
            "1.",
            ".5",
            "-.5e-3",
            "1e300",
            "1e400",
            "-1e400",
            "2.5E+10",
            "1d5",
            "1D-5",
            "nan",
            "NaN",
            "inf",
            "-Infinity",
            "",
            "1e",
            "e5",
            ".",
            "-",
            "1..2",
            "0x10",
            "1_000",
            "4.9e-324",
            "2.2250738585072014e-308",
            "1 2",
        ] {
            let (a, b) = (fast_number(t.as_bytes()), parse_number(t));
            assert_eq!(a.map(f64::to_bits), b.map(f64::to_bits), "{t:?}");
        }
    }

    #[test]
    fn the_plain_ascii_split_equals_the_general_one() {
        let pieces = [
            "", " ", "1", "-2.5e3", "x", " a b ", "\t", "\r", ",", ";", "  ,", "\x0b", "\x0c7",
            "1e", "nan", "y\t", ",,",
        ];
        let mut lines = Vec::new();
        for a in pieces {
            for b in pieces {
                for c in [",", ";", "\t", " ", "  \t"] {
                    lines.push(format!("{a}{c}{b}"));
                    lines.push(format!("{a}{c}{b}{c}{a}"));
                }
            }
        }
        for delim in [
            Delimiter::Char(','),
            Delimiter::Char(';'),
            Delimiter::Char('\t'),
            Delimiter::Whitespace,
        ] {
            for line in &lines {
                assert_eq!(
                    split_plain_ascii(line, delim),
                    split_fields_general(line, delim, "f", 1).unwrap(),
                    "{line:?}"
                );
            }
        }
    }

    #[test]
    fn bom_comments_blank_lines_and_named_columns() {
        let text = "\u{feff}# taps\n\nx,y,cp,surface\n0.1,0.2,-0.5,upper\n\n# skip me\n0.3,0.2,0.25,lower\n0.5, 0.4 ,1e-1,upper\n";
        let t = Table::parse(text, "t.csv").unwrap();
        let spec = ColumnSpec {
            z: "CP".into(),
            ..Default::default()
        };
        let s = t
            .samples(&spec, &[RowFilter::parse("surface=upper").unwrap()])
            .unwrap();
        assert_eq!(
            s.points(),
            &[
                Sample {
                    x: 0.1,
                    y: 0.2,
                    z: -0.5
                },
                Sample {
                    x: 0.5,
                    y: 0.4,
                    z: 0.1
                }
            ]
        );
        assert_eq!(s.origin(1), "t.csv:8");
    }

    #[test]
    fn whitespace_tab_quoted_and_headerless() {
        let t = Table::parse("  x   y\tz\n 1  2   3\n", "w.txt").unwrap();
        assert_eq!(
            t.samples(&ColumnSpec::default(), &[]).unwrap().points()[0],
            Sample {
                x: 1.0,
                y: 2.0,
                z: 3.0
            }
        );
        let q = Table::parse("\"x\",\"y\",\"z, in Pa\"\n1,2,\"3\"\n", "q.csv").unwrap();
        assert_eq!(q.header[2], "z, in Pa");
        let h = Table::parse("1 2 3\n4 5 6\n", "h.txt").unwrap();
        assert_eq!(h.samples(&ColumnSpec::default(), &[]).unwrap().len(), 2);
    }

    #[test]
    fn errors_name_file_line_and_column() {
        let t = Table::parse("x,y,z\n1,2,3\n1,abc,3\n", "bad.csv").unwrap();
        let e = t
            .samples(&ColumnSpec::default(), &[])
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("bad.csv:3:3:"), "{e}");
        let t = Table::parse("x,y,z\n1,2\n", "short.csv").unwrap();
        let e = t
            .samples(&ColumnSpec::default(), &[])
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("short.csv:2:"), "{e}");
        let e = Table::parse("x,y,q\n1,2,3\n", "m.csv")
            .unwrap()
            .samples(&ColumnSpec::default(), &[])
            .unwrap_err();
        assert!(matches!(e, Error::MissingColumn { .. }));
        let t = Table::parse("x,y,z\n1,2,NaN\n", "n.csv").unwrap();
        assert!(
            t.samples(&ColumnSpec::default(), &[])
                .unwrap_err()
                .to_string()
                .starts_with("n.csv:2:5")
        );
        assert!(Table::parse("x,y,z\n\"1,2,3\n", "u.csv").is_err());
    }

    /// A diagonal of n rows names n distinct x and n distinct y: an n × n lattice that must be
    /// rejected from the row count, without allocating n² nodes (here 200 000² ≈ 4·10¹⁰).
    #[test]
    fn a_diagonal_is_rejected_without_allocating_its_lattice() {
        let n = 200_000;
        let mut text = String::from("x,y,z\n");
        for k in 0..n {
            text.push_str(&format!("{k},{k},1\n"));
        }
        let e = grid_from_table(
            &Table::parse(&text, "diag.csv").unwrap(),
            &ColumnSpec::default(),
        )
        .unwrap_err();
        assert!(
            e.to_string()
                .contains("node (x = 1, y = 0) is missing (200000 x values × 200000 y values expected, 200000 rows found)"),
            "{e}"
        );
    }

    #[test]
    fn extra_fields_and_repeated_column_names_are_errors() {
        let e = Table::parse("x,y,z\n1,2,3\n1,2,3,4\n", "extra.csv").unwrap_err();
        assert_eq!(
            e.to_string(),
            "extra.csv:3:7: the line has 4 fields but the header names 3 columns"
        );
        let e = Table::parse("1 2 3\n4 5 6 7\n", "h.txt").unwrap_err();
        assert!(e.to_string().starts_with("h.txt:2:7:"), "{e}");
        // Trailing delimiters add only empty fields: accepted.
        let t = Table::parse("x,y,z\n1,2,3,,\n", "trail.csv").unwrap();
        assert_eq!(t.rows[0].fields.len(), 3);
        let e = Table::parse("x,Cp,y,cp\n1,2,3,4\n", "dup.csv").unwrap_err();
        assert_eq!(
            e.to_string(),
            "dup.csv:1:8: column 4 \"cp\" repeats column 2 \"Cp\" (names are compared ignoring case)"
        );
    }

    #[test]
    fn read_text_names_the_line_and_column_of_bad_bytes_and_refuses_folders() {
        let dir = std::env::temp_dir().join(format!("interp-read-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("bad.csv");
        std::fs::write(&p, b"x,y,z\n1,2,\xff\n").unwrap();
        let e = read_text(&p).unwrap_err().to_string();
        assert!(e.ends_with("bad.csv:2:5: not valid UTF-8 text"), "{e}");
        let e = read_text(&dir).unwrap_err();
        let chain = format!("{e}: {}", std::error::Error::source(&e).unwrap());
        assert!(chain.contains("is a directory"), "{chain}");
        let _ = std::fs::remove_dir_all(&dir);
    }

    #[test]
    fn grid_round_trip_any_order_and_lattice_checks() {
        let g = Grid::from_fn(vec![0.1, 0.35, 1.0], vec![-2.0, 7.25], |x, y| {
            if x > 0.9 && y > 7.0 {
                f64::NAN
            } else {
                x * y + 1.0 / 3.0
            }
        })
        .unwrap();
        let text = grid_to_csv(&g);
        let back = grid_from_table(
            &Table::parse(&text, "g.csv").unwrap(),
            &ColumnSpec::default(),
        )
        .unwrap();
        assert_eq!(back.x(), g.x());
        assert_eq!(back.y(), g.y());
        assert!(
            back.values()
                .iter()
                .zip(g.values())
                .all(|(a, b)| a.to_bits() == b.to_bits())
        );
        // reversed rows, empty z
        let mut lines: Vec<&str> = text.lines().skip(1).collect();
        lines.reverse();
        let shuffled = format!("x,y,z\n{}\n", lines.join("\n")).replace("NaN", "");
        let again = grid_from_table(
            &Table::parse(&shuffled, "r.csv").unwrap(),
            &ColumnSpec::default(),
        )
        .unwrap();
        assert_eq!(again.missing_count(), 1);
        // missing node
        let holes = "x,y,z\n0,0,1\n1,0,2\n0,1,3\n";
        let e = grid_from_table(
            &Table::parse(holes, "h.csv").unwrap(),
            &ColumnSpec::default(),
        )
        .unwrap_err();
        assert!(e.to_string().contains("x = 1, y = 1"), "{e}");
        let dup = "x,y,z\n0,0,1\n0,0,2\n";
        let e = grid_from_table(&Table::parse(dup, "d.csv").unwrap(), &ColumnSpec::default())
            .unwrap_err();
        assert!(e.to_string().starts_with("d.csv:3:"), "{e}");
        let dup = "x,y,z\n0,0,1\n1,0,1\n0,1,1\n1,1,1\n1,1,2\n";
        let e = grid_from_table(&Table::parse(dup, "d.csv").unwrap(), &ColumnSpec::default())
            .unwrap_err();
        assert!(e.to_string().starts_with("d.csv:6:"), "{e}");
    }
}
