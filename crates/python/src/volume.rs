//! Volume pictures from Python: [`volume()`] (`tunnelvis volume`, report Ch. 3–5) from a 3-D
//! numpy array of densities, composed by the library's `volume::job::PictureJob` exactly as
//! the CLI composes the picture of a raw file with the same samples.
//!
//! The array is never copied: the Python wrapper (`tunnelvis.volume`) hands over a flat
//! `uint8` view of its memory, and [`formats::raw_slice::RawSlice`] reads it plane by plane as
//! the raw reader reads a file's bytes (the same conversions, checks and errors, `<array>`
//! standing for the file), from every core at once. The GIL is released during the render.

use std::path::Path;

use formats::OpenOptions;
use formats::raw::RawFormat;
use formats::raw_slice::RawSlice;
use glam::DVec3;
use numpy::PyReadonlyArray1;
use pyo3::prelude::*;
use scene::palette::Palette;
use tek4115::encoder::{ColorCoordinates, RasterEncoding};
use volume::display::{BitDepth, Placement};
use volume::job::{Drawing, MAX_ZOOM, PictureJob, RenderProgress, Source, check_drawing};
use volume::model::{FacetHeights, ObstacleLight, Orientation, PlaneCount, ReportReadings};
use volume::normals::Normals;
use volume::picture::{PictureOptions, WindowChoice};
use volume::render::{Axis, ViewAxis};
use volume::rotated::Method;
use volume::transfer::Window;
use volume::view::Rotation;
use volume::view_choice::{PhaseChoice, ViewChoice};

use crate::errors::{invalid, to_py};
use crate::picture::Picture;
use crate::readers::{endian, sample_type};

/// What names the density array in error messages (where the CLI names the raw file).
pub const DENSITY: &str = "<array>";
/// What names the obstacle mask array in error messages.
pub const OBSTACLE: &str = "<obstacle>";
/// Largest `upsample` (the CLI's `--upsample` bound).
const MAX_UPSAMPLE: usize = 16;
/// The report's raster painting: 50 display units per RUNLENGTH WRITE (Ch. 3.2).
const REPORT_UNITS_PER_COMMAND: usize = 50;

/// A 3-D array as the Python wrapper hands it over: its memory as a flat `uint8` view, its
/// lattice `(nx, ny, nz)` (i fastest in memory), its sample type and byte order.
pub type ArrayBytes<'py> = (
    PyReadonlyArray1<'py, u8>,
    (usize, usize, usize),
    String,
    String,
);

/// `window=`: `"auto"` or `(lo, hi)`.
#[derive(FromPyObject)]
pub enum WindowArg {
    /// `(lo, hi)`.
    Range((f64, f64)),
    /// `"auto"`.
    Named(String),
}

/// `progress=`: `True` (a bar on `sys.stderr`) or a callable `(done, total)`.
#[derive(FromPyObject)]
pub enum ProgressArg<'py> {
    /// Shown on `sys.stderr`, or not.
    Shown(bool),
    /// Called with `(planes_done, planes)`.
    Callback(Bound<'py, PyAny>),
}

/// A [`RenderProgress`] for Python: the planes as a bar on `sys.stderr` or through a callable,
/// each time taking the GIL back for the moment of the report (at most ~100 reports).
struct PyProgress {
    callback: Option<Py<PyAny>>,
    stderr: bool,
    planes: usize,
    last: usize,
}

impl PyProgress {
    /// Report `done` planes: the first and last reports always, others at least 1 % apart.
    fn report(&mut self, done: usize, first: bool) {
        let step = (self.planes / 100).max(1);
        if !first && done != self.planes && done < self.last + step {
            return;
        }
        self.last = done;
        Python::attach(|py| {
            if let Some(f) = &self.callback {
                // a failing callback must not stop the render: its error is printed
                if let Err(e) = f.call1(py, (done, self.planes)) {
                    e.print(py);
                }
            } else if self.stderr {
                let width = 40;
                let filled = done * width / self.planes.max(1);
                let line = format!(
                    "\rrendering [{}{}] {done}/{} planes",
                    "#".repeat(filled),
                    "-".repeat(width - filled),
                    self.planes
                );
                let _ = write_stderr(py, &line);
            }
        });
    }
}

/// Write `text` to Python's `sys.stderr` (what Jupyter shows), flushed.
fn write_stderr(py: Python<'_>, text: &str) -> PyResult<()> {
    let stderr = py.import("sys")?.getattr("stderr")?;
    stderr.call_method1("write", (text,))?;
    stderr.call_method0("flush")?;
    Ok(())
}

impl RenderProgress for PyProgress {
    fn chosen(&mut self, flags: &str) {
        if self.stderr {
            Python::attach(|py| {
                let _ = write_stderr(py, &format!("picture: {flags}\n"));
            });
        }
    }

    fn start(&mut self, planes: usize) {
        self.planes = planes;
        self.last = 0;
        self.report(0, true);
    }

    fn advance(&mut self, done: usize) {
        self.report(done, false);
    }

    fn finish(&mut self) {
        if self.stderr && self.callback.is_none() {
            Python::attach(|py| {
                let _ = write_stderr(py, "\n");
            });
        }
    }
}

/// The raw format of an array's samples (`sentinel` and `clamp_negative` for densities).
fn raw_format(
    sample: &str,
    order: &str,
    sentinel: Option<f32>,
    clamp: bool,
) -> PyResult<RawFormat> {
    Ok(RawFormat {
        sample: sample_type(sample)?,
        endian: endian(order)?,
        obstacle_sentinel: sentinel,
        clamp_negative: clamp,
    })
}

/// A keyword's value among `names` (the CLI's value names), or the CLI's kind of refusal.
fn choice<T: Copy>(keyword: &str, value: &str, names: &[(&str, T)]) -> PyResult<T> {
    names
        .iter()
        .find(|(n, _)| *n == value)
        .map(|&(_, v)| v)
        .ok_or_else(|| {
            let all: Vec<&str> = names.iter().map(|(n, _)| *n).collect();
            invalid(format!(
                "{keyword}={value:?}: expected one of {}",
                all.join(", ")
            ))
        })
}

/// `view_axis=`: `"z"` (the report's), `"x"`, `"y"`, `"-z"`, `"-x"`, `"-y"` (also i, j, k).
fn view_axis(s: &str) -> PyResult<ViewAxis> {
    let (reversed, name) = match s.strip_prefix('-') {
        Some(rest) => (true, rest),
        None => (false, s.strip_prefix('+').unwrap_or(s)),
    };
    let axis = choice(
        "view_axis",
        name,
        &[
            ("x", Axis::X),
            ("y", Axis::Y),
            ("z", Axis::Z),
            ("i", Axis::X),
            ("j", Axis::Y),
            ("k", Axis::Z),
        ],
    )
    .map_err(|_| invalid(format!("view_axis={s:?}: expected x, y, z, -x, -y or -z")))?;
    Ok(ViewAxis { axis, reversed })
}

/// A direction `(x, y, z)`: finite and not zero.
fn direction(keyword: &str, v: Option<(f64, f64, f64)>) -> PyResult<Option<DVec3>> {
    let Some((x, y, z)) = v else {
        return Ok(None);
    };
    let d = DVec3::new(x, y, z);
    if !d.is_finite() {
        return Err(invalid(format!("{keyword}={v:?}: numbers must be finite")));
    }
    if d.length_squared() == 0.0 {
        return Err(invalid(format!(
            "{keyword}={v:?}: the direction must not be zero"
        )));
    }
    Ok(Some(d))
}

/// volume(density, obstacle=None, *, rotate=None, view_dir=None, light=None, phase=None,
/// g=None, method="auto", spacing=None, ray_spacing=1.0, oversample=1, normals=None,
/// window=None, exposure=None, upsample=1, palette=None, colorbar=False, title=None, zoom=3,
/// bits=8, screen=False, runlength="report", color_coordinates="percent",
/// placement="centre", view_axis=None, orientation="rows", alpha=0.005, approx=1.0,
/// density_scale=None, intensity=255.0, fractional_planes=False, return_attenuation=False,
/// facets="t", sigma=0.35, w1=1.0, w2=None, cutoff_degrees=90.0,
/// obstacle_light="transmitted", sentinel=None, clamp_negative=False, solid_value=None,
/// obstacle_threshold=None, pack=1, progress=None)
///
/// A particle-volume picture (report Ch. 3–5): the picture `tunnelvis volume` renders from a
/// raw file holding the same samples with the same flags (keyword `x_y` for flag `--x-y`;
/// tuples for comma lists: `rotate=(30, 20)` is `--rotate 30,20`), byte for byte.
///
/// `density`: a 3-D float32, uint8 or uint16 array of D(i, j, k), i fastest in memory — a
/// C-ordered array of shape (nz, ny, nx) indexed `a[k, j, i]` (what `read_volume` returns),
/// or a Fortran-ordered array of shape (nx, ny, nz) indexed `a[i, j, k]`: the same bytes. k
/// is the report's viewing axis (the eye looks along +k by default). Contiguous arrays are
/// read where they lie, without a copy (either byte order); others are copied into C order.
/// +inf in float32 data (or `sentinel`) is solid. `obstacle`: a mask array of the same
/// lattice, solid where non-zero (or equal to `solid_value`).
///
/// Returns a `Picture` (`png_bytes`, `tek_bytes`, `save`, `to_numpy`, `summary`). The GIL is
/// released while rendering; `progress=True` draws the planes on `sys.stderr`, a callable is
/// called with `(planes_done, planes)`. Errors raise `TunnelvisError` with the CLI's message
/// (`<array>` where it names the file).
#[pyfunction(name = "volume")]
#[pyo3(signature = (density, obstacle = None, *, rotate = None, view_dir = None, light = None,
    phase = None, g = None, method = "auto", spacing = None, ray_spacing = 1.0, oversample = 1,
    normals = None, window = None, exposure = None, upsample = 1, palette = None,
    colorbar = false, title = None, zoom = 3, bits = 8, screen = false, runlength = "report",
    color_coordinates = "percent", placement = "centre", view_axis = None,
    orientation = "rows", alpha = 0.005, approx = 1.0, density_scale = None, intensity = 255.0,
    fractional_planes = false, return_attenuation = false, facets = "t",
    sigma = volume::model::DEFAULT_SIGMA, w1 = 1.0, w2 = None, cutoff_degrees = 90.0,
    obstacle_light = "transmitted", sentinel = None, clamp_negative = false,
    solid_value = None, obstacle_threshold = None, pack = 1, progress = None))]
#[allow(clippy::too_many_arguments)]
pub fn volume_picture(
    py: Python<'_>,
    density: ArrayBytes<'_>,
    obstacle: Option<ArrayBytes<'_>>,
    rotate: Option<Vec<f64>>,
    view_dir: Option<(f64, f64, f64)>,
    light: Option<(f64, f64, f64)>,
    phase: Option<&str>,
    g: Option<f64>,
    method: &str,
    spacing: Option<(f64, f64, f64)>,
    ray_spacing: f64,
    oversample: usize,
    normals: Option<&str>,
    window: Option<WindowArg>,
    exposure: Option<&str>,
    upsample: usize,
    palette: Option<&str>,
    colorbar: bool,
    title: Option<String>,
    zoom: usize,
    bits: u8,
    screen: bool,
    runlength: &str,
    color_coordinates: &str,
    placement: &str,
    view_axis: Option<&str>,
    orientation: &str,
    alpha: f64,
    approx: f64,
    density_scale: Option<f64>,
    intensity: f64,
    fractional_planes: bool,
    return_attenuation: bool,
    facets: &str,
    sigma: f64,
    w1: f64,
    w2: Option<f64>,
    cutoff_degrees: f64,
    obstacle_light: &str,
    sentinel: Option<f32>,
    clamp_negative: bool,
    solid_value: Option<f32>,
    obstacle_threshold: Option<f32>,
    pack: usize,
    progress: Option<ProgressArg<'_>>,
) -> PyResult<Picture> {
    // the checks the CLI's flag parser makes
    if !(1..=MAX_ZOOM).contains(&zoom) {
        return Err(invalid(format!(
            "zoom={zoom}: expected a zoom from 1 to {MAX_ZOOM}"
        )));
    }
    if pack == 0 {
        return Err(invalid("pack=0: expected a pack factor of at least 1"));
    }
    if !(1..=MAX_UPSAMPLE).contains(&upsample) {
        return Err(invalid(format!(
            "upsample={upsample}: expected an upsampling factor from 1 to {MAX_UPSAMPLE}"
        )));
    }
    if bits != 8 && bits != 16 {
        return Err(invalid(format!("bits={bits}: expected 8 or 16")));
    }
    if exposure.is_some() && density_scale.is_some() {
        return Err(invalid(
            "exposure=\"auto\" chooses density_scale: give one of them, not both",
        ));
    }
    if rotate.is_some() && (view_axis.is_some() || view_dir.is_some()) {
        return Err(invalid(
            "rotate= cannot be used with view_axis= or view_dir= (give one view)",
        ));
    }
    if view_dir.is_some() && view_axis.is_some() {
        return Err(invalid("view_dir= cannot be used with view_axis="));
    }
    let rotate = match rotate.as_deref() {
        None => None,
        Some([yaw, pitch]) => Some((*yaw, *pitch, 0.0)),
        Some([yaw, pitch, roll]) => Some((*yaw, *pitch, *roll)),
        Some(other) => {
            return Err(invalid(format!(
                "rotate={other:?}: expected (yaw, pitch) or (yaw, pitch, roll) in degrees"
            )));
        }
    };
    if let Some((y, p, r)) = rotate
        && !(y.is_finite() && p.is_finite() && r.is_finite())
    {
        return Err(invalid(format!(
            "rotate={rotate:?}: numbers must be finite"
        )));
    }
    let spacing = match spacing {
        None => None,
        Some((x, y, z)) if x > 0.0 && y > 0.0 && z > 0.0 => Some(DVec3::new(x, y, z)),
        Some(s) => {
            return Err(invalid(format!(
                "spacing={s:?}: expected three positive numbers (sx, sy, sz)"
            )));
        }
    };
    let window = match window {
        None => None,
        Some(WindowArg::Named(s)) if s == "auto" => Some(WindowChoice::Auto),
        Some(WindowArg::Named(s)) => {
            return Err(invalid(format!(
                "window={s:?}: expected (lo, hi) or \"auto\""
            )));
        }
        Some(WindowArg::Range((lo, hi))) => {
            Some(WindowChoice::Range(Window::new(lo, hi).map_err(to_py)?))
        }
    };
    let auto_exposure = match exposure {
        None => false,
        Some("auto") => true,
        Some(other) => return Err(invalid(format!("exposure={other:?}: expected \"auto\""))),
    };
    let palette = match palette {
        None => None,
        Some(name) => Some(Palette::by_name(name).ok_or_else(|| {
            invalid(format!(
                "palette={name:?}: expected one of {}",
                Palette::names()
            ))
        })?),
    };
    let placement = choice(
        "placement",
        placement,
        &[
            ("centre", Placement::Centred),
            ("lower-left", Placement::LowerLeft),
        ],
    )?;
    let readings = ReportReadings {
        alpha,
        approx,
        density_scale: density_scale.unwrap_or(1.0),
        source: intensity,
        planes: if fractional_planes {
            PlaneCount::Fractional
        } else {
            PlaneCount::Floor
        },
        return_attenuation,
        facets: choice(
            "facets",
            facets,
            &[("t", FacetHeights::Smoothed), ("s", FacetHeights::Surface)],
        )?,
        sigma,
        w1,
        w2: w2.unwrap_or_else(|| volume::model::unit_peak_w2(sigma)),
        cutoff: cutoff_degrees.to_radians(),
        obstacle_light: choice(
            "obstacle_light",
            obstacle_light,
            &[
                ("transmitted", ObstacleLight::Transmitted),
                ("source", ObstacleLight::Source),
            ],
        )?,
        orientation: choice(
            "orientation",
            orientation,
            &[
                ("rows", Orientation::IRowsJColumns),
                ("xy", Orientation::IRightJUp),
            ],
        )?,
    };
    readings.validate().map_err(to_py)?;
    let view = ViewChoice {
        rotate: rotate.map(|(yaw, pitch, roll)| Rotation { yaw, pitch, roll }),
        view_dir: direction("view_dir", view_dir)?,
        method: choice(
            "method",
            method,
            &[
                ("auto", None),
                ("exact", Some(Method::Exact)),
                ("nearest", Some(Method::Nearest)),
                ("shear-warp", Some(Method::ShearWarp)),
            ],
        )?,
        spacing,
        ray_spacing,
        oversample,
        light: direction("light", light)?,
        phase: phase
            .map(|p| {
                choice(
                    "phase",
                    p,
                    &[
                        ("isotropic", PhaseChoice::Isotropic),
                        ("hg", PhaseChoice::HenyeyGreenstein),
                    ],
                )
            })
            .transpose()?,
        g,
        normals: normals
            .map(|n| {
                choice(
                    "normals",
                    n,
                    &[("smooth", Normals::Smooth), ("facets", Normals::Facets)],
                )
            })
            .transpose()?,
    };
    let job = PictureJob {
        readings,
        view_axis: view_axis
            .map(self::view_axis)
            .transpose()?
            .unwrap_or_default(),
        rotated: view.rotated_view(readings).map_err(to_py)?,
        drawing: Drawing {
            zoom,
            depth: if bits == 16 {
                BitDepth::Sixteen
            } else {
                BitDepth::Eight
            },
            screen,
            placement,
        },
        picture: PictureOptions {
            window,
            auto_exposure,
            upsample,
            palette,
            colorbar,
            title,
            axes: None,
            color_by: None,
        },
    };
    check_drawing(job.drawing_request(bits, screen)).map_err(to_py)?;
    let raster = choice(
        "runlength",
        runlength,
        &[
            (
                "report",
                RasterEncoding::Runlength {
                    max_runs_per_command: Some(REPORT_UNITS_PER_COMMAND),
                },
            ),
            (
                "rows",
                RasterEncoding::Runlength {
                    max_runs_per_command: None,
                },
            ),
            ("auto", RasterEncoding::Auto),
        ],
    )?;
    let coordinates = choice(
        "color_coordinates",
        color_coordinates,
        &[
            ("percent", ColorCoordinates::RgbPercent),
            ("machine", ColorCoordinates::MachineRgb),
        ],
    )?;
    let mut tek = tek4115::SceneEncodeOptions::default();
    tek.encoder.color_coordinates = coordinates;
    tek.raster = raster;

    let open = OpenOptions {
        sentinel,
        clamp_negative,
        solid_value,
        threshold: obstacle_threshold,
        pack,
        ..Default::default()
    };
    let (bytes, (nx, ny, nz), sample, order) = &density;
    let dims = formats::Dims::new(*nx, *ny, *nz).map_err(to_py)?;
    let density_format = raw_format(sample, order, sentinel, clamp_negative)?;
    let density_bytes = bytes.as_slice()?;
    let mask = match &obstacle {
        None => None,
        Some((bytes, (mx, my, mz), sample, order)) => {
            if (*mx, *my, *mz) != (*nx, *ny, *nz) {
                return Err(invalid(format!(
                    "obstacle: a {mx}×{my}×{mz} mask for a {nx}×{ny}×{nz} volume (the mask has the density's dimensions)"
                )));
            }
            Some((bytes.as_slice()?, raw_format(sample, order, None, false)?))
        }
    };
    let mut progress = match progress {
        None | Some(ProgressArg::Shown(false)) => None,
        Some(ProgressArg::Shown(true)) => Some(PyProgress {
            callback: None,
            stderr: true,
            planes: 0,
            last: 0,
        }),
        Some(ProgressArg::Callback(f)) => Some(PyProgress {
            callback: Some(f.unbind()),
            stderr: false,
            planes: 0,
            last: 0,
        }),
    };
    let (image, summary) = py
        .detach(|| {
            let source = density_source(density_bytes, dims, density_format, mask, &open)?;
            let source = job.upsampled(source)?;
            job.check_picture(source.dims(), true)?;
            match progress.as_mut() {
                Some(p) => job.render(source, p),
                None => job.render(source, &mut volume::job::Quiet),
            }
        })
        .map_err(to_py)?;
    Ok(Picture::volume(job, image, tek, summary))
}

/// The plane source of a density array (and its obstacle mask) with the adapters of `open`
/// (sentinel and clamping in the samples, mask, threshold, packing), borrowing the arrays.
fn density_source<'a>(
    density: &'a [u8],
    dims: formats::Dims,
    format: RawFormat,
    mask: Option<(&'a [u8], RawFormat)>,
    open: &OpenOptions,
) -> Result<Source<'a>, volume::VolumeError> {
    let base: Source<'a> = Box::new(RawSlice::new(density, Path::new(DENSITY), dims, format)?);
    let mask: Option<Source<'a>> = match mask {
        Some((bytes, format)) => Some(Box::new(RawSlice::new(
            bytes,
            Path::new(OBSTACLE),
            dims,
            format,
        )?)),
        None => None,
    };
    Ok(formats::open::compose_with_mask(base, mask, open)?)
}

/// _borrowed_address(density) — the address of the memory the plane source of
/// `volume(density)` reads (for the test that proves no copy is made).
#[pyfunction(name = "_borrowed_address")]
pub fn borrowed_address(density: ArrayBytes<'_>) -> PyResult<usize> {
    let (bytes, (nx, ny, nz), sample, order) = &density;
    let dims = formats::Dims::new(*nx, *ny, *nz).map_err(to_py)?;
    let slice = RawSlice::new(
        bytes.as_slice()?,
        Path::new(DENSITY),
        dims,
        raw_format(sample, order, None, false)?,
    )
    .map_err(to_py)?;
    Ok(slice.bytes().as_ptr() as usize)
}
