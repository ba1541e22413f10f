//! Scattered samples `(x, y, z)`: the pressure taps of report §2.1, plus the row filter and
//! column choice shared by the [`crate::csv`] and [`crate::tecplot`] readers.
//!
//! **Duplicates** (choice recorded): two samples at the same `(x, y)` are an error by default
//! ([`DuplicatePolicy::Reject`]), naming both origins; [`DuplicatePolicy::Average`] merges them
//! into one sample with the mean z (Akima's method cannot take two values at one point).

use crate::error::{Error, Result};

/// `((xmin, xmax), (ymin, ymax))` of positions (infinite bounds for none).
pub(crate) fn bounds(points: impl IntoIterator<Item = (f64, f64)>) -> ((f64, f64), (f64, f64)) {
    points.into_iter().fold(
        (
            (f64::INFINITY, f64::NEG_INFINITY),
            (f64::INFINITY, f64::NEG_INFINITY),
        ),
        |((a, b), (c, d)), (x, y)| ((a.min(x), b.max(x)), (c.min(y), d.max(y))),
    )
}

/// One scattered sample.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Sample {
    /// Abscissa.
    pub x: f64,
    /// Ordinate.
    pub y: f64,
    /// Value (pressure coefficient, …).
    pub z: f64,
}

/// What to do with samples that share a position.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum DuplicatePolicy {
    /// Stop with [`Error::DuplicatePoint`] naming both samples (default).
    #[default]
    Reject,
    /// Replace them by one sample with the arithmetic mean of their z values.
    Average,
}

/// A set of scattered samples, each with an origin label (`file:line` or `sample #k`) for
/// error messages. All coordinates and values are finite.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Samples {
    points: Vec<Sample>,
    origins: Vec<String>,
}

impl Samples {
    /// Samples from points; errors on a non-finite coordinate or value.
    pub fn new(points: Vec<Sample>) -> Result<Self> {
        let origins = (0..points.len()).map(|k| format!("sample #{k}")).collect();
        Self::with_origins(points, origins)
    }

    /// Samples from parallel `x`, `y`, `z` slices.
    pub fn from_xyz(x: &[f64], y: &[f64], z: &[f64]) -> Result<Self> {
        if x.len() != y.len() || x.len() != z.len() {
            return Err(Error::LengthMismatch(format!(
                "{} x, {} y, {} z values",
                x.len(),
                y.len(),
                z.len()
            )));
        }
        Self::new(
            x.iter()
                .zip(y)
                .zip(z)
                .map(|((&x, &y), &z)| Sample { x, y, z })
                .collect(),
        )
    }

    /// Samples with an origin label each (used by the file readers).
    pub fn with_origins(points: Vec<Sample>, origins: Vec<String>) -> Result<Self> {
        if points.len() != origins.len() {
            return Err(Error::LengthMismatch(format!(
                "{} points, {} origins",
                points.len(),
                origins.len()
            )));
        }
        for (p, o) in points.iter().zip(&origins) {
            for (what, v) in [("x", p.x), ("y", p.y), ("z", p.z)] {
                if !v.is_finite() {
                    return Err(Error::NotFinite {
                        what,
                        value: v,
                        location: o.clone(),
                    });
                }
            }
        }
        Ok(Self { points, origins })
    }

    /// The samples in input order.
    pub fn points(&self) -> &[Sample] {
        &self.points
    }
    /// Where sample `k` came from.
    pub fn origin(&self, k: usize) -> &str {
        &self.origins[k]
    }
    /// Number of samples.
    pub fn len(&self) -> usize {
        self.points.len()
    }
    /// `true` if there are no samples.
    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }
    /// `((xmin, xmax), (ymin, ymax))`, `None` when empty.
    pub fn bounding_box(&self) -> Option<((f64, f64), (f64, f64))> {
        let first = self.points.first()?;
        Some(self.points.iter().fold(
            ((first.x, first.x), (first.y, first.y)),
            |((a, b), (c, d)), p| ((a.min(p.x), b.max(p.x)), (c.min(p.y), d.max(p.y))),
        ))
    }

    /// The samples sorted lexicographically by `(x, y)` with duplicates handled per `policy`.
    /// Sorting makes everything downstream (triangulation, grids) independent of input order.
    pub fn sorted_unique(&self, policy: DuplicatePolicy) -> Result<Vec<Sample>> {
        let mut order: Vec<usize> = (0..self.points.len()).collect();
        let p = &self.points;
        order.sort_by(|&a, &b| {
            p[a].x
                .total_cmp(&p[b].x)
                .then(p[a].y.total_cmp(&p[b].y))
                .then(a.cmp(&b))
        });
        let mut out: Vec<Sample> = Vec::with_capacity(p.len());
        let mut k = 0;
        while k < order.len() {
            let first = order[k];
            let mut sum = p[first].z;
            let mut count = 1usize;
            let mut next = k + 1;
            while next < order.len()
                && p[order[next]].x == p[first].x
                && p[order[next]].y == p[first].y
            {
                if policy == DuplicatePolicy::Reject {
                    return Err(Error::DuplicatePoint {
                        x: p[first].x,
                        y: p[first].y,
                        first: self.origins[first].clone(),
                        second: self.origins[order[next]].clone(),
                    });
                }
                // Summation in input order (order is stable within ties), so the mean does not
                // depend on how the input was shuffled beyond the duplicates' own order.
                sum += p[order[next]].z;
                count += 1;
                next += 1;
            }
            out.push(Sample {
                x: p[first].x,
                y: p[first].y,
                z: sum / count as f64,
            });
            k = next;
        }
        Ok(out)
    }
}

/// A comparison in a [`RowFilter`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FilterOp {
    /// `=` or `==`: numeric equality when both sides are numbers, else text equality.
    Eq,
    /// `!=`.
    Ne,
    /// `<` (numeric).
    Lt,
    /// `<=` (numeric).
    Le,
    /// `>` (numeric).
    Gt,
    /// `>=` (numeric).
    Ge,
}

/// A row filter `COLUMN OP VALUE`, e.g. `surface=upper` or `Z/L>=0`: only rows for which it
/// holds are read. Several filters must all hold.
#[derive(Debug, Clone, PartialEq)]
pub struct RowFilter {
    /// Column (or Tecplot variable) name, matched case-insensitively.
    pub column: String,
    /// The comparison.
    pub op: FilterOp,
    /// The right-hand side as written.
    pub value: String,
}

impl RowFilter {
    /// Parses `COLUMN OP VALUE` with OP one of `= == != < <= > >=`.
    pub fn parse(text: &str) -> Result<Self> {
        const OPS: [(&str, FilterOp); 7] = [
            ("==", FilterOp::Eq),
            ("!=", FilterOp::Ne),
            ("<=", FilterOp::Le),
            (">=", FilterOp::Ge),
            ("=", FilterOp::Eq),
            ("<", FilterOp::Lt),
            (">", FilterOp::Gt),
        ];
        let pos = text.find(['=', '!', '<', '>']).ok_or_else(|| {
            Error::InvalidParameter(format!(
                "filter {text:?}: expected COLUMN OP VALUE with OP one of = != < <= > >="
            ))
        })?;
        let rest = &text[pos..];
        let (sym, op) = OPS
            .iter()
            .find(|(s, _)| rest.starts_with(s))
            .ok_or_else(|| {
                Error::InvalidParameter(format!("filter {text:?}: unknown operator at {rest:?}"))
            })?;
        let column = text[..pos].trim().to_string();
        let value = rest[sym.len()..].trim().to_string();
        if column.is_empty() || value.is_empty() {
            return Err(Error::InvalidParameter(format!(
                "filter {text:?}: column and value must not be empty"
            )));
        }
        let filter = Self {
            column,
            op: *op,
            value,
        };
        if !matches!(filter.op, FilterOp::Eq | FilterOp::Ne) && filter.value.parse::<f64>().is_err()
        {
            return Err(Error::InvalidParameter(format!(
                "filter {text:?}: {sym} needs a number on the right"
            )));
        }
        Ok(filter)
    }

    /// Whether a field with text `field` passes.
    pub fn accepts(&self, field: &str) -> bool {
        let field = field.trim();
        let nums = (parse_number(field), parse_number(&self.value));
        match (self.op, nums) {
            (FilterOp::Eq, (Some(a), Some(b))) => a == b,
            (FilterOp::Ne, (Some(a), Some(b))) => a != b,
            (FilterOp::Eq, _) => field == self.value,
            (FilterOp::Ne, _) => field != self.value,
            (op, (Some(a), Some(b))) => match op {
                FilterOp::Lt => a < b,
                FilterOp::Le => a <= b,
                FilterOp::Gt => a > b,
                _ => a >= b,
            },
            _ => false,
        }
    }
}

/// Parses a number as written in data files: Rust/C syntax plus Fortran `D` exponents.
pub(crate) fn parse_number(s: &str) -> Option<f64> {
    let s = s.trim();
    if let Ok(v) = s.parse::<f64>() {
        return Some(v);
    }
    if s.contains(['d', 'D']) {
        return s.replace(['d', 'D'], "e").parse().ok();
    }
    None
}

/// Which columns hold x, y and z (case-insensitive names).
#[derive(Debug, Clone, PartialEq)]
pub struct ColumnSpec {
    /// Column of x (default `x`).
    pub x: String,
    /// Column of y (default `y`).
    pub y: String,
    /// Column of z (default `z`).
    pub z: String,
}

impl Default for ColumnSpec {
    fn default() -> Self {
        Self {
            x: "x".into(),
            y: "y".into(),
            z: "z".into(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn filters_parse_and_compare() {
        let f = RowFilter::parse("surface=upper").unwrap();
        assert!(f.accepts("upper") && !f.accepts("lower"));
        let g = RowFilter::parse("Z/L >= 0").unwrap();
        assert_eq!(g.column, "Z/L");
        assert!(
            g.accepts("0.0") && g.accepts("2.9e-3") && !g.accepts("-1e-5") && !g.accepts("abc")
        );
        assert!(RowFilter::parse("x<1.5").unwrap().accepts("1.4"));
        assert!(RowFilter::parse("section != 3").unwrap().accepts("3.5"));
        assert!(RowFilter::parse("x<abc").is_err());
        assert!(RowFilter::parse("novalue").is_err());
        assert!(RowFilter::parse("=3").is_err());
    }

    #[test]
    fn duplicates_rejected_or_averaged() {
        let s = Samples::from_xyz(&[1.0, 0.0, 1.0], &[2.0, 0.0, 2.0], &[1.0, 5.0, 3.0]).unwrap();
        let e = s.sorted_unique(DuplicatePolicy::Reject).unwrap_err();
        assert!(
            e.to_string().contains("sample #0") && e.to_string().contains("sample #2"),
            "{e}"
        );
        let u = s.sorted_unique(DuplicatePolicy::Average).unwrap();
        assert_eq!(
            u,
            vec![
                Sample {
                    x: 0.0,
                    y: 0.0,
                    z: 5.0
                },
                Sample {
                    x: 1.0,
                    y: 2.0,
                    z: 2.0
                }
            ]
        );
        assert!(Samples::from_xyz(&[f64::NAN], &[0.0], &[0.0]).is_err());
    }
}
