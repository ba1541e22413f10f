//! The one decoder of binary numeric samples shared by the VTK readers ([`crate::vti`] and
//! [`crate::vtk_legacy`]): VTK's ten numeric types in either byte order, decoded to f64, and the
//! checked narrowing of a decoded value to the f32 density the renderer uses.
//!
//! (The raw reader, [`crate::raw`], has its own f32/u8/u16 fast paths straight into the
//! caller's plane: it is the streamed hot path.)

/// A VTK numeric type (legacy `char` … `double`, XML `Int8` … `Float64`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ScalarType {
    /// Signed byte.
    I8,
    /// Unsigned byte.
    U8,
    /// Signed 16-bit.
    I16,
    /// Unsigned 16-bit.
    U16,
    /// Signed 32-bit.
    I32,
    /// Unsigned 32-bit.
    U32,
    /// Signed 64-bit.
    I64,
    /// Unsigned 64-bit.
    U64,
    /// IEEE-754 binary32.
    F32,
    /// IEEE-754 binary64.
    F64,
}

/// Byte order of multi-byte samples (raw files, VTK, PLOT3D).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Endian {
    /// Least significant byte first (VTK XML `LittleEndian`).
    #[default]
    Little,
    /// Most significant byte first (VTK XML `BigEndian`; every legacy BINARY file).
    Big,
}

impl ScalarType {
    /// The VTK XML type name (`Int8`, `UInt8`, …, `Float64`; also the old `Char`,
    /// `UnsignedChar`).
    pub fn from_xml_name(name: &str) -> Option<Self> {
        Some(match name {
            "Int8" | "Char" => Self::I8,
            "UInt8" | "UnsignedChar" => Self::U8,
            "Int16" => Self::I16,
            "UInt16" => Self::U16,
            "Int32" => Self::I32,
            "UInt32" => Self::U32,
            "Int64" => Self::I64,
            "UInt64" => Self::U64,
            "Float32" => Self::F32,
            "Float64" => Self::F64,
            _ => return None,
        })
    }

    /// The VTK legacy type name, any case (`char`, `unsigned_char`, …, `double`; `bit` is not a
    /// byte-sized type and is handled by the legacy reader).
    pub fn from_legacy_name(name: &str) -> Option<Self> {
        Some(match name.to_ascii_lowercase().as_str() {
            "char" => Self::I8,
            "unsigned_char" => Self::U8,
            "short" => Self::I16,
            "unsigned_short" => Self::U16,
            "int" => Self::I32,
            "unsigned_int" => Self::U32,
            "long" | "vtktypeint64" => Self::I64,
            "unsigned_long" | "vtktypeuint64" => Self::U64,
            "float" => Self::F32,
            "double" => Self::F64,
            _ => return None,
        })
    }

    /// Bytes per sample.
    pub fn size(self) -> usize {
        match self {
            Self::I8 | Self::U8 => 1,
            Self::I16 | Self::U16 => 2,
            Self::I32 | Self::U32 | Self::F32 => 4,
            Self::I64 | Self::U64 | Self::F64 => 8,
        }
    }

    /// Decode one sample from the first [`Self::size`] bytes of `bytes` (shorter input decodes
    /// as if padded with zeros, so it never panics; callers pass whole samples).
    pub fn decode(self, bytes: &[u8], order: Endian) -> f64 {
        let mut a = [0u8; 8];
        let n = self.size().min(bytes.len());
        a[..n].copy_from_slice(&bytes[..n]);
        macro_rules! num {
            ($t:ty, $n:expr) => {{
                let mut b = [0u8; $n];
                b.copy_from_slice(&a[..$n]);
                (match order {
                    Endian::Little => <$t>::from_le_bytes(b),
                    Endian::Big => <$t>::from_be_bytes(b),
                }) as f64
            }};
        }
        match self {
            Self::I8 => a[0] as i8 as f64,
            Self::U8 => a[0] as f64,
            Self::I16 => num!(i16, 2),
            Self::U16 => num!(u16, 2),
            Self::I32 => num!(i32, 4),
            Self::U32 => num!(u32, 4),
            Self::I64 => num!(i64, 8),
            Self::U64 => num!(u64, 8),
            Self::F32 => num!(f32, 4),
            Self::F64 => num!(f64, 8),
        }
    }

    /// Decode every whole sample of `bytes` (a trailing partial sample is ignored).
    pub fn decode_all(self, bytes: &[u8], order: Endian) -> Vec<f64> {
        bytes
            .chunks_exact(self.size())
            .map(|c| self.decode(c, order))
            .collect()
    }
}

/// A decoded value as an f32 density, or `None` when a finite value is too large for f32 (it
/// would become +∞, which means "obstacle" — Ch. 4 — so it must not pass silently). ±∞ and NaN
/// stay what they are (the density check reports NaN and negatives).
pub fn narrow_density(value: f64) -> Option<f32> {
    let narrow = value as f32;
    if value.is_finite() && narrow.is_infinite() {
        None
    } else {
        Some(narrow)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn both_byte_orders_and_every_type() {
        let b = [0x01, 0x02, 0x03, 0x04, 0x05, 0x06, 0x07, 0x08];
        assert_eq!(ScalarType::U16.decode(&b, Endian::Little), 0x0201 as f64);
        assert_eq!(ScalarType::U16.decode(&b, Endian::Big), 0x0102 as f64);
        assert_eq!(ScalarType::I8.decode(&[0xff], Endian::Big), -1.0);
        let f = 1.5f32.to_be_bytes();
        assert_eq!(ScalarType::F32.decode(&f, Endian::Big), 1.5);
        let d = (-2.25f64).to_le_bytes();
        assert_eq!(ScalarType::F64.decode(&d, Endian::Little), -2.25);
        assert_eq!(ScalarType::I32.decode_all(&b, Endian::Big).len(), 2);
        // A short slice never panics.
        assert_eq!(ScalarType::U64.decode(&[1], Endian::Little), 1.0);
    }

    #[test]
    fn overflow_to_infinity_is_caught() {
        assert_eq!(narrow_density(1e39), None);
        assert_eq!(narrow_density(-1e39), None);
        assert_eq!(narrow_density(f64::INFINITY), Some(f32::INFINITY));
        assert_eq!(narrow_density(3.0), Some(3.0));
        assert!(narrow_density(f64::NAN).is_some_and(f32::is_nan));
    }
}
