//! Pressure input shared by the map commands (`contour`, `mesh`): a file of scattered taps or a
//! grid CSV, turned into the fine grid the picture is drawn from.
//!
//! * **Taps** (CSV/TSV/whitespace text or Tecplot ASCII, with `tunnelvis grid`'s columns and
//!   filters, [`TapOptions`] flattened): gridded by Akima onto `--nx × --ny` nodes (default
//!   41 × 41, as `grid`), then refined by splines + Coons patches (report §2.2) `--factor`
//!   times in each direction (default: the caller's, 8 for `contour`, 4 for `mesh`).
//! * **Grid CSV** (`x,y,<value>` as `grid`/`refine` write, rows in any order): used as given;
//!   `--factor` defaults to 1 (no refinement).
//!
//! `--input grid|taps` says which; without it the input is a grid when it is a delimited text
//! file (not Tecplot) whose header has exactly three columns, two of them the `--x`/`--y`
//! columns, and no `--filter` is given — every other file is taps. (A three-column file of
//! scattered points therefore needs `--input taps`; the error for a grid that is not a regular
//! lattice says so.)
//!
//! The value column's name travels with the grid ([`PressureInput::value_name`]): the taps'
//! `--z` column, or a grid file's value column header.

use std::path::PathBuf;

use anyhow::{Context, bail};
use interp::csv::GridText;
use interp::planform::PlanformTap;
use interp::{ColumnSpec, Grid, Samples};

use crate::cmd::grid::{TapOptions, grid_taps, read_samples};
use interp::is_tecplot;

/// Which kind of file `--input` names.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
pub enum InputKind {
    /// A regular grid CSV (`x,y,<value>`), as `tunnelvis grid` and `refine` write.
    Grid,
    /// Scattered taps, gridded with Akima first.
    Taps,
}

/// The input arguments of a map command (flatten into its clap struct).
#[derive(clap::Args, Debug, Clone)]
pub struct PressureInputArgs {
    /// Pressure taps (CSV/TSV/whitespace text or Tecplot ASCII) or a grid CSV (`x,y,<value>`).
    pub input: PathBuf,
    /// What the input is (default: detected, see `docs/contour.md`).
    #[arg(long = "input", value_enum, value_name = "grid|taps")]
    pub input_kind: Option<InputKind>,
    /// Grid nodes in x when gridding taps.
    #[arg(long, default_value_t = 41)]
    pub nx: usize,
    /// Grid nodes in y when gridding taps.
    #[arg(long, default_value_t = 41)]
    pub ny: usize,
    /// Refine every grid cell into FACTOR × FACTOR (splines + Coons; default 8 for `contour`
    /// and 4 for `mesh` on taps, 1 on a grid).
    #[arg(long)]
    pub factor: Option<usize>,
    /// Columns, filters and gridding options for taps (as `tunnelvis grid`).
    #[command(flatten)]
    pub taps: TapOptions,
}

/// What was loaded.
#[derive(Debug, Clone)]
pub struct PressureInput {
    /// The grid drawn from: the refined grid (or the input grid with factor 1).
    pub fine: Grid,
    /// The grid before refinement (Akima's for taps, the file's for a grid).
    pub coarse: Grid,
    /// Name of the value column (`cp`, `z`, …), e.g. for titles.
    pub value_name: String,
    /// The taps, when the input was taps.
    pub samples: Option<Samples>,
    /// What the input was.
    pub kind: InputKind,
    /// The refinement factor used.
    pub factor: usize,
}

impl PressureInputArgs {
    /// Whether the input is a grid or taps (explicit or detected, module docs).
    pub fn kind(&self) -> anyhow::Result<InputKind> {
        Ok(self.detect()?.0)
    }

    /// [`Self::kind`], and the text when detection read a grid file (so it is read once, not
    /// twice: the whole-process speed of `mesh` on a large grid).
    fn detect(&self) -> anyhow::Result<(InputKind, Option<String>)> {
        if let Some(k) = self.input_kind {
            return Ok((k, None));
        }
        let text = std::fs::read_to_string(&self.input)
            .with_context(|| format!("reading {}", self.input.display()))?;
        if is_tecplot(&self.input, &text) || !self.taps.filters.is_empty() {
            return Ok((InputKind::Taps, None));
        }
        let header = GridText::parse(&text, &self.input.display().to_string())?.header;
        let has = |n: &str| header.iter().any(|h| h.trim().eq_ignore_ascii_case(n));
        Ok(
            if header.len() == 3 && has(&self.taps.x_column) && has(&self.taps.y_column) {
                (InputKind::Grid, Some(text))
            } else {
                (InputKind::Taps, None)
            },
        )
    }

    /// Load the input and make the fine grid; `default_factor` applies to taps.
    pub fn load(&self, default_factor: usize) -> anyhow::Result<PressureInput> {
        let (kind, parsed) = self.detect()?;
        let factor = self.factor.unwrap_or(match kind {
            InputKind::Taps => default_factor,
            InputKind::Grid => 1,
        });
        if factor == 0 {
            bail!("--factor must be at least 1 (got 0)");
        }
        let (coarse, value_name, samples) = match kind {
            InputKind::Taps => {
                let g = grid_taps(&self.input, self.nx, self.ny, &self.taps)?;
                (g.grid, self.taps.z_column.clone(), Some(g.samples))
            }
            InputKind::Grid => {
                let text = match parsed {
                    Some(t) => t,
                    None => interp::csv::read_text(&self.input)?,
                };
                let table = GridText::parse(&text, &self.input.display().to_string())?;
                let (grid, name) = read_grid(&table, &self.taps)?;
                (grid, name, None)
            }
        };
        let fine = if factor > 1 {
            interp::refine(&coarse, factor, factor)
                .with_context(|| format!("refining {} ×{factor}", self.input.display()))?
        } else {
            coarse.clone()
        };
        Ok(PressureInput {
            fine,
            coarse,
            value_name,
            samples,
            kind,
            factor,
        })
    }

    /// The taps with their physical planform coordinates (columns [`PLANFORM_COLUMNS`]), read
    /// with the same columns and filters as the map, for [`interp::planform::Planform::fit`].
    pub fn planform_taps(&self) -> anyhow::Result<Vec<PlanformTap>> {
        if self.kind()? == InputKind::Grid {
            bail!(
                "{}: --planform needs the taps (with columns {}), not a grid",
                self.input.display(),
                PLANFORM_COLUMNS.join(", ")
            );
        }
        let filters = self.taps.row_filters()?;
        let read = |z: &str| -> anyhow::Result<Samples> {
            let spec = ColumnSpec {
                z: z.into(),
                ..self.taps.spec()
            };
            read_samples(&self.input, &spec, &filters)
                .with_context(|| format!("--planform reads column {z:?}"))
        };
        let [xp, ys, c] = PLANFORM_COLUMNS.map(read);
        let (xp, ys, c) = (xp?, ys?, c?);
        Ok(xp
            .points()
            .iter()
            .zip(ys.points())
            .zip(c.points())
            .map(|((a, b), c)| PlanformTap {
                x_over_c: a.x,
                eta: a.y,
                x_planform: a.z,
                y_span: b.z,
                local_chord: c.z,
            })
            .collect())
    }
}

/// The tap columns holding the physical planform: chordwise position, spanwise station, local
/// chord (the ONERA M6 file's names).
pub const PLANFORM_COLUMNS: [&str; 3] = ["x_planform_m", "y_span_m", "local_chord_m"];

/// A grid from a parsed grid CSV with `taps`' x and y column names and its detected value
/// column.
fn read_grid(table: &GridText, taps: &TapOptions) -> anyhow::Result<(Grid, String)> {
    let z = table.value_column(&taps.x_column, &taps.y_column)?;
    let spec = ColumnSpec {
        z: z.clone(),
        ..taps.spec()
    };
    let grid = table
        .grid(&spec)
        .map_err(|e| anyhow::anyhow!("{e} (a file of scattered points needs --input taps)"))?;
    Ok((grid, z))
}

#[cfg(test)]
mod tests {
    use super::*;
    use clap::Parser;

    #[derive(Parser)]
    struct Cli {
        #[command(flatten)]
        input: PressureInputArgs,
    }

    fn args(a: &[&str]) -> PressureInputArgs {
        Cli::try_parse_from(std::iter::once("t").chain(a.iter().copied()))
            .unwrap()
            .input
    }

    fn fixture(name: &str) -> String {
        format!("{}/../../fixtures/{name}", env!("CARGO_MANIFEST_DIR"))
    }

    #[test]
    fn taps_are_gridded_and_refined_and_grids_read_back_with_their_name() {
        let taps = fixture("interp/taps_small.csv");
        let a = args(&[
            &taps,
            "--z",
            "cp",
            "--filter",
            "surface=upper",
            "--nx",
            "5",
            "--ny",
            "4",
        ]);
        assert_eq!(a.kind().unwrap(), InputKind::Taps);
        assert_eq!(
            args(&[&taps]).kind().unwrap(),
            InputKind::Taps,
            "four columns"
        );
        let p = a.load(8).unwrap();
        assert_eq!((p.fine.nx(), p.fine.ny()), (33, 25));
        assert_eq!(p.value_name, "cp");
        assert_eq!(p.factor, 8);
        // the coarse grid written as `grid` does, then read back as a grid: factor 1
        let dir = std::env::temp_dir().join(format!("tv-pi-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let g = dir.join("g.csv");
        std::fs::write(&g, interp::csv::grid_to_csv_named(&p.coarse, "cp")).unwrap();
        let b = args(&[g.to_str().unwrap()]);
        assert_eq!(b.kind().unwrap(), InputKind::Grid);
        let q = b.load(8).unwrap();
        assert_eq!((q.factor, q.value_name.as_str()), (1, "cp"));
        assert_eq!(q.fine.nx(), 5);
        let r = args(&[g.to_str().unwrap(), "--factor", "2"])
            .load(8)
            .unwrap();
        assert_eq!(r.fine.nx(), 9);
        // a three-column file that is not a lattice: the error names the file and line
        let bad = dir.join("bad.csv");
        std::fs::write(&bad, "x,y,z\n0,0,1\n1,0,2\n0,1,3\n1,1,4\n1,1.5,4\n").unwrap();
        let e = format!("{:#}", args(&[bad.to_str().unwrap()]).load(8).unwrap_err());
        assert!(
            e.contains("bad.csv:6:") && e.contains("--input taps"),
            "{e}"
        );
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
