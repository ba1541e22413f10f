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

use std::collections::HashMap;
use std::path::Path;

use crate::error::{Error, Result};
use crate::grid::Grid;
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

impl Table {
    /// Parses `text`; `file` names it in errors.
    pub fn parse(text: &str, file: &str) -> Result<Self> {
        let text = text.strip_prefix('\u{feff}').unwrap_or(text);
        let mut lines = text
            .lines()
            .enumerate()
            .map(|(k, l)| (k + 1, l))
            .filter(|(_, l)| {
                let t = l.trim();
                !t.is_empty() && !t.starts_with('#')
            });
        let Some((hline, head)) = lines.next() else {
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
        let mut rows = Vec::new();
        let all_numeric = head_fields.iter().all(|f| parse_number(&f.text).is_some());
        let header: Vec<String> = if all_numeric {
            rows.push(Row {
                line: hline,
                fields: head_fields.clone(),
            });
            (0..head_fields.len())
                .map(|k| match k {
                    0 => "x".to_string(),
                    1 => "y".to_string(),
                    2 => "z".to_string(),
                    _ => format!("col{}", k + 1),
                })
                .collect()
        } else {
            head_fields.iter().map(|f| f.text.clone()).collect()
        };
        if !all_numeric {
            for (k, f) in head_fields.iter().enumerate() {
                if let Some(first) = head_fields[..k]
                    .iter()
                    .position(|g| g.text.trim().eq_ignore_ascii_case(f.text.trim()))
                {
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
            }
        }
        let width = header.len();
        for (line_no, line) in lines {
            let mut fields = split_fields(line, delim, file, line_no)?;
            // Fields past the header's: empty ones (trailing delimiters) are dropped, any other
            // is an error (it belongs to no column).
            if fields.len() > width {
                if let Some(extra) = fields[width..].iter().find(|f| !f.text.is_empty()) {
                    return Err(Error::Parse {
                        file: file.into(),
                        line: line_no,
                        column: extra.column,
                        message: format!(
                            "the line has {} fields but the header names {width} columns",
                            fields.len()
                        ),
                    });
                }
                fields.truncate(width);
            }
            rows.push(Row {
                line: line_no,
                fields,
            });
        }
        Ok(Self {
            file: file.into(),
            header,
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
        self.header
            .iter()
            .position(|h| h.trim().eq_ignore_ascii_case(name.trim()))
            .ok_or_else(|| Error::MissingColumn {
                file: self.file.clone(),
                name: name.into(),
                available: self.header.clone(),
            })
    }

    fn field<'a>(&self, row: &'a Row, col: usize) -> Result<&'a Field> {
        row.fields.get(col).ok_or_else(|| Error::Parse {
            file: self.file.clone(),
            line: row.line,
            column: row
                .fields
                .last()
                .map_or(1, |f| f.column + f.text.chars().count()),
            message: format!(
                "missing field {:?} (column {} of {}); the line has {} fields",
                self.header[col],
                col + 1,
                self.header.len(),
                row.fields.len()
            ),
        })
    }

    fn number(&self, row: &Row, col: usize, allow_missing: bool) -> Result<f64> {
        let f = self.field(row, col)?;
        if allow_missing && (f.text.is_empty() || f.text.eq_ignore_ascii_case("nan")) {
            return Ok(f64::NAN);
        }
        let err = |message: String| Error::Parse {
            file: self.file.clone(),
            line: row.line,
            column: f.column,
            message,
        };
        match parse_number(&f.text) {
            Some(v) if v.is_nan() => Err(err(format!(
                "{} is NaN; a value is required here",
                self.header[col]
            ))),
            Some(v) if v.is_infinite() => Err(err(format!("{} is infinite", self.header[col]))),
            Some(v) => Ok(v),
            None => Err(err(format!(
                "expected a number for {:?}, found {:?}",
                self.header[col], f.text
            ))),
        }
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
    let (cx, cy) = (table.column(x)?, table.column(y)?);
    let others: Vec<&String> = table
        .header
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
                file: table.file.clone(),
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
            file: table.file.clone(),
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
        file: table.file.clone(),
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
            file: table.file.clone(),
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

/// Reads a grid CSV written by [`write_grid_csv`] or by another program (see the module docs).
pub fn read_grid_csv(path: &Path, spec: &ColumnSpec) -> Result<Grid> {
    grid_from_table(&Table::read(path)?, spec)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::samples::RowFilter;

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
