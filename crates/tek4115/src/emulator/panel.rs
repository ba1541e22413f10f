//! Panels: BEGIN PANEL BOUNDARY … END PANEL filled polygons (`docs/tek4100-protocol.md` §5, §6).
//!
//! **Fill rule: even-odd.** A pixel is inside when a ray from its centre crosses the panel's
//! boundaries an odd number of times. Reasons: the RAL GKS driver hands GKS FILL AREA (whose
//! interior ISO 7942 defines by the even-odd rule) straight to a panel with no decomposition, so
//! the terminal must agree with it for that driver to be correct; and it is the rule of
//! [`scene::Scene::render_rgb`], which the emulator's picture of our own streams must match.
//! Non-zero differs only for self-intersecting or multi-boundary panels.
//!
//! Sampling is at pixel centres `(x + ½, y + ½)` with vertices at their (rounded) pixel
//! positions: a span between crossings `xa < xb` covers `ceil(xa − ½) ..= floor(xb − ½)`.
//! A panel may hold several boundaries (subpanels, see [`Panel::begin_subpanel`]); all are
//! filled together by the same rule, so an inner boundary cuts a hole.

use super::framebuffer::{Framebuffer, HEIGHT, WIDTH};

/// A panel being defined: closed boundaries of pixel-space vertices.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Panel {
    /// Each boundary's vertices in order (closed implicitly).
    pub boundaries: Vec<Vec<(i64, i64)>>,
    /// Whether END PANEL also draws the boundary in the line index.
    pub draw_boundary: bool,
}

impl Panel {
    /// A panel whose first boundary starts at `start`.
    pub fn new(start: (i64, i64), draw_boundary: bool) -> Self {
        Self {
            boundaries: vec![vec![start]],
            draw_boundary,
        }
    }

    /// Add a vertex to the current boundary (repeats of the previous vertex are dropped).
    pub fn push(&mut self, p: (i64, i64)) {
        if let Some(b) = self.boundaries.last_mut()
            && b.last() != Some(&p)
        {
            b.push(p);
        }
    }

    /// Start a new boundary (subpanel) at `p`: an explicit MOVE inside a panel definition.
    pub fn begin_subpanel(&mut self, p: (i64, i64)) {
        self.boundaries.push(vec![p]);
    }

    /// Fill the panel by the even-odd rule in `index`, clipped to the framebuffer's clip
    /// rectangle.
    pub fn fill(&self, fb: &mut Framebuffer, index: u8) {
        self.fill_with(|x0, x1, y| fb.fill_span_clipped(x0, x1, y, index));
    }

    /// The panel's interior by the even-odd rule at pixel centres, as spans `x0..=x1` of row `y`
    /// (screen rows only) handed to `span`.
    pub fn fill_with(&self, span: impl FnMut(i64, i64, i64)) {
        let edges: Vec<scene::Edge> = self
            .boundaries
            .iter()
            .filter(|b| b.len() >= 3)
            .flat_map(|b| {
                b.iter()
                    .zip(b.iter().cycle().skip(1))
                    .map(|(a, c)| ((a.0 as f64, a.1 as f64), (c.0 as f64, c.1 as f64)))
            })
            .collect();
        scene::even_odd_spans(&edges, WIDTH, HEIGHT, span);
    }

    /// The closed boundary edges, for drawing the outline.
    pub fn outline_edges(&self) -> impl Iterator<Item = ((i64, i64), (i64, i64))> + '_ {
        self.boundaries
            .iter()
            .filter(|b| !b.is_empty())
            .flat_map(|b| {
                b.iter()
                    .zip(b.iter().cycle().skip(1))
                    .map(|(a, c)| (*a, *c))
            })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn count(fb: &Framebuffer, index: u8) -> usize {
        fb.indices().iter().filter(|&&c| c == index).count()
    }

    #[test]
    fn square_covers_its_pixel_centres() {
        let mut fb = Framebuffer::new();
        let mut p = Panel::new((1, 1), false);
        for v in [(5, 1), (5, 5), (1, 5)] {
            p.push(v);
        }
        p.fill(&mut fb, 3);
        assert_eq!(count(&fb, 3), 16);
        assert_eq!(fb.get(1, 1), Some(3));
        assert_eq!(fb.get(4, 4), Some(3));
        assert_eq!(fb.get(5, 5), Some(0));
    }

    #[test]
    fn inner_subpanel_cuts_a_hole_and_a_bowtie_is_even_odd() {
        let mut fb = Framebuffer::new();
        let mut p = Panel::new((0, 0), false);
        for v in [(10, 0), (10, 10), (0, 10)] {
            p.push(v);
        }
        p.begin_subpanel((3, 3));
        for v in [(7, 3), (7, 7), (3, 7)] {
            p.push(v);
        }
        p.fill(&mut fb, 2);
        assert_eq!(count(&fb, 2), 100 - 16);
        assert_eq!(fb.get(5, 5), Some(0));

        // a pentagram: its centre is crossed twice by a ray, so even-odd leaves it empty
        let mut fb = Framebuffer::new();
        let star = [(50, 90), (74, 10), (10, 60), (90, 60), (26, 10)];
        let mut p = Panel::new(star[0], false);
        for v in &star[1..] {
            p.push(*v);
        }
        p.fill(&mut fb, 4);
        assert_eq!(fb.get(50, 45), Some(0));
        assert_eq!(fb.get(50, 80), Some(4));
    }
}
