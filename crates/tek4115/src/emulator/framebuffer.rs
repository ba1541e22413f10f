//! The 4115B framebuffer: 1280 × 1024 pixels of 8 bit planes, one colour-map index per pixel.
//!
//! Addressing is the terminal's pixel space (`docs/tek4100-protocol.md` §3): `(x, y)` with the
//! origin at the **lower-left**, y up. Storage is image order (row 0 = the top screen row), so
//! the buffer converts to a PNG without flipping. Writes outside the screen are clipped.
//!
//! Graphics (vectors, markers, panels, text) are also clipped to the current view's viewport
//! ([`Framebuffer::set_clip`], the whole screen by default): [`Framebuffer::put`] and
//! [`Framebuffer::fill_span_clipped`] honour it. Pixel operations, which have their own pixel
//! viewport, write with [`Framebuffer::fill_span`] and [`Framebuffer::write_span`], clipped to the
//! screen only.

use scene::{TEK4115_HEIGHT, TEK4115_WIDTH};

/// Screen width in pixels.
pub const WIDTH: i64 = TEK4115_WIDTH as i64;
/// Screen height in pixels.
pub const HEIGHT: i64 = TEK4115_HEIGHT as i64;

/// One colour-map index per pixel, top row first.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Framebuffer {
    indices: Vec<u8>,
    /// Set by every write, cleared by [`Framebuffer::erase`]; lets `--pages` skip blank pages.
    drawn: bool,
    /// The rectangle graphics may write to.
    clip: ClipRect,
}

/// An inclusive pixel rectangle (lower-left origin) that graphics are clipped to.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct ClipRect {
    /// Leftmost column.
    pub left: i64,
    /// Bottom row.
    pub bottom: i64,
    /// Rightmost column (inclusive).
    pub right: i64,
    /// Top row (inclusive).
    pub top: i64,
}

impl ClipRect {
    /// The whole screen.
    pub const SCREEN: Self = Self {
        left: 0,
        bottom: 0,
        right: WIDTH - 1,
        top: HEIGHT - 1,
    };

    /// Whether `(x, y)` lies inside.
    #[inline]
    pub fn contains(&self, x: i64, y: i64) -> bool {
        (self.left..=self.right).contains(&x) && (self.bottom..=self.top).contains(&y)
    }
}

impl Default for Framebuffer {
    fn default() -> Self {
        Self::new()
    }
}

impl Framebuffer {
    /// An erased (all index 0) screen.
    pub fn new() -> Self {
        Self {
            indices: vec![0; (WIDTH * HEIGHT) as usize],
            drawn: false,
            clip: ClipRect::SCREEN,
        }
    }

    /// Clip graphics to `rect` (intersected with the screen).
    pub fn set_clip(&mut self, rect: ClipRect) {
        self.clip = ClipRect {
            left: rect.left.max(0),
            bottom: rect.bottom.max(0),
            right: rect.right.min(WIDTH - 1),
            top: rect.top.min(HEIGHT - 1),
        };
    }

    /// The rectangle graphics are clipped to.
    pub fn clip(&self) -> ClipRect {
        self.clip
    }

    /// Set pixel `(x, y)` (lower-left origin) to `index`; outside the clip rectangle (the screen
    /// unless a view says otherwise) nothing happens.
    #[inline]
    pub fn put(&mut self, x: i64, y: i64, index: u8) {
        if self.clip.contains(x, y) {
            self.indices[((HEIGHT - 1 - y) * WIDTH + x) as usize] = index;
            self.drawn = true;
        }
    }

    /// Set pixels `x0..=x1` of row `y` to `index`, clipped to the screen.
    pub fn fill_span(&mut self, x0: i64, x1: i64, y: i64, index: u8) {
        let (x0, x1) = (x0.max(0), x1.min(WIDTH - 1));
        if x0 > x1 || !(0..HEIGHT).contains(&y) {
            return;
        }
        let row = ((HEIGHT - 1 - y) * WIDTH) as usize;
        self.indices[row + x0 as usize..=row + x1 as usize].fill(index);
        self.drawn = true;
    }

    /// [`Framebuffer::fill_span`] clipped to the clip rectangle (panel fills).
    pub fn fill_span_clipped(&mut self, x0: i64, x1: i64, y: i64, index: u8) {
        let c = self.clip;
        if (c.bottom..=c.top).contains(&y) {
            self.fill_span(x0.max(c.left), x1.min(c.right), y, index);
        }
    }

    /// Copy `values` into row `y` starting at column `x0`, clipped to the screen.
    pub fn write_span(&mut self, x0: i64, y: i64, values: &[u8]) {
        if !(0..HEIGHT).contains(&y) || values.is_empty() {
            return;
        }
        let (start, end) = (x0.max(0), (x0 + values.len() as i64).min(WIDTH));
        if start >= end {
            return;
        }
        let row = ((HEIGHT - 1 - y) * WIDTH) as usize;
        let src = &values[(start - x0) as usize..(end - x0) as usize];
        self.indices[row + start as usize..row + end as usize].copy_from_slice(src);
        self.drawn = true;
    }

    /// The index at `(x, y)` (lower-left origin), `None` outside the screen.
    pub fn get(&self, x: i64, y: i64) -> Option<u8> {
        ((0..WIDTH).contains(&x) && (0..HEIGHT).contains(&y))
            .then(|| self.indices[((HEIGHT - 1 - y) * WIDTH + x) as usize])
    }

    /// Set every pixel to index 0 (the background), as PAGE does.
    pub fn erase(&mut self) {
        self.indices.fill(0);
        self.drawn = false;
    }

    /// Whether anything was written since the last erase.
    pub fn is_drawn(&self) -> bool {
        self.drawn
    }

    /// All indices, row 0 = top screen row, `WIDTH` per row.
    pub fn indices(&self) -> &[u8] {
        &self.indices
    }
}
