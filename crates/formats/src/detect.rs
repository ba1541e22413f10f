//! Which format a volume input is: the one rule every reader of this crate, and every command
//! of the CLI (`volume`, `animate`, `convert`, `info`), decides by.
//!
//! 1. A path given with PLOT3D values (a solution or function file beside it, `--q` or
//!    `--function`) is a PLOT3D grid, whatever its name.
//! 2. Otherwise the extension names the format (case-insensitive): `.vtk` VTK legacy, `.vti`
//!    VTK XML ImageData, `.xyz` `.x` `.g` `.grd` `.p3d` a PLOT3D grid, `.q` `.sol` a PLOT3D
//!    solution, `.f` `.fun` `.func` a PLOT3D function file
//!    ([`crate::plot3d::kind_from_extension`]).
//! 3. Any other name is the report's raw samples when their dimensions are given; without
//!    them, the content is tried as PLOT3D in every layout ([`crate::plot3d::detect_kind`]), and
//!    a file that fits none is raw (whose reader then asks for the dimensions).

use std::path::Path;

use crate::plot3d::{self, Kind, LayoutHints};

/// The volume file formats this crate reads.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Format {
    /// The report's headerless samples ([`crate::raw`]); needs their dimensions.
    Raw,
    /// VTK legacy `.vtk` ([`crate::vtk_legacy`]).
    VtkLegacy,
    /// VTK XML ImageData `.vti` ([`crate::vti`]).
    Vti,
    /// A PLOT3D grid, solution or function file ([`crate::plot3d`]).
    Plot3d(Kind),
}

/// What the detection may use besides the name: whether PLOT3D values are paired with the
/// path, whether raw dimensions are given, and the PLOT3D layout flags for a content test.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct DetectHints {
    /// A solution or function file is given for this path (rule 1).
    pub paired: bool,
    /// Raw dimensions are given (rule 3: no content test).
    pub raw_dims: bool,
    /// Known parts of a PLOT3D layout, for the content test.
    pub layout: LayoutHints,
}

impl Format {
    /// The format the name alone says (rules 1–2), `None` when it says nothing.
    pub fn from_name(path: &Path, paired: bool) -> Option<Self> {
        if paired {
            return Some(Self::Plot3d(Kind::Grid));
        }
        match extension(path).as_str() {
            "vtk" => Some(Self::VtkLegacy),
            "vti" => Some(Self::Vti),
            _ => plot3d::kind_from_extension(path).map(Self::Plot3d),
        }
    }

    /// The format of `path` by the module's three rules. The content test reads the file; a
    /// file that cannot be read is raw here (its reader reports why).
    pub fn detect(path: &Path, hints: &DetectHints) -> Self {
        if let Some(format) = Self::from_name(path, hints.paired) {
            return format;
        }
        if hints.raw_dims {
            return Self::Raw;
        }
        match Self::content(path, &hints.layout) {
            Some(Ok(kind)) => Self::Plot3d(kind),
            _ => Self::Raw,
        }
    }

    /// The PLOT3D kind whose layout fits the file's bytes best, or the reason none fits
    /// (`None` when the file cannot be read).
    pub fn content(path: &Path, layout: &LayoutHints) -> Option<Result<Kind, plot3d::Plot3dError>> {
        let bytes = crate::input_file::read(path).ok()?;
        Some(plot3d::detect_kind(&bytes, path, layout).map(|(kind, _)| kind))
    }

    /// A short name for messages.
    pub fn name(self) -> &'static str {
        match self {
            Self::Raw => "raw",
            Self::VtkLegacy => "VTK legacy",
            Self::Vti => "VTK XML ImageData",
            Self::Plot3d(Kind::Grid) => "PLOT3D grid",
            Self::Plot3d(Kind::Solution) => "PLOT3D solution",
            Self::Plot3d(Kind::Function) => "PLOT3D function",
        }
    }
}

/// The lower-case extension of a path ("" when it has none).
pub fn extension(path: &Path) -> String {
    path.extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase())
        .unwrap_or_default()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn names_decide_first_and_pairing_before_them() {
        let by_name = |p: &str| Format::from_name(Path::new(p), false);
        assert_eq!(by_name("a.VTK"), Some(Format::VtkLegacy));
        assert_eq!(by_name("a.vti"), Some(Format::Vti));
        assert_eq!(by_name("a.xyz"), Some(Format::Plot3d(Kind::Grid)));
        assert_eq!(by_name("a.q"), Some(Format::Plot3d(Kind::Solution)));
        assert_eq!(by_name("a.f"), Some(Format::Plot3d(Kind::Function)));
        assert_eq!(by_name("a.raw"), None);
        assert_eq!(by_name("noext"), None);
        assert_eq!(
            Format::from_name(Path::new("combxyz.bin"), true),
            Some(Format::Plot3d(Kind::Grid))
        );
        assert_eq!(
            Format::from_name(Path::new("a.vtk"), true),
            Some(Format::Plot3d(Kind::Grid)),
            "values beside a path make it a grid"
        );
    }

    #[test]
    fn unnamed_files_are_raw_with_dims_and_tried_as_plot3d_without() {
        let dir = std::env::temp_dir().join(format!("formats-detect-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let grid = dir.join("grid.bin");
        let layout = plot3d::Layout {
            multi_block: false,
            iblank: false,
            ..Default::default()
        };
        let block = plot3d::GridBlock {
            dims: [3, 2, 2],
            x: (0..12).map(f64::from).collect(),
            y: vec![0.5; 12],
            z: vec![1.5; 12],
            iblank: None,
        };
        std::fs::write(&grid, plot3d::writer::grid_bytes(&[block], layout)).unwrap();
        let hints = DetectHints::default();
        assert_eq!(Format::detect(&grid, &hints), Format::Plot3d(Kind::Grid));
        let with_dims = DetectHints {
            raw_dims: true,
            ..hints
        };
        assert_eq!(Format::detect(&grid, &with_dims), Format::Raw);
        let noise = dir.join("noise.bin");
        std::fs::write(&noise, [7u8; 13]).unwrap();
        assert_eq!(Format::detect(&noise, &hints), Format::Raw);
        assert_eq!(Format::detect(&dir.join("missing"), &hints), Format::Raw);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
