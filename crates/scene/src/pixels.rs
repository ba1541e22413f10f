//! Pixels plotted one by one, each with its own colour: the report's "software line drawing"
//! (§2.4: "lines are drawn point by point using the RASTER WRITE commands, for each point
//! along the line, specifying the color"). A producer rasterises its lines itself (e.g. with
//! [`crate::bresenham`]) and hands the pixels over; sinks paint exactly these pixels. The
//! `tek4115` encoder sends each run of horizontally adjacent pixels as SET PIXEL BEAM POSITION
//! + RASTER WRITE ([`horizontal_runs`] is the grouping both sides share).

/// One plotted pixel: column `x`, row `y` counted from the bottom (scene coordinates), colour
/// index.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct PixelPoint {
    /// Pixel column.
    pub x: u32,
    /// Pixel row from the bottom.
    pub y: u32,
    /// Colour-map index of this pixel.
    pub color: u8,
}

/// A list of pixels painted in order (later pixels overwrite earlier ones).
#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct PixelPath {
    /// The pixels, in painting order.
    pub points: Vec<PixelPoint>,
}

/// A run of horizontally adjacent pixels of one row, left to right: `(x_left, y, colours)`.
pub type HorizontalRun = (u32, u32, Vec<u8>);

/// One maximal run of [`horizontal_runs`] as a span of the path's points, without copying
/// its colours (the `tek4115` encoder reuses one buffer for all of them).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RunSpan {
    /// Column of the run's left pixel.
    pub x_left: u32,
    /// Row of the run.
    pub y: u32,
    /// The run's points are `points[start..end]`, in painting order.
    pub start: usize,
    /// End (exclusive) of the run's points.
    pub end: usize,
    /// The points go right to left (their colours read left to right are reversed).
    pub reversed: bool,
}

impl RunSpan {
    /// Replace `colors` with the run's colours, left to right.
    pub fn colors_into(&self, points: &[PixelPoint], colors: &mut Vec<u8>) {
        colors.clear();
        let run = &points[self.start..self.end];
        if self.reversed {
            colors.extend(run.iter().rev().map(|p| p.color));
        } else {
            colors.extend(run.iter().map(|p| p.color));
        }
    }
}

/// The runs of [`horizontal_runs`] as spans of `points`, in order.
pub fn run_spans(points: &[PixelPoint]) -> impl Iterator<Item = RunSpan> + '_ {
    let mut k = 0;
    std::iter::from_fn(move || {
        let first = *points.get(k)?;
        let mut step = 0i64; // +1 right, −1 left, 0 undecided
        let mut last = first;
        let mut m = k + 1;
        while m < points.len() {
            let p = points[m];
            let dx = i64::from(p.x) - i64::from(last.x);
            if p.y != first.y || dx.abs() != 1 || (step != 0 && dx != step) {
                break;
            }
            step = dx;
            last = p;
            m += 1;
        }
        let span = RunSpan {
            x_left: if step < 0 { last.x } else { first.x },
            y: first.y,
            start: k,
            end: m,
            reversed: step < 0,
        };
        k = m;
        Some(span)
    })
}

/// Split `points` into maximal runs of consecutive points on one row with consecutive columns
/// (in either direction; a right-to-left run is returned left to right with its colours
/// reversed, which paints the same pixels because they are distinct). A point repeated on the
/// same pixel starts a new run, so painting order is kept.
pub fn horizontal_runs(points: &[PixelPoint]) -> Vec<HorizontalRun> {
    run_spans(points)
        .map(|r| {
            let mut colors = Vec::with_capacity(r.end - r.start);
            r.colors_into(points, &mut colors);
            (r.x_left, r.y, colors)
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn p(x: u32, y: u32, color: u8) -> PixelPoint {
        PixelPoint { x, y, color }
    }

    #[test]
    fn runs_follow_rows_in_both_directions() {
        let pts = [
            p(3, 1, 1),
            p(4, 1, 2),
            p(5, 1, 3),
            p(6, 2, 4),
            p(5, 2, 5),
            p(4, 2, 6),
        ];
        assert_eq!(
            horizontal_runs(&pts),
            vec![(3, 1, vec![1, 2, 3]), (4, 2, vec![6, 5, 4])]
        );
        // a vertical line: one run per pixel
        let v = [p(0, 0, 1), p(0, 1, 1), p(0, 2, 1)];
        assert_eq!(horizontal_runs(&v).len(), 3);
        // direction change splits
        let z = [p(0, 0, 1), p(1, 0, 1), p(0, 0, 2)];
        assert_eq!(horizontal_runs(&z).len(), 2);
    }
}
