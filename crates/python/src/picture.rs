//! [`Picture`]: what `contour`, `mesh` (and later `volume`) return — a [`scene::Scene`] with the
//! way the CLI writes it: `.png` by the direct raster render, `.svg` with the command's raster
//! style, `.tek` with the command's encoder options. Every output is the CLI's bytes for the same
//! picture.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use numpy::{PyArray1, PyArray3, PyArrayMethods};
use pyo3::exceptions::PyOSError;
use pyo3::prelude::*;
use pyo3::types::PyBytes;
use scene::Scene;
use scene::svg::SvgRasters;
use tek4115::SceneEncodeOptions;

use crate::errors::{invalid, to_py};

/// A picture: `to_numpy()`, `save(path)`, `tek_bytes()`, `svg_bytes()`, `png_bytes()`, shown
/// inline by Jupyter (`_repr_png_`).
#[pyclass(module = "tunnelvis", frozen)]
pub struct Picture {
    scene: Scene,
    svg: SvgRasters,
    tek: SceneEncodeOptions,
    rgb: OnceLock<image::RgbImage>,
}

impl Picture {
    /// A picture of `scene`, written as SVG with `svg` rasters and as `.tek` with `tek`.
    pub fn new(scene: Scene, svg: SvgRasters, tek: SceneEncodeOptions) -> Self {
        Self {
            scene,
            svg,
            tek,
            rgb: OnceLock::new(),
        }
    }

    /// The direct render (the CLI's `.png`), made once.
    fn rgb(&self, py: Python<'_>) -> &image::RgbImage {
        if let Some(img) = self.rgb.get() {
            return img;
        }
        let img = py.detach(|| self.scene.render_rgb());
        self.rgb.get_or_init(|| img)
    }

    /// The `.tek` stream.
    fn tek(&self, py: Python<'_>) -> PyResult<Vec<u8>> {
        py.detach(|| {
            let mut out = Vec::new();
            tek4115::encode_scene(&self.scene, &self.tek, &mut out).map(|_| out)
        })
        .map_err(to_py)
    }

    /// The `.svg` document.
    fn svg(&self, py: Python<'_>) -> PyResult<Vec<u8>> {
        py.detach(|| {
            let mut out = Vec::new();
            scene::svg::write_svg(&self.scene, self.svg, &mut out).map(|()| out)
        })
        .map_err(to_py)
    }

    /// The `.png` file, encoded as the CLI encodes it (the `image` crate's PNG encoder, its
    /// defaults).
    fn png(&self, py: Python<'_>) -> PyResult<Vec<u8>> {
        let img = self.rgb(py);
        py.detach(|| png_bytes(img)).map_err(to_py)
    }
}

/// `img` as PNG bytes, as the CLI's `encode_png` writes them.
pub fn png_bytes(img: &image::RgbImage) -> Result<Vec<u8>, image::ImageError> {
    use image::ImageEncoder;
    let mut out = Vec::new();
    image::codecs::png::PngEncoder::new(&mut out).write_image(
        img.as_raw(),
        img.width(),
        img.height(),
        image::ExtendedColorType::Rgb8,
    )?;
    Ok(out)
}

/// Write `bytes` to `path` atomically (a temporary file beside it, then a rename), as the CLI
/// writes its outputs: a failed write leaves no partial file and keeps an existing one.
fn write_atomic(path: &Path, bytes: &[u8]) -> std::io::Result<()> {
    let dir = path
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let name = path
        .file_name()
        .ok_or_else(|| std::io::Error::new(std::io::ErrorKind::InvalidInput, "not a file name"))?;
    let mut tmp_name = std::ffi::OsString::from(".");
    tmp_name.push(name);
    tmp_name.push(format!(".{}.tmp", std::process::id()));
    let tmp = dir.join(tmp_name);
    let written = std::fs::File::create(&tmp).and_then(|mut f| {
        f.write_all(bytes)?;
        f.sync_all()
    });
    match written.and_then(|()| std::fs::rename(&tmp, path)) {
        Ok(()) => Ok(()),
        Err(e) => {
            let _ = std::fs::remove_file(&tmp);
            Err(e)
        }
    }
}

#[pymethods]
impl Picture {
    /// Width in pixels.
    #[getter]
    fn width(&self) -> u32 {
        self.scene.width
    }

    /// Height in pixels.
    #[getter]
    fn height(&self) -> u32 {
        self.scene.height
    }

    /// The direct render as an `H × W × 3` uint8 array (the CLI's `.png` pixels).
    fn to_numpy<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArray3<u8>>> {
        let img = self.rgb(py);
        let (w, h) = (img.width() as usize, img.height() as usize);
        PyArray1::from_slice(py, img.as_raw()).reshape([h, w, 3])
    }

    /// The 4115 command stream (the CLI's `.tek` bytes).
    fn tek_bytes<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyBytes>> {
        Ok(PyBytes::new(py, &self.tek(py)?))
    }

    /// The SVG document (the CLI's `.svg` bytes).
    fn svg_bytes<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyBytes>> {
        Ok(PyBytes::new(py, &self.svg(py)?))
    }

    /// The PNG file (the CLI's `.png` bytes).
    fn png_bytes<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyBytes>> {
        Ok(PyBytes::new(py, &self.png(py)?))
    }

    /// Jupyter's inline image.
    fn _repr_png_<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyBytes>> {
        self.png_bytes(py)
    }

    /// save(path): write `.png`, `.svg` or `.tek` by the extension (atomically).
    fn save(&self, py: Python<'_>, path: PathBuf) -> PyResult<()> {
        let ext = path
            .extension()
            .and_then(|e| e.to_str())
            .map(str::to_ascii_lowercase)
            .unwrap_or_default();
        let bytes = match ext.as_str() {
            "png" => self.png(py)?,
            "svg" => self.svg(py)?,
            "tek" => self.tek(py)?,
            _ => {
                return Err(invalid(format!(
                    "{}: unknown output type {ext:?}; use .png, .svg or .tek",
                    path.display()
                )));
            }
        };
        py.detach(|| write_atomic(&path, &bytes))
            .map_err(|e| PyOSError::new_err(format!("writing {}: {e}", path.display())))
    }

    fn __repr__(&self) -> String {
        format!("Picture({}×{})", self.scene.width, self.scene.height)
    }
}
