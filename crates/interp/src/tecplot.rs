//! Tecplot ASCII data files (ordered zones, `F=POINT` / `DATAPACKING=POINT` or `BLOCK`), as
//! distributed for the ONERA M6 wing (`ONERAb114.tec`).
//!
//! Recognised records: `TITLE = "…"`, `VARIABLES = "A", "B", …` (names may continue on the
//! following lines), `ZONE` with `T="…"`, `I=`, `J=`, `K=`, `F=` / `DATAPACKING=`, followed by
//! `I·J·K·(number of variables)` numbers separated by blanks or commas, over as many lines as
//! needed; `n*value` repeats a value n times, Fortran `D` exponents are accepted; lines starting
//! with `#` are comments. Other records (TEXT, GEOMETRY, …) are errors naming the line.
//!
//! [`TecplotData::samples`] picks the x, y, z variables by name (case-insensitive) and keeps
//! the points passing every [`RowFilter`]; e.g. the ONERA upper surface is
//! `X/L`, `Y/b`, `Cp` with the filter `Z/L>=0` (Z/L is the surface ordinate, positive on the
//! upper surface), or `zone` filters such as `zone<=4` (the 1-based zone number is available as
//! the pseudo-variable `zone`).

use std::path::Path;

use crate::error::{Error, Result};
use crate::samples::{ColumnSpec, RowFilter, Sample, Samples, parse_number};

/// Most numbers a file may hold in all its zones together, counting each `n*value` as n.
/// Repeat counts let a few bytes declare any number of values, so the text length alone cannot
/// bound memory; 2²⁴ numbers (16.8 M, about 0.7 GB of parsed rows at worst) is far beyond any
/// tap file (the ONERA M6 file has 1355) and still fits in memory.
pub const MAX_NUMBERS: usize = 1 << 24;

/// One zone: its title and its points (one row of values per point, in variable order).
#[derive(Debug, Clone, PartialEq)]
pub struct Zone {
    /// `T="…"`, empty if absent.
    pub title: String,
    /// Points × variables.
    pub rows: Vec<Vec<f64>>,
    /// 1-based line where each point's data starts.
    pub lines: Vec<usize>,
}

/// A parsed Tecplot file.
#[derive(Debug, Clone, PartialEq)]
pub struct TecplotData {
    /// File name used in messages.
    pub file: String,
    /// `TITLE`, empty if absent.
    pub title: String,
    /// Variable names.
    pub variables: Vec<String>,
    /// The zones in file order.
    pub zones: Vec<Zone>,
}

struct Lexer<'a> {
    file: &'a str,
}

impl Lexer<'_> {
    fn err(&self, line: usize, column: usize, message: impl Into<String>) -> Error {
        Error::Parse {
            file: self.file.into(),
            line,
            column,
            message: message.into(),
        }
    }
}

/// Splits `KEY=VALUE` pairs of a ZONE line (values may be quoted).
fn zone_attributes(text: &str) -> Vec<(String, String)> {
    let mut out = Vec::new();
    let chars: Vec<char> = text.chars().collect();
    let mut k = 0;
    while k < chars.len() {
        while k < chars.len() && (chars[k].is_whitespace() || chars[k] == ',') {
            k += 1;
        }
        let ks = k;
        while k < chars.len() && chars[k] != '=' && !chars[k].is_whitespace() && chars[k] != ',' {
            k += 1;
        }
        let key: String = chars[ks..k].iter().collect();
        while k < chars.len() && chars[k].is_whitespace() {
            k += 1;
        }
        if k >= chars.len() || chars[k] != '=' {
            if !key.is_empty() {
                out.push((key.to_ascii_uppercase(), String::new()));
            }
            continue;
        }
        k += 1;
        while k < chars.len() && chars[k].is_whitespace() {
            k += 1;
        }
        let mut value = String::new();
        if k < chars.len() && chars[k] == '"' {
            k += 1;
            while k < chars.len() && chars[k] != '"' {
                value.push(chars[k]);
                k += 1;
            }
            k += 1;
        } else {
            while k < chars.len() && !chars[k].is_whitespace() && chars[k] != ',' {
                value.push(chars[k]);
                k += 1;
            }
        }
        out.push((key.to_ascii_uppercase(), value));
    }
    out
}

fn quoted_names(text: &str) -> Vec<String> {
    let mut names = Vec::new();
    let mut rest = text;
    if rest.contains('"') {
        while let Some(a) = rest.find('"') {
            let after = &rest[a + 1..];
            let Some(b) = after.find('"') else { break };
            names.push(after[..b].trim().to_string());
            rest = &after[b + 1..];
        }
    } else {
        names.extend(
            rest.split([',', ' ', '\t'])
                .filter(|s| !s.is_empty())
                .map(|s| s.to_string()),
        );
    }
    names
}

fn keyword(line: &str) -> Option<(String, &str)> {
    let t = line.trim_start();
    let word: String = t.chars().take_while(|c| c.is_ascii_alphabetic()).collect();
    if word.is_empty() {
        return None;
    }
    let rest = &t[word.len()..];
    let after = rest.trim_start();
    let upper = word.to_ascii_uppercase();
    match upper.as_str() {
        "TITLE" | "VARIABLES" if after.starts_with('=') => Some((upper, &after[1..])),
        "ZONE" => Some((upper, rest)),
        _ if after.starts_with('=')
            || [
                "TEXT",
                "GEOMETRY",
                "DATASETAUXDATA",
                "VARAUXDATA",
                "CUSTOMLABELS",
            ]
            .contains(&upper.as_str()) =>
        {
            Some((upper, rest))
        }
        _ => None,
    }
}

impl TecplotData {
    /// Parses Tecplot ASCII text; `file` names it in errors.
    pub fn parse(text: &str, file: &str) -> Result<Self> {
        Self::parse_limited(text, file, MAX_NUMBERS)
    }

    /// [`parse`](Self::parse) with at most `max_numbers` numbers in the file.
    fn parse_limited(text: &str, file: &str, max_numbers: usize) -> Result<Self> {
        let lx = Lexer { file };
        let text = text.strip_prefix('\u{feff}').unwrap_or(text);
        let lines: Vec<&str> = text.lines().collect();
        let mut data = Self {
            file: file.into(),
            title: String::new(),
            variables: Vec::new(),
            zones: Vec::new(),
        };
        let mut k = 0;
        // Numbers of the zones read so far (each ≤ MAX_NUMBERS in total).
        let mut numbers_so_far = 0usize;
        while k < lines.len() {
            let line_no = k + 1;
            let line = lines[k];
            let t = line.trim();
            if t.is_empty() || t.starts_with('#') {
                k += 1;
                continue;
            }
            let Some((kw, rest)) = keyword(line) else {
                return Err(lx.err(
                    line_no,
                    1,
                    format!(
                        "expected TITLE, VARIABLES or ZONE, found {:?}",
                        t.chars().take(30).collect::<String>()
                    ),
                ));
            };
            match kw.as_str() {
                "TITLE" => {
                    data.title = quoted_names(rest).first().cloned().unwrap_or_default();
                    k += 1;
                }
                "VARIABLES" => {
                    let mut names = quoted_names(rest);
                    k += 1;
                    // Continuation lines hold only quoted names.
                    while k < lines.len() && lines[k].trim_start().starts_with('"') {
                        names.extend(quoted_names(lines[k]));
                        k += 1;
                    }
                    if names.is_empty() {
                        return Err(lx.err(line_no, 1, "VARIABLES lists no names"));
                    }
                    data.variables = names;
                }
                "ZONE" => {
                    if data.variables.is_empty() {
                        return Err(lx.err(
                            line_no,
                            1,
                            "ZONE before VARIABLES: the variable names are unknown",
                        ));
                    }
                    let mut attrs = zone_attributes(rest);
                    k += 1;
                    // Zone headers may continue on lines that start with a KEY= attribute.
                    while k < lines.len() {
                        let next = lines[k].trim_start();
                        let starts_number = next.starts_with(|c: char| {
                            c.is_ascii_digit() || c == '-' || c == '+' || c == '.'
                        });
                        if next.is_empty()
                            || starts_number
                            || keyword(lines[k]).is_some_and(|(w, _)| w == "ZONE")
                            || !next.contains('=')
                        {
                            break;
                        }
                        attrs.extend(zone_attributes(next));
                        k += 1;
                    }
                    let get =
                        |key: &str| attrs.iter().find(|(a, _)| a == key).map(|(_, v)| v.clone());
                    let dim = |key: &str| -> Result<usize> {
                        match get(key) {
                            None => Ok(1),
                            Some(v) => v.parse::<usize>().map_err(|_| {
                                lx.err(line_no, 1, format!("ZONE {key}={v:?} is not a count"))
                            }),
                        }
                    };
                    let (ni, nj, nk) = (dim("I")?, dim("J")?, dim("K")?);
                    if get("N").is_some()
                        || get("E").is_some()
                        || get("ZONETYPE").is_some_and(|z| !z.eq_ignore_ascii_case("ORDERED"))
                    {
                        return Err(lx.err(
                            line_no,
                            1,
                            "finite-element zones are not supported; only ordered (I, J, K) zones",
                        ));
                    }
                    let packing = get("DATAPACKING")
                        .or_else(|| get("F"))
                        .unwrap_or_else(|| "POINT".into())
                        .to_ascii_uppercase();
                    let block = match packing.as_str() {
                        "POINT" => false,
                        "BLOCK" => true,
                        other => {
                            return Err(lx.err(
                                line_no,
                                1,
                                format!("ZONE F={other}: expected POINT or BLOCK"),
                            ));
                        }
                    };
                    let nv = data.variables.len();
                    let too_big = || {
                        lx.err(
                            line_no,
                            1,
                            format!("ZONE I={ni}, J={nj}, K={nk} is too large"),
                        )
                    };
                    let npts = ni
                        .checked_mul(nj)
                        .and_then(|v| v.checked_mul(nk))
                        .ok_or_else(too_big)?;
                    let need = npts.checked_mul(nv).ok_or_else(too_big)?;
                    if need > max_numbers - numbers_so_far {
                        return Err(lx.err(
                            line_no,
                            1,
                            format!(
                                "ZONE I={ni}, J={nj}, K={nk} with {nv} variables declares {need} numbers; \
                                 a file may hold at most {max_numbers} (with {numbers_so_far} in the zones before)"
                            ),
                        ));
                    }
                    numbers_so_far += need;
                    // Reserve no more than the text can hold: every number takes ≥ 2 bytes.
                    let cap = need.min(text.len() / 2 + 1);
                    let mut values: Vec<f64> = Vec::with_capacity(cap);
                    let mut starts: Vec<usize> = Vec::with_capacity(cap);
                    while values.len() < need {
                        if k >= lines.len() {
                            return Err(lx.err(lines.len().max(1), 1, format!("zone {} ends early: {} of {} numbers ({} points × {} variables)", data.zones.len() + 1, values.len(), need, npts, nv)));
                        }
                        let l = lines[k];
                        if l.trim_start().starts_with('#') {
                            k += 1;
                            continue;
                        }
                        let mut col = 0;
                        for tok in l.split(|c: char| c.is_whitespace() || c == ',') {
                            let column = col + 1;
                            col += tok.len() + 1;
                            if tok.is_empty() {
                                continue;
                            }
                            let (count, v) = match tok.split_once('*') {
                                Some((c, v)) => (c.parse::<usize>().ok(), parse_number(v)),
                                None => (Some(1), parse_number(tok)),
                            };
                            let (Some(count), Some(v)) = (count, v) else {
                                return Err(lx.err(
                                    k + 1,
                                    column,
                                    format!(
                                        "expected a number in zone {}, found {tok:?}",
                                        data.zones.len() + 1
                                    ),
                                ));
                            };
                            if values.len() + count > need {
                                return Err(lx.err(
                                    k + 1,
                                    column,
                                    format!(
                                        "zone {} has more than {need} numbers",
                                        data.zones.len() + 1
                                    ),
                                ));
                            }
                            for _ in 0..count {
                                values.push(v);
                                starts.push(k + 1);
                            }
                        }
                        k += 1;
                    }
                    let (rows, lines_of) = if block {
                        let rows = (0..npts)
                            .map(|p| (0..nv).map(|v| values[v * npts + p]).collect())
                            .collect();
                        (rows, (0..npts).map(|p| starts[p]).collect())
                    } else {
                        (
                            values.chunks(nv).map(|c| c.to_vec()).collect(),
                            (0..npts).map(|p| starts[p * nv]).collect(),
                        )
                    };
                    data.zones.push(Zone {
                        title: get("T").unwrap_or_default(),
                        rows,
                        lines: lines_of,
                    });
                }
                other => {
                    return Err(lx.err(line_no, 1, format!("{other} records are not supported")));
                }
            }
        }
        if data.zones.is_empty() {
            return Err(lx.err(lines.len().max(1), 1, "no ZONE with data"));
        }
        Ok(data)
    }

    /// Reads and parses a file.
    pub fn read(path: &Path) -> Result<Self> {
        let text = crate::csv::read_text(path)?;
        Self::parse(&text, &path.display().to_string())
    }

    fn variable(&self, name: &str) -> Result<usize> {
        if name.eq_ignore_ascii_case("zone") {
            return Ok(usize::MAX);
        }
        self.variables
            .iter()
            .position(|v| v.trim().eq_ignore_ascii_case(name.trim()))
            .ok_or_else(|| {
                let mut available = self.variables.clone();
                available.push("zone".into());
                Error::MissingColumn {
                    file: self.file.clone(),
                    name: name.into(),
                    available,
                }
            })
    }

    /// Scattered samples from variables `spec`, over all zones, keeping the points that pass
    /// every filter (numeric comparisons on the variables, or on `zone`, the 1-based zone number).
    pub fn samples(&self, spec: &ColumnSpec, filters: &[RowFilter]) -> Result<Samples> {
        let (vx, vy, vz) = (
            self.variable(&spec.x)?,
            self.variable(&spec.y)?,
            self.variable(&spec.z)?,
        );
        let fv: Vec<usize> = filters
            .iter()
            .map(|f| self.variable(&f.column))
            .collect::<Result<_>>()?;
        let mut points = Vec::new();
        let mut origins = Vec::new();
        for (zi, zone) in self.zones.iter().enumerate() {
            let pick = |row: &[f64], v: usize| {
                if v == usize::MAX {
                    (zi + 1) as f64
                } else {
                    row[v]
                }
            };
            for (row, &line) in zone.rows.iter().zip(&zone.lines) {
                if filters
                    .iter()
                    .zip(&fv)
                    .all(|(f, &v)| f.accepts(&pick(row, v).to_string()))
                {
                    points.push(Sample {
                        x: pick(row, vx),
                        y: pick(row, vy),
                        z: pick(row, vz),
                    });
                    origins.push(format!("{}:{line}", self.file));
                }
            }
        }
        Samples::with_origins(points, origins)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const SMALL: &str = "TITLE = \"t\"\nVARIABLES = \"NP\", \"X/L\",\n \"Y/b\", \"Z/L\", \"Cp\"\nZONE T=\"Section  1\", I =   3, j=1, F=POINT\n 1 0.1 0.2 -0.01 0.5\n 2 0.2 0.2 0.02 -0.3\n 3 0.3 0.2 0.0 1.5D-01\nZONE T=\"b\", I=2, F=BLOCK\n1 2\n0.5 0.6 0.4 0.4 2*0.01\n-1 -2\n";

    #[test]
    fn point_and_block_zones_and_filters() {
        let d = TecplotData::parse(SMALL, "s.tec").unwrap();
        assert_eq!(d.variables, ["NP", "X/L", "Y/b", "Z/L", "Cp"]);
        assert_eq!(d.zones.len(), 2);
        assert_eq!(d.zones[0].title, "Section  1");
        assert_eq!(
            d.zones[1].rows,
            vec![
                vec![1.0, 0.5, 0.4, 0.01, -1.0],
                vec![2.0, 0.6, 0.4, 0.01, -2.0]
            ]
        );
        let spec = ColumnSpec {
            x: "x/l".into(),
            y: "Y/B".into(),
            z: "cp".into(),
        };
        let up = d
            .samples(&spec, &[RowFilter::parse("Z/L>=0").unwrap()])
            .unwrap();
        assert_eq!(up.len(), 4);
        assert_eq!(
            up.points()[1],
            Sample {
                x: 0.3,
                y: 0.2,
                z: 0.15
            }
        );
        assert_eq!(up.origin(0), "s.tec:6");
        let z2 = d
            .samples(&spec, &[RowFilter::parse("zone=2").unwrap()])
            .unwrap();
        assert_eq!(z2.len(), 2);
    }

    #[test]
    fn errors_have_positions() {
        let e = TecplotData::parse("VARIABLES = \"a\" \"b\"\nZONE I=2\n1 2\n3 x\n", "e.tec")
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("e.tec:4:3:"), "{e}");
        let e = TecplotData::parse("VARIABLES = \"a\" \"b\"\nZONE I=2\n1 2\n3\n", "e.tec")
            .unwrap_err()
            .to_string();
        assert!(e.contains("ends early"), "{e}");
        assert!(TecplotData::parse("ZONE I=2\n1 2\n", "e.tec").is_err());
        assert!(TecplotData::parse("VARIABLES = \"a\"\nZONE N=3, E=1\n", "e.tec").is_err());
        assert!(TecplotData::parse("hello\n", "e.tec").is_err());
    }

    /// `n*value` repeats are bounded like plain numbers: a 60-byte file cannot declare 10⁹ values
    /// (before, the text-length cap on the reservation did not apply to repeats, and this
    /// expanded to 16 GB).
    #[test]
    fn repeat_counts_cannot_declare_more_than_the_limit() {
        let huge = "VARIABLES = x, y, z\nZONE I=1000000000, F=BLOCK\n3000000000*0\n";
        let e = TecplotData::parse(huge, "r.tec").unwrap_err().to_string();
        assert!(
            e.starts_with("r.tec:2:1: ZONE I=1000000000, J=1, K=1"),
            "{e}"
        );
        assert!(e.contains(&format!("at most {MAX_NUMBERS}")), "{e}");
        // Zones add up: two zones of 2/3 of the limit each are too many together.
        let two = "VARIABLES = x, y, z\nZONE I=2, F=BLOCK\n6*0\nZONE I=2, F=BLOCK\n6*0\n";
        assert!(TecplotData::parse_limited(two, "two.tec", 12).is_ok());
        let e = TecplotData::parse_limited(two, "two.tec", 11)
            .unwrap_err()
            .to_string();
        assert!(e.starts_with("two.tec:4:1:"), "{e}");
        assert!(e.contains("at most 11 (with 6 in the zones before)"), "{e}");
        // A repeat within a zone's count still works.
        let ok = "VARIABLES = x, y, z\nZONE I=4, F=BLOCK\n4*1 0 1 0 1 4*2.5\n";
        let d = TecplotData::parse(ok, "ok.tec").unwrap();
        assert_eq!(d.zones[0].rows[3], vec![1.0, 1.0, 2.5]);
    }

    #[test]
    fn reads_the_onera_file() {
        let path = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../../fixtures/data/ONERAb114.tec"
        );
        let Ok(d) = TecplotData::read(Path::new(path)) else {
            panic!("shared data missing at {path}");
        };
        assert_eq!(d.zones.len(), 7);
        let total: usize = d.zones.iter().map(|z| z.rows.len()).sum();
        assert_eq!(total, 271);
        let spec = ColumnSpec {
            x: "X/L".into(),
            y: "Y/b".into(),
            z: "Cp".into(),
        };
        let up = d
            .samples(&spec, &[RowFilter::parse("Z/L>=0").unwrap()])
            .unwrap();
        assert_eq!(up.len(), 185);
    }
}
