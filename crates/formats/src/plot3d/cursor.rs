//! A bounds-checked reader over the bytes of a PLOT3D file: 4-byte integers, reals of the
//! layout's precision, and Fortran unformatted records (a 4-byte length before and after each
//! record's payload, both checked against what the record holds).
//!
//! Every error names the byte offset where the expected item starts. Nothing is allocated here:
//! arrays are either skipped (size planning) or decoded into vectors whose length was checked
//! against the bytes that remain.

use super::{Layout, Plot3dError, Precision, Records};
use crate::samples::Endian;
use std::path::Path;

/// Bytes of a Fortran record marker (the 4-byte length word of gfortran, ifort and f77).
pub const MARKER_BYTES: u64 = 4;

/// A position in a PLOT3D file under one layout.
pub struct Cursor<'a> {
    path: &'a Path,
    bytes: &'a [u8],
    pos: u64,
    layout: Layout,
    /// (payload start, payload length) of the open Fortran record.
    record: Option<(u64, u64)>,
}

impl<'a> Cursor<'a> {
    /// A cursor at the start of `bytes`.
    pub fn new(path: &'a Path, bytes: &'a [u8], layout: Layout) -> Self {
        Self {
            path,
            bytes,
            pos: 0,
            layout,
            record: None,
        }
    }

    /// The current byte offset.
    pub fn pos(&self) -> u64 {
        self.pos
    }

    /// Bytes left after the current position.
    pub fn remaining(&self) -> u64 {
        self.bytes.len() as u64 - self.pos
    }

    /// An error at `offset`.
    pub fn error_at(&self, offset: u64, message: impl Into<String>) -> Plot3dError {
        Plot3dError::At {
            path: self.path.to_path_buf(),
            offset,
            message: message.into(),
        }
    }

    fn take(&mut self, n: u64, what: &str) -> Result<&'a [u8], Plot3dError> {
        if n > self.remaining() {
            return Err(self.error_at(
                self.pos,
                format!(
                    "truncated: {what} needs {n} bytes, {} remain",
                    self.remaining()
                ),
            ));
        }
        if let Some((start, len)) = self.record
            && self.pos + n > start + len
        {
            return Err(self.error_at(
                self.pos,
                format!(
                    "{what} runs past the end of the Fortran record that starts at byte offset {} \
                     and holds {len} bytes (wrong record marker, block count or dimensions?)",
                    start - MARKER_BYTES
                ),
            ));
        }
        let start = self.pos as usize;
        self.pos += n;
        Ok(&self.bytes[start..start + n as usize])
    }

    fn word4(&mut self, what: &str) -> Result<[u8; 4], Plot3dError> {
        let b = self.take(4, what)?;
        Ok([b[0], b[1], b[2], b[3]])
    }

    fn u32_of(&self, b: [u8; 4]) -> u32 {
        match self.layout.endian {
            Endian::Little => u32::from_le_bytes(b),
            Endian::Big => u32::from_be_bytes(b),
        }
    }

    /// A 4-byte signed integer.
    pub fn int(&mut self, what: &str) -> Result<i32, Plot3dError> {
        let b = self.word4(what)?;
        Ok(self.u32_of(b) as i32)
    }

    /// A positive 4-byte integer (a block count or a dimension).
    pub fn count(&mut self, what: &str) -> Result<usize, Plot3dError> {
        let at = self.pos;
        let v = self.int(what)?;
        if v < 1 {
            return Err(self.error_at(at, format!("{what} is {v}; it must be at least 1")));
        }
        Ok(v as usize)
    }

    /// Bytes of one real in this layout.
    pub fn real_bytes(&self) -> u64 {
        self.layout.precision.bytes()
    }

    /// One real.
    pub fn real(&mut self, what: &str) -> Result<f64, Plot3dError> {
        let n = self.real_bytes();
        let b = self.take(n, what)?;
        Ok(decode_real(b, self.layout.precision, self.layout.endian))
    }

    /// Check that `count` items of `size` bytes are there; returns their byte length.
    fn array_bytes(&self, count: usize, size: u64, what: &str) -> Result<u64, Plot3dError> {
        (count as u64)
            .checked_mul(size)
            .filter(|&n| n <= self.remaining())
            .ok_or_else(|| {
                self.error_at(
                    self.pos,
                    format!(
                        "truncated: {what} ({count} values of {size} bytes) needs more than the {} bytes that remain",
                        self.remaining()
                    ),
                )
            })
    }

    /// `count` reals, decoded into `out` when given, else skipped (size planning).
    pub fn reals(
        &mut self,
        count: usize,
        what: &str,
        out: Option<&mut Vec<f64>>,
    ) -> Result<(), Plot3dError> {
        let size = self.real_bytes();
        let n = self.array_bytes(count, size, what)?;
        let bytes = self.take(n, what)?;
        if let Some(out) = out {
            out.clear();
            out.reserve_exact(count);
            let (p, e) = (self.layout.precision, self.layout.endian);
            out.extend(
                bytes
                    .chunks_exact(size as usize)
                    .map(|c| decode_real(c, p, e)),
            );
        }
        Ok(())
    }

    /// `count` 4-byte integers (IBLANK), decoded into `out` when given, else skipped.
    pub fn ints(
        &mut self,
        count: usize,
        what: &str,
        out: Option<&mut Vec<i32>>,
    ) -> Result<(), Plot3dError> {
        let n = self.array_bytes(count, 4, what)?;
        let bytes = self.take(n, what)?;
        if let Some(out) = out {
            out.clear();
            out.reserve_exact(count);
            out.extend(
                bytes
                    .chunks_exact(4)
                    .map(|c| self.u32_of([c[0], c[1], c[2], c[3]]) as i32),
            );
        }
        Ok(())
    }

    /// Run `body` inside one Fortran record (markers read and checked) or, for plain binary,
    /// just run it.
    pub fn record<T>(
        &mut self,
        what: &str,
        body: impl FnOnce(&mut Self) -> Result<T, Plot3dError>,
    ) -> Result<T, Plot3dError> {
        if self.layout.records == Records::None {
            return body(self);
        }
        let marker_at = self.pos;
        let b = self.word4(&format!("the record marker before {what}"))?;
        let len = u64::from(self.u32_of(b));
        if len + MARKER_BYTES > self.remaining() {
            return Err(self.error_at(
                marker_at,
                format!(
                    "record marker before {what} says {len} bytes, but only {} remain \
                     (not a Fortran record, or the file is truncated)",
                    self.remaining()
                ),
            ));
        }
        let start = self.pos;
        self.record = Some((start, len));
        let value = body(self);
        self.record = None;
        let value = value?;
        let used = self.pos - start;
        if used != len {
            return Err(self.error_at(
                marker_at,
                format!(
                    "record marker before {what} says {len} bytes, but {what} takes {used} \
                     (wrong marker, precision, IBLANK or dimensions?)"
                ),
            ));
        }
        let end_at = self.pos;
        let b = self.word4(&format!("the record marker after {what}"))?;
        let end = u64::from(self.u32_of(b));
        if end != len {
            return Err(self.error_at(
                end_at,
                format!(
                    "record marker after {what} is {end}, but the one before (byte offset {marker_at}) is {len}"
                ),
            ));
        }
        Ok(value)
    }
}

/// Decode one real of `precision` in `endian` byte order (`b` has exactly its size).
pub fn decode_real(b: &[u8], precision: Precision, endian: Endian) -> f64 {
    match precision {
        Precision::Single => {
            let w = [b[0], b[1], b[2], b[3]];
            f64::from(match endian {
                Endian::Little => f32::from_le_bytes(w),
                Endian::Big => f32::from_be_bytes(w),
            })
        }
        Precision::Double => {
            let mut w = [0u8; 8];
            w.copy_from_slice(&b[..8]);
            match endian {
                Endian::Little => f64::from_le_bytes(w),
                Endian::Big => f64::from_be_bytes(w),
            }
        }
    }
}
