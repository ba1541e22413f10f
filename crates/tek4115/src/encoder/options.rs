//! Encoder options and counters: byte omission, colour coordinates, raster encodings.

use crate::color_mode;

/// When the encoder may leave out xy bytes the terminal already holds (§2.4).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum XyOmission {
    /// Always send all five bytes.
    Never,
    /// Omit only in vector-mode addresses that follow another vector-mode address with no ESC
    /// command, alpha text or US in between (the spec's safe policy; default).
    WithinVectorRuns,
    /// Omit wherever the registers are known, also in ESC-command parameters (gnuplot's
    /// practice, tested by GP on real terminals \[C1\]; depends on Q9 for pixel parameters).
    Always,
}

/// The colour coordinates the encoder programs colour maps in (see [`crate::color_mode`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum ColorCoordinates {
    /// RGB 0..100 percent, SET COLOR MODE code 1 (confirmed, default; 101 levels per component).
    RgbPercent,
    /// Machine RGB 0..255, SET COLOR MODE code 4 (inferred; exact 8-bit levels).
    MachineRgb,
}

impl ColorCoordinates {
    /// The SET COLOR MODE coordinates code.
    pub fn code(self) -> i16 {
        match self {
            ColorCoordinates::RgbPercent => color_mode::RGB_PERCENT,
            ColorCoordinates::MachineRgb => color_mode::MACHINE_RGB,
        }
    }
}

/// Encoder behaviour. Build with [`EncoderOptions::compact`] (the default) or
/// [`EncoderOptions::plain`] and adjust fields.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct EncoderOptions {
    /// Where xy bytes may be omitted.
    pub xy_omission: XyOmission,
    /// `draw_to`/`polyline` merge consecutive draws into GS vector runs (else `ESC L G` each).
    pub merge_draws: bool,
    /// Colour coordinates for [`Encoder::program_color_map`] and [`Encoder::color_mode_command`].
    pub color_coordinates: ColorCoordinates,
    /// Quadruples per SET SURFACE COLOR MAP command (at least 1). The drivers seen send one per
    /// command \[C2\]; that a long array is accepted in one command is inferred (the parameter is
    /// an ordinary integer array).
    pub color_map_entries_per_command: usize,
}

impl EncoderOptions {
    /// Never omits a byte, never merges: one command per move/draw, five bytes per address,
    /// one colour-map entry per command. Maximally compatible, for debugging and comparisons.
    pub const fn plain() -> Self {
        Self {
            xy_omission: XyOmission::Never,
            merge_draws: false,
            color_coordinates: ColorCoordinates::RgbPercent,
            color_map_entries_per_command: 1,
        }
    }

    /// The default: GS vector runs with byte omission inside runs, the whole colour map in one
    /// command, RGB percent colours.
    pub const fn compact() -> Self {
        Self {
            xy_omission: XyOmission::WithinVectorRuns,
            merge_draws: true,
            color_coordinates: ColorCoordinates::RgbPercent,
            color_map_entries_per_command: scene::MAX_COLORS,
        }
    }
}

impl Default for EncoderOptions {
    fn default() -> Self {
        Self::compact()
    }
}

/// How [`Encoder::paint_raster`] sends pixel rows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum RasterEncoding {
    /// Per raster row, whichever of RASTER WRITE and RUNLENGTH WRITE (maximal runs) is fewer
    /// bytes (ties go to RUNLENGTH WRITE).
    #[default]
    Auto,
    /// RUNLENGTH WRITE only. `max_runs_per_command: None` sends each screen row as one command
    /// of maximal runs (equal neighbours merged). `Some(n)` reproduces the report's scheme
    /// (Ch. 3.2, "50 display units at a time"): every raster *element* becomes its own run of
    /// `pixel_size` pixels (neighbours are not merged) and each command carries at most `n`
    /// runs; each element row is sent `pixel_size` times.
    Runlength {
        /// Runs per command (`None` = one command per row, maximal runs).
        max_runs_per_command: Option<usize>,
    },
    /// RASTER WRITE only, one command per screen row.
    RasterWrite,
}

/// Counts of what an encoder wrote.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub struct EncodeStats {
    /// Bytes written.
    pub bytes: u64,
    /// Commands written (each ESC command, mode byte, vector address and text run is one).
    pub commands: u64,
    /// RASTER WRITE and RUNLENGTH WRITE commands.
    pub raster_commands: u64,
    /// MOVE, DRAW, DRAW MARKER commands and vector-mode addresses.
    pub vector_commands: u64,
    /// Screen pixels painted by raster commands.
    pub raster_pixels: u64,
}
