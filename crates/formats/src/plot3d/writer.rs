//! Write PLOT3D grid, solution and function files in any [`Layout`] (the exact inverse of the
//! readers in [`super`]), for round-trip tests and for exporting blocks.

use super::{FunctionBlock, GridBlock, Layout, Precision, Records, SolutionBlock};
use crate::samples::Endian;

/// Appends words and records in one layout.
struct Out {
    layout: Layout,
    bytes: Vec<u8>,
    record_start: Option<usize>,
}

impl Out {
    fn new(layout: Layout) -> Self {
        Self {
            layout,
            bytes: Vec::new(),
            record_start: None,
        }
    }

    fn u32(&mut self, v: u32) {
        match self.layout.endian {
            Endian::Little => self.bytes.extend_from_slice(&v.to_le_bytes()),
            Endian::Big => self.bytes.extend_from_slice(&v.to_be_bytes()),
        }
    }

    fn int(&mut self, v: i32) {
        self.u32(v as u32);
    }

    fn real(&mut self, v: f64) {
        match (self.layout.precision, self.layout.endian) {
            (Precision::Single, Endian::Little) => {
                self.bytes.extend_from_slice(&(v as f32).to_le_bytes())
            }
            (Precision::Single, Endian::Big) => {
                self.bytes.extend_from_slice(&(v as f32).to_be_bytes())
            }
            (Precision::Double, Endian::Little) => self.bytes.extend_from_slice(&v.to_le_bytes()),
            (Precision::Double, Endian::Big) => self.bytes.extend_from_slice(&v.to_be_bytes()),
        }
    }

    fn begin(&mut self) {
        if self.layout.records == Records::Fortran {
            self.u32(0);
            self.record_start = Some(self.bytes.len());
        }
    }

    fn end(&mut self) {
        if let Some(start) = self.record_start.take() {
            let len = (self.bytes.len() - start) as u32;
            let word = match self.layout.endian {
                Endian::Little => len.to_le_bytes(),
                Endian::Big => len.to_be_bytes(),
            };
            self.bytes[start - 4..start].copy_from_slice(&word);
            self.u32(len);
        }
    }

    fn header(&mut self, dims: impl Iterator<Item = ([usize; 3], Option<usize>)> + Clone) {
        let n = dims.clone().count();
        if self.layout.multi_block {
            self.begin();
            self.int(n as i32);
            self.end();
        }
        self.begin();
        for (d, nvars) in dims {
            self.int(d[0] as i32);
            self.int(d[1] as i32);
            if self.layout.dim == 3 {
                self.int(d[2] as i32);
            }
            if let Some(v) = nvars {
                self.int(v as i32);
            }
        }
        self.end();
    }
}

/// A grid file: x, y (and z in 3-D) per block, and IBLANK when the layout has it (blocks
/// without one write 1 everywhere). Reals are rounded to the layout's precision.
pub fn grid_bytes(blocks: &[GridBlock], layout: Layout) -> Vec<u8> {
    let mut o = Out::new(layout);
    o.header(blocks.iter().map(|b| (b.dims, None)));
    for b in blocks {
        o.begin();
        let coords: &[&Vec<f64>] = if layout.dim == 3 {
            &[&b.x, &b.y, &b.z]
        } else {
            &[&b.x, &b.y]
        };
        for a in coords {
            for &v in a.iter() {
                o.real(v);
            }
        }
        if layout.iblank {
            match &b.iblank {
                Some(ib) => ib.iter().for_each(|&v| o.int(v)),
                None => (0..b.x.len()).for_each(|_| o.int(1)),
            }
        }
        o.end();
    }
    o.bytes
}

/// A solution file: the four free-stream values, then the Q arrays, per block.
pub fn solution_bytes(blocks: &[SolutionBlock], layout: Layout) -> Vec<u8> {
    let mut o = Out::new(layout);
    o.header(blocks.iter().map(|b| (b.dims, None)));
    for b in blocks {
        o.begin();
        for &v in &b.freestream {
            o.real(v);
        }
        o.end();
        o.begin();
        for a in &b.q {
            for &v in a {
                o.real(v);
            }
        }
        o.end();
    }
    o.bytes
}

/// A function file: the function arrays per block.
pub fn function_bytes(blocks: &[FunctionBlock], layout: Layout) -> Vec<u8> {
    let mut o = Out::new(layout);
    o.header(blocks.iter().map(|b| (b.dims, Some(b.functions.len()))));
    for b in blocks {
        o.begin();
        for a in &b.functions {
            for &v in a {
                o.real(v);
            }
        }
        o.end();
    }
    o.bytes
}
