//! How a `.tek` stream is encoded (`volume`, `animate`, `mesh`): its colour coordinates, the
//! raster painting of volume pictures and where the raster sits on the screen.

use clap::ValueEnum;
use tek4115::encoder::{ColorCoordinates, RasterEncoding};
use volume::display::Placement;

/// `--color-coordinates`.
#[derive(Debug, Clone, Copy, ValueEnum, PartialEq, Eq)]
pub enum ColorCoordinatesArg {
    /// RGB percent 0–100 (SET COLOR MODE code 1).
    Percent,
    /// Machine RGB 0–255 (code 4).
    Machine,
}

impl ColorCoordinatesArg {
    /// The encoder's colour coordinates.
    pub fn coordinates(self) -> ColorCoordinates {
        match self {
            Self::Machine => ColorCoordinates::MachineRgb,
            Self::Percent => ColorCoordinates::RgbPercent,
        }
    }
}

/// Raster encoding of a volume's `.tek` stream (`--runlength`).
#[derive(Debug, Clone, Copy, ValueEnum, PartialEq, Eq)]
pub enum RunlengthArg {
    /// 50 display units per RUNLENGTH WRITE.
    Report,
    /// One RUNLENGTH WRITE per row, maximal runs.
    Rows,
    /// Fewer bytes of RASTER WRITE / RUNLENGTH WRITE per row.
    Auto,
}

/// Report Ch. 3.2: "RUNLENGTH WRITE is used to paint 50 display units at a time".
pub const REPORT_UNITS_PER_COMMAND: usize = 50;

impl RunlengthArg {
    /// Every choice, in the order the raster statistics are printed.
    pub const ALL: [Self; 3] = [Self::Report, Self::Rows, Self::Auto];

    /// The choice's name, as the flag spells it.
    pub fn name(self) -> &'static str {
        match self {
            Self::Report => "report",
            Self::Rows => "rows",
            Self::Auto => "auto",
        }
    }

    /// The encoder's raster encoding.
    pub fn encoding(self) -> RasterEncoding {
        match self {
            Self::Report => RasterEncoding::Runlength {
                max_runs_per_command: Some(REPORT_UNITS_PER_COMMAND),
            },
            Self::Rows => RasterEncoding::Runlength {
                max_runs_per_command: None,
            },
            Self::Auto => RasterEncoding::Auto,
        }
    }
}

/// Raster placement (`--placement`).
#[derive(Debug, Clone, Copy, ValueEnum)]
pub enum PlacementArg {
    /// Centred on the screen.
    Centre,
    /// Lower-left corner.
    LowerLeft,
}

impl PlacementArg {
    /// The display's placement.
    pub fn placement(self) -> Placement {
        match self {
            Self::Centre => Placement::Centred,
            Self::LowerLeft => Placement::LowerLeft,
        }
    }
}

impl ColorCoordinatesArg {
    /// The scene encoder's default options in these colour coordinates.
    pub fn encode_options(self) -> tek4115::SceneEncodeOptions {
        let mut o = tek4115::SceneEncodeOptions::default();
        o.encoder.color_coordinates = self.coordinates();
        o
    }
}

/// The scene encoder's options for a raster encoding and colour coordinates.
pub fn scene_options(
    raster: RasterEncoding,
    coords: ColorCoordinatesArg,
) -> tek4115::SceneEncodeOptions {
    tek4115::SceneEncodeOptions {
        raster,
        ..coords.encode_options()
    }
}
