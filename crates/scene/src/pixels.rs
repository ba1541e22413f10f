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

/// Split `points` into maximal runs of consecutive points on one row with consecutive columns
/// (in either direction; a right-to-left run is returned left to right with its colours
/// reversed, which paints the same pixels because they are distinct). A point repeated on the
/// same pixel starts a new run, so painting order is kept.
pub fn horizontal_runs(points: &[PixelPoint]) -> Vec<HorizontalRun> {
    let mut out: Vec<HorizontalRun> = Vec::new();
    let mut k = 0;
    while k < points.len() {
        let first = points[k];
        let mut colors = vec![first.color];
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
            colors.push(p.color);
            last = p;
            m += 1;
        }
        if step < 0 {
            colors.reverse();
            out.push((last.x, first.y, colors));
        } else {
            out.push((first.x, first.y, colors));
        }
        k = m;
    }
    out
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
