//! What a reader tells its caller without failing: surplus bytes it ignored, how a curvilinear
//! grid was resampled. The readers hand each [`Notice`] to a callback as it happens, so a
//! caller that prints them keeps their order among its own messages (and a warning printed
//! before a later error is not lost).

/// A remark of a reader.
#[derive(Debug, Clone, PartialEq)]
pub enum Notice {
    /// Bytes after a PLOT3D file's last array were ignored (the whole sentence, naming the
    /// file, the byte offsets and the layout).
    Surplus(String),
    /// Curvilinear blocks were resampled onto a lattice.
    Resampled(ResampleReport),
}

/// How many lattice points a resampling found inside the grid, in blanked cells and outside.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ResampleReport {
    /// Blocks resampled together.
    pub blocks: usize,
    /// The lattice's points along i, j, k.
    pub dims: crate::source::Dims,
    /// Points inside a cell of the grid.
    pub inside: usize,
    /// Points inside a blanked cell (any node IBLANK = 0).
    pub blanked: usize,
    /// Points outside every block.
    pub outside: usize,
    /// Seconds the resampling took.
    pub seconds: f64,
}

impl std::fmt::Display for ResampleReport {
    /// `resampled B block(s) onto NX×NY×NZ: I points inside, K blanked, O outside (T s)`.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let d = self.dims;
        write!(
            f,
            "resampled {} block(s) onto {}×{}×{}: {} points inside, {} blanked, {} outside ({:.3} s)",
            self.blocks, d.nx, d.ny, d.nz, self.inside, self.blanked, self.outside, self.seconds
        )
    }
}
