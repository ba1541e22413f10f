//! [`Picture`]: what `contour`, `mesh` (and later `volume`) return — a [`scene::Scene`] with the
//! way the CLI writes it: `.png` by the direct raster render, `.svg` with the command's raster
//! style, `.tek` with the command's encoder options. Every output is the CLI's bytes for the same
//! picture. `tek.view` returns the emulator's screen as a picture too: its `.png` is
//! `tunnelvis view`'s, its `.tek` the stream itself, and it has no `.svg`.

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
    content: Content,
    rgb: OnceLock<image::RgbImage>,
}

/// What a [`Picture`] is drawn from.
enum Content {
    /// A scene of `contour`/`mesh`, written as SVG with `svg` rasters and as `.tek` with `tek`.
    Scene {
        scene: Scene,
        svg: SvgRasters,
        tek: SceneEncodeOptions,
    },
    /// A terminal screen of `tek.view` (kept in `rgb`) and the stream that drew it, which is
    /// its `.tek` form; it has no vector form.
    Screen { stream: Vec<u8> },
}

impl Picture {
    /// A picture of `scene`, written as SVG with `svg` rasters and as `.tek` with `tek`.
    pub fn new(scene: Scene, svg: SvgRasters, tek: SceneEncodeOptions) -> Self {
        Self {
            content: Content::Scene { scene, svg, tek },
            rgb: OnceLock::new(),
        }
    }

    /// The screen `rgb` the emulator drew from `stream` (its `.tek` bytes are `stream`).
    pub fn screen(rgb: image::RgbImage, stream: Vec<u8>) -> Self {
        Self {
            content: Content::Screen { stream },
            rgb: OnceLock::from(rgb),
        }
    }

    /// The direct render (the CLI's `.png`), made once.
    fn rgb(&self, py: Python<'_>) -> &image::RgbImage {
        if let Some(img) = self.rgb.get() {
            return img;
        }
        let img = match &self.content {
            Content::Scene { scene, .. } => py.detach(|| scene.render_rgb()),
            // a screen's image is set when it is made
            Content::Screen { .. } => image::RgbImage::new(0, 0),
        };
        self.rgb.get_or_init(|| img)
    }

    /// The `.tek` stream.
    fn tek(&self, py: Python<'_>) -> PyResult<Vec<u8>> {
        match &self.content {
            Content::Scene { scene, tek, .. } => py
                .detach(|| {
                    let mut out = Vec::new();
                    tek4115::encode_scene(scene, tek, &mut out).map(|_| out)
                })
                .map_err(to_py),
            Content::Screen { stream } => Ok(stream.clone()),
        }
    }

    /// The `.svg` document.
    fn svg(&self, py: Python<'_>) -> PyResult<Vec<u8>> {
        match &self.content {
            Content::Scene { scene, svg, .. } => py
                .detach(|| {
                    let mut out = Vec::new();
                    scene::svg::write_svg(scene, *svg, &mut out).map(|()| out)
                })
                .map_err(to_py),
            Content::Screen { .. } => Err(invalid(
                "an emulated terminal screen is a raster with no vector form: save it as .png, \
                 or as .tek (the stream that drew it)",
            )),
        }
    }

    /// Width and height in pixels.
    fn size(&self, py: Python<'_>) -> (u32, u32) {
        match &self.content {
            Content::Scene { scene, .. } => (scene.width, scene.height),
            Content::Screen { .. } => {
                let img = self.rgb(py);
                (img.width(), img.height())
            }
        }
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
    fn width(&self, py: Python<'_>) -> u32 {
        self.size(py).0
    }

    /// Height in pixels.
    #[getter]
    fn height(&self, py: Python<'_>) -> u32 {
        self.size(py).1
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

    fn __repr__(&self, py: Python<'_>) -> String {
        let (w, h) = self.size(py);
        format!("Picture({w}×{h})")
    }
}
