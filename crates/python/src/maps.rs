//! Pressure pictures from Python: [`contour()`] (`tunnelvis contour`, report §2.3) and
//! [`mesh()`] (`tunnelvis mesh`, report §2.4), from a [`Grid`] or from taps `(x, y, z)` gridded
//! and refined as the CLI grids and refines a taps file.

use std::path::Path;

use contour::{ContourOptions, LevelChoice};
use interp::akima::DEFAULT_NCP;
use interp::planform::{Planform, PlanformTap};
use interp::pressure_input::{PLANFORM_COLUMNS, fine_grid, grid_samples};
use mesh::draw::{Coloring, DrawOptions, LineKind, draw_mesh};
use mesh::{Surface, View, visible_pieces};
use numpy::PyReadonlyArray1;
use pyo3::prelude::*;
use scene::palette::Palette;
use scene::svg::SvgRasters;
use tek4115::encoder::{ColorCoordinates, RasterEncoding};

use crate::errors::{invalid, to_py};
use crate::grid::{ARRAYS, Grid, TapArrays, gridding, samples, tap_vectors};
use crate::picture::Picture;

/// Default refinement of taps for `contour` (the CLI's `CONTOUR_DEFAULT_FACTOR`).
const CONTOUR_TAPS_FACTOR: usize = 8;
/// Default refinement of taps for `mesh` (the CLI's `TAPS_DEFAULT_FACTOR`).
const MESH_TAPS_FACTOR: usize = 4;
/// Colours sampled from the palette for `color_by="z"` (the CLI's `HEIGHT_COLORS`).
const HEIGHT_COLORS: usize = 64;
/// Largest edge of a picture (the CLI's `--size` bound).
const MAX_SIZE_EDGE: u32 = 16384;

/// The first argument of `contour` and `mesh`: a grid, or taps `(x, y, z)`.
#[derive(FromPyObject)]
pub enum PressureSource<'py> {
    /// A grid (refined by `factor`, default 1).
    Grid(PyRef<'py, Grid>),
    /// Scattered taps, gridded first (`nx`, `ny`, `method`, …), then refined.
    Taps(TapArrays<'py>),
}

/// The gridding keywords shared by `contour` and `mesh` (the CLI's tap flags).
pub struct TapKeywords {
    nx: usize,
    ny: usize,
    method: String,
    xrange: Option<(f64, f64)>,
    yrange: Option<(f64, f64)>,
    extrapolate: bool,
    limit: bool,
    ncp: usize,
    merge_duplicates: bool,
}

/// What a map is drawn from.
struct Loaded {
    fine: Grid,
    taps: Option<(Vec<f64>, Vec<f64>)>,
}

/// The fine grid of `source`, as `interp::pressure_input::load` makes it from a file.
fn load(
    py: Python<'_>,
    source: &PressureSource<'_>,
    keywords: &TapKeywords,
    names: &(String, String, String),
    factor: Option<usize>,
    taps_factor: usize,
) -> PyResult<Loaded> {
    let (coarse, taps, factor) = match source {
        PressureSource::Grid(g) => ((*g).clone(), None, factor.unwrap_or(1)),
        PressureSource::Taps(arrays) => {
            let options = gridding(
                keywords.nx,
                keywords.ny,
                &keywords.method,
                keywords.xrange,
                keywords.yrange,
                keywords.extrapolate,
                keywords.limit,
                keywords.ncp,
                keywords.merge_duplicates,
            )?;
            let (x, y, z) = tap_vectors(arrays)?;
            let s = samples(&x, &y, &z)?;
            let gridded = py
                .detach(|| grid_samples(s, Path::new(ARRAYS), &options))
                .map_err(to_py)?;
            let grid = Grid {
                inner: gridded.grid,
                names: names.clone(),
            };
            (grid, Some((x, y)), factor.unwrap_or(taps_factor))
        }
    };
    let fine = py
        .detach(|| fine_grid(&coarse.inner, factor, Path::new(ARRAYS)))
        .map_err(to_py)?;
    Ok(Loaded {
        fine: Grid {
            inner: fine,
            names: coarse.names,
        },
        taps,
    })
}

/// The planform fitted to taps `(x, y)` and their physical positions (the CLI's `--planform`
/// reads the columns `x_planform_m, y_span_m, local_chord_m` of the taps file).
fn planform(
    taps: Option<&(Vec<f64>, Vec<f64>)>,
    columns: Option<(
        PyReadonlyArray1<'_, f64>,
        PyReadonlyArray1<'_, f64>,
        PyReadonlyArray1<'_, f64>,
    )>,
) -> PyResult<Option<Planform>> {
    let Some((xp, ys, c)) = columns else {
        return Ok(None);
    };
    let Some((x, y)) = taps else {
        return Err(invalid(format!(
            "planform: needs the taps (with columns {}), not a grid",
            PLANFORM_COLUMNS.join(", ")
        )));
    };
    let (xp, ys, c) = (xp.as_array(), ys.as_array(), c.as_array());
    if [xp.len(), ys.len(), c.len()] != [x.len(); 3] {
        return Err(invalid(format!(
            "planform: {} x_planform, {} y_span, {} local_chord values for {} taps",
            xp.len(),
            ys.len(),
            c.len(),
            x.len()
        )));
    }
    let taps: Vec<PlanformTap> = (0..x.len())
        .map(|k| PlanformTap {
            x_over_c: x[k],
            eta: y[k],
            x_planform: xp[k],
            y_span: ys[k],
            local_chord: c[k],
        })
        .collect();
    Planform::fit(&taps).map(Some).map_err(|e| {
        invalid(format!(
            "--planform: fitting the planform of {ARRAYS}: {}",
            crate::errors::message(&e)
        ))
    })
}

/// A palette by name, with the CLI's message.
fn palette(name: &str) -> PyResult<Palette> {
    Palette::by_name(name).ok_or_else(|| {
        invalid(format!(
            "--palette {name:?}: no such palette; use one of {}",
            Palette::names()
        ))
    })
}

/// A `(width, height)` checked as the CLI checks `--size`.
fn size((w, h): (u32, u32)) -> PyResult<(u32, u32)> {
    for (what, v) in [("width", w), ("height", h)] {
        if v == 0 || v > MAX_SIZE_EDGE {
            return Err(invalid(format!(
                "--size {w}x{h}: {what} must be 1..={MAX_SIZE_EDGE}"
            )));
        }
    }
    Ok((w, h))
}

/// contour(source, levels=16, levels_at=None, palette="diverging", range=None, size=None,
/// isolines=False, isoline_labels=False, taps=False, planform=None, title=None,
/// map_only=False, svg_cells=False, row_encoding="auto", factor=None, nx=41, ny=41,
/// method="akima1978", xrange=None, yrange=None, extrapolate=False, limit=False, ncp=…,
/// merge_duplicates=False, names=("x", "y", "z"))
///
/// A colour contour map (report §2.3) of a [`Grid`] or of taps `(x, y, z)` — the picture
/// `tunnelvis contour` draws with the same options. Taps are gridded (`nx × ny`, `method`) and
/// refined `factor` times (default 8; a grid's default is 1).
#[pyfunction(name = "contour")]
#[pyo3(signature = (source, levels = 16, levels_at = None, palette = "diverging", range = None,
    size = None, isolines = false, isoline_labels = false, taps = false, planform = None,
    title = None, map_only = false, svg_cells = false, row_encoding = "auto", factor = None,
    nx = 41, ny = 41, method = String::from("akima1978"), xrange = None, yrange = None, extrapolate = false,
    limit = false, ncp = DEFAULT_NCP, merge_duplicates = false,
    names = (String::from("x"), String::from("y"), String::from("z"))))]
#[allow(clippy::too_many_arguments)]
pub fn contour_picture(
    py: Python<'_>,
    source: PressureSource<'_>,
    levels: usize,
    levels_at: Option<Vec<f64>>,
    palette: &str,
    range: Option<(f64, f64)>,
    size: Option<(u32, u32)>,
    isolines: bool,
    isoline_labels: bool,
    taps: bool,
    planform: Option<(
        PyReadonlyArray1<'_, f64>,
        PyReadonlyArray1<'_, f64>,
        PyReadonlyArray1<'_, f64>,
    )>,
    title: Option<String>,
    map_only: bool,
    svg_cells: bool,
    row_encoding: &str,
    factor: Option<usize>,
    nx: usize,
    ny: usize,
    method: String,
    xrange: Option<(f64, f64)>,
    yrange: Option<(f64, f64)>,
    extrapolate: bool,
    limit: bool,
    ncp: usize,
    merge_duplicates: bool,
    names: (String, String, String),
) -> PyResult<Picture> {
    if map_only && planform.is_some() {
        return Err(invalid(
            "--map-only works in the grid's own coordinates; it cannot be combined with --planform",
        ));
    }
    if map_only && isoline_labels {
        return Err(invalid(
            "--map-only draws no decorations; it cannot be combined with --isoline-labels",
        ));
    }
    let palette = self::palette(palette)?;
    if levels == 0 {
        return Err(invalid("--levels 0: need at least 1 level"));
    }
    if let Some((lo, hi)) = range {
        if !(lo.is_finite() && hi.is_finite()) {
            return Err(invalid(format!("--range {lo}:{hi}: need finite numbers")));
        }
        if lo >= hi {
            return Err(invalid(format!(
                "--range {lo}:{hi}: the range is empty; need LO < HI"
            )));
        }
    }
    let levels = match levels_at {
        Some(at) => {
            if let Some(v) = at.iter().find(|v| !v.is_finite()) {
                return Err(invalid(format!("--levels-at: {v} is not a finite number")));
            }
            LevelChoice::At(at)
        }
        None => LevelChoice::Count(levels),
    };
    let size = match size {
        Some(s) => self::size(s)?,
        None if map_only => contour::map::DEFAULT_MAP_ONLY_SIZE,
        None => contour::map::DEFAULT_MAP_SIZE,
    };
    let raster = match row_encoding {
        "auto" => RasterEncoding::Auto,
        "raster" => RasterEncoding::RasterWrite,
        "runlength" => RasterEncoding::Runlength {
            max_runs_per_command: None,
        },
        other => {
            return Err(invalid(format!(
                "row_encoding {other:?}: use one of auto, raster, runlength"
            )));
        }
    };
    let keywords = TapKeywords {
        nx,
        ny,
        method,
        xrange,
        yrange,
        extrapolate,
        limit,
        ncp,
        merge_duplicates,
    };
    let loaded = load(py, &source, &keywords, &names, factor, CONTOUR_TAPS_FACTOR)?;
    let planform = self::planform(loaded.taps.as_ref(), planform)?;
    let markers = match (&loaded.taps, taps) {
        (Some((x, y)), true) => x.iter().copied().zip(y.iter().copied()).collect(),
        (None, true) => {
            return Err(invalid(
                "--taps: the input is a grid; tap markers need the taps",
            ));
        }
        _ => Vec::new(),
    };
    let names = &loaded.fine.names;
    let (x_label, y_label) = if planform.is_some() {
        (
            PLANFORM_COLUMNS[0].to_string(),
            PLANFORM_COLUMNS[1].to_string(),
        )
    } else {
        (names.0.clone(), names.1.clone())
    };
    let opts = ContourOptions {
        levels,
        range,
        palette,
        size,
        isolines: isolines || isoline_labels,
        isoline_labels,
        taps: markers,
        planform,
        title: title.unwrap_or_else(|| names.2.clone()),
        x_label,
        y_label,
    };
    let fine = &loaded.fine.inner;
    let map = py
        .detach(|| {
            if map_only {
                contour::map_only(fine, &opts)
            } else {
                contour::contour_map(fine, &opts)
            }
        })
        .map_err(to_py)?;
    let svg = if svg_cells {
        SvgRasters::CellPolygons
    } else {
        SvgRasters::EmbeddedPng
    };
    let tek = tek4115::SceneEncodeOptions {
        raster,
        ..Default::default()
    };
    Ok(Picture::new(map.scene, svg, tek))
}

/// mesh(source, azimuth=30, elevation=25, exaggerate=1, perspective=None, lines="hardware",
/// size=(1280, 1024), negate=False, planform=None, axes=False, color_by=None,
/// palette="viridis", color_coordinates="percent", factor=None, nx=41, ny=41, …)
///
/// The report's surface mesh (§2.4) of a [`Grid`] or of taps, hidden lines removed exactly —
/// the picture `tunnelvis mesh` draws with the same options. Taps are refined 4 times by
/// default (a grid's default is 1).
#[pyfunction(name = "mesh")]
#[pyo3(signature = (source, azimuth = 30.0, elevation = 25.0, exaggerate = 1.0,
    perspective = None, lines = "hardware", size = (1280, 1024), negate = false,
    planform = None, axes = false, color_by = None, palette = "viridis",
    color_coordinates = "percent", factor = None, nx = 41, ny = 41, method = String::from("akima1978"),
    xrange = None, yrange = None, extrapolate = false, limit = false, ncp = DEFAULT_NCP,
    merge_duplicates = false,
    names = (String::from("x"), String::from("y"), String::from("z"))))]
#[allow(clippy::too_many_arguments)]
pub fn mesh_picture(
    py: Python<'_>,
    source: PressureSource<'_>,
    azimuth: f64,
    elevation: f64,
    exaggerate: f64,
    perspective: Option<f64>,
    lines: &str,
    size: (u32, u32),
    negate: bool,
    planform: Option<(
        PyReadonlyArray1<'_, f64>,
        PyReadonlyArray1<'_, f64>,
        PyReadonlyArray1<'_, f64>,
    )>,
    axes: bool,
    color_by: Option<&str>,
    palette: &str,
    color_coordinates: &str,
    factor: Option<usize>,
    nx: usize,
    ny: usize,
    method: String,
    xrange: Option<(f64, f64)>,
    yrange: Option<(f64, f64)>,
    extrapolate: bool,
    limit: bool,
    ncp: usize,
    merge_duplicates: bool,
    names: (String, String, String),
) -> PyResult<Picture> {
    let (width, height) = self::size(size)?;
    let palette = Palette::by_name(palette).ok_or_else(|| {
        invalid(format!(
            "--palette {palette:?}: unknown; use one of {}",
            Palette::names()
        ))
    })?;
    let kind = match lines {
        "hardware" => LineKind::Hardware,
        "software" => LineKind::Software,
        other => {
            return Err(invalid(format!(
                "lines {other:?}: use hardware or software"
            )));
        }
    };
    let by_height = match color_by {
        None => false,
        Some("z") => true,
        Some(other) => return Err(invalid(format!("color_by {other:?}: use \"z\" or None"))),
    };
    let coordinates = match color_coordinates {
        "percent" => ColorCoordinates::RgbPercent,
        "machine" => ColorCoordinates::MachineRgb,
        other => {
            return Err(invalid(format!(
                "color_coordinates {other:?}: use percent or machine"
            )));
        }
    };
    let keywords = TapKeywords {
        nx,
        ny,
        method,
        xrange,
        yrange,
        extrapolate,
        limit,
        ncp,
        merge_duplicates,
    };
    let loaded = load(py, &source, &keywords, &names, factor, MESH_TAPS_FACTOR)?;
    let planform = self::planform(loaded.taps.as_ref(), planform)?;
    let names = loaded.fine.names.clone();
    let mut grid = loaded.fine.inner;
    if negate {
        let (gx, gy, gz) = grid.into_parts();
        grid = interp::Grid::new(gx, gy, gz.into_iter().map(|v| -v).collect()).map_err(to_py)?;
    }
    let view = View {
        azimuth_deg: azimuth,
        elevation_deg: elevation,
        exaggeration: exaggerate,
        perspective_distance: perspective,
    };
    let coloring = if by_height {
        Coloring::ByHeight {
            palette: palette.sample(HEIGHT_COLORS),
            range: grid.z_range().unwrap_or((0.0, 1.0)),
        }
    } else {
        Coloring::Single
    };
    let axes = axes.then(|| {
        let (x, y) = if planform.is_some() {
            (
                PLANFORM_COLUMNS[0].to_string(),
                PLANFORM_COLUMNS[1].to_string(),
            )
        } else {
            (names.0.clone(), names.1.clone())
        };
        let z = if negate {
            format!("-{}", names.2)
        } else {
            names.2.clone()
        };
        mesh::axes::AxesOptions {
            titles: [x, y, z],
            ..mesh::axes::AxesOptions::default()
        }
    });
    let scene = py.detach(|| -> Result<scene::Scene, String> {
        let surface = match &planform {
            Some(p) => Surface::with_positions(&grid, &view, |xc, eta| p.to_physical(xc, eta)),
            None => Surface::new(&grid, &view),
        }
        .map_err(|e| {
            format!(
                "{ARRAYS}: cannot build the mesh: {}",
                crate::errors::message(&e)
            )
        })?;
        let visibility = visible_pieces(&surface);
        let opts = DrawOptions {
            width,
            height,
            lines: kind,
            coloring,
            axes,
            ..DrawOptions::default()
        };
        let mut s =
            draw_mesh(&surface, &visibility, &opts).map_err(|e| crate::errors::message(&e))?;
        // hardware lines: end points on terminal addresses, as the CLI snaps them
        s.snap_to_terminal_addresses();
        Ok(s)
    });
    let scene = scene.map_err(invalid)?;
    let mut tek = tek4115::SceneEncodeOptions::default();
    tek.encoder.color_coordinates = coordinates;
    Ok(Picture::new(scene, SvgRasters::CellPolygons, tek))
}
