//! Write one array on a regular lattice as VTK XML ImageData (`.vti`), legacy VTK
//! STRUCTURED_POINTS (`.vtk`) or raw samples with a detached NRRD header (`.nhdr`), so ParaView,
//! VisIt and 3D Slicer open what tunnelvis reads.
//!
//! - `.vti`: `<ImageData WholeExtent Origin Spacing>`, one `Float32` point array named as the
//!   source array, `format="binary"` (base64 of a UInt32 byte count then the little-endian
//!   samples, VTK's inline binary encoding), no compression.
//! - `.vtk`: `# vtk DataFile Version 3.0`, `BINARY`, `DATASET STRUCTURED_POINTS`,
//!   `DIMENSIONS`/`ORIGIN`/`SPACING`, `POINT_DATA n`, `SCALARS name float 1`,
//!   `LOOKUP_TABLE default`, big-endian samples (the legacy format's byte order).
//! - `.raw` + `.nhdr`: little-endian float32, i fastest; the header (NRRD0004) gives `sizes`,
//!   `space directions` (the spacing), `space origin`, `content` (the array name) and
//!   `data file` (the raw file's name, relative).
//!
//! Samples are written bit for bit (+∞ obstacles included), so our readers give back exactly
//! what was written.

use crate::source::Dims;
use base64::Engine;
use std::io::{self, Write};

/// One named array on a regular lattice.
#[derive(Debug, Clone, Copy)]
pub struct ImageArray<'a> {
    /// Array name (a VTK array `Name`, the legacy `SCALARS` name, the NRRD `content`).
    pub name: &'a str,
    /// Points along each axis.
    pub dims: Dims,
    /// Position of point (0, 0, 0).
    pub origin: [f64; 3],
    /// Spacing along each axis.
    pub spacing: [f64; 3],
    /// One value per point, i fastest.
    pub values: &'a [f32],
}

/// Array names must survive an XML attribute and a whitespace-separated legacy header.
fn legacy_name(name: &str) -> String {
    let n: String = name
        .chars()
        .map(|c| if c.is_whitespace() { '_' } else { c })
        .collect();
    if n.is_empty() { "values".into() } else { n }
}

fn xml_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// Shortest text that parses back to the same f64.
fn num(v: f64) -> String {
    format!("{v:?}")
}

/// Write `.vti` (module docs).
pub fn write_vti(a: &ImageArray<'_>, w: &mut impl Write) -> io::Result<()> {
    let Dims { nx, ny, nz } = a.dims;
    let extent = format!("0 {} 0 {} 0 {}", nx - 1, ny - 1, nz - 1);
    let o = a.origin.map(num).join(" ");
    let s = a.spacing.map(num).join(" ");
    let mut payload = Vec::with_capacity(4 + a.values.len() * 4);
    payload.extend_from_slice(&((a.values.len() * 4) as u32).to_le_bytes());
    for v in a.values {
        payload.extend_from_slice(&v.to_le_bytes());
    }
    let encoded = base64::engine::general_purpose::STANDARD.encode(&payload);
    let name = xml_escape(a.name);
    writeln!(w, "<?xml version=\"1.0\"?>")?;
    writeln!(
        w,
        "<VTKFile type=\"ImageData\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt32\">"
    )?;
    writeln!(
        w,
        "  <ImageData WholeExtent=\"{extent}\" Origin=\"{o}\" Spacing=\"{s}\">"
    )?;
    writeln!(w, "    <Piece Extent=\"{extent}\">")?;
    writeln!(w, "      <PointData Scalars=\"{name}\">")?;
    writeln!(
        w,
        "        <DataArray type=\"Float32\" Name=\"{name}\" NumberOfComponents=\"1\" format=\"binary\">"
    )?;
    writeln!(w, "          {encoded}")?;
    writeln!(w, "        </DataArray>")?;
    writeln!(w, "      </PointData>")?;
    writeln!(w, "      <CellData>")?;
    writeln!(w, "      </CellData>")?;
    writeln!(w, "    </Piece>")?;
    writeln!(w, "  </ImageData>")?;
    writeln!(w, "</VTKFile>")?;
    Ok(())
}

/// Write legacy `.vtk` STRUCTURED_POINTS (module docs).
pub fn write_vtk_legacy(a: &ImageArray<'_>, w: &mut impl Write) -> io::Result<()> {
    let Dims { nx, ny, nz } = a.dims;
    writeln!(w, "# vtk DataFile Version 3.0")?;
    writeln!(w, "tunnelvis {}", legacy_name(a.name))?;
    writeln!(w, "BINARY")?;
    writeln!(w, "DATASET STRUCTURED_POINTS")?;
    writeln!(w, "DIMENSIONS {nx} {ny} {nz}")?;
    writeln!(w, "ORIGIN {}", a.origin.map(num).join(" "))?;
    writeln!(w, "SPACING {}", a.spacing.map(num).join(" "))?;
    writeln!(w, "POINT_DATA {}", a.values.len())?;
    writeln!(w, "SCALARS {} float 1", legacy_name(a.name))?;
    writeln!(w, "LOOKUP_TABLE default")?;
    let mut bytes = Vec::with_capacity(a.values.len() * 4);
    for v in a.values {
        bytes.extend_from_slice(&v.to_be_bytes());
    }
    w.write_all(&bytes)?;
    writeln!(w)?;
    Ok(())
}

/// Write the raw samples (little-endian float32, i fastest).
pub fn write_raw(a: &ImageArray<'_>, w: &mut impl Write) -> io::Result<()> {
    let mut bytes = Vec::with_capacity(a.values.len() * 4);
    for v in a.values {
        bytes.extend_from_slice(&v.to_le_bytes());
    }
    w.write_all(&bytes)
}

/// The detached NRRD header for a raw file named `data_file` (module docs).
pub fn nhdr_text(a: &ImageArray<'_>, data_file: &str) -> String {
    let Dims { nx, ny, nz } = a.dims;
    let [sx, sy, sz] = a.spacing.map(num);
    let [ox, oy, oz] = a.origin.map(num);
    format!(
        "NRRD0004\n\
         # written by tunnelvis\n\
         content: {}\n\
         type: float\n\
         dimension: 3\n\
         space dimension: 3\n\
         sizes: {nx} {ny} {nz}\n\
         space directions: ({sx},0,0) (0,{sy},0) (0,0,{sz})\n\
         space origin: ({ox},{oy},{oz})\n\
         kinds: domain domain domain\n\
         endian: little\n\
         encoding: raw\n\
         data file: {data_file}\n",
        legacy_name(a.name)
    )
}
