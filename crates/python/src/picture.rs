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

use volume::display::{BitDepth, DisplayImage};
use volume::job::{PictureJob, PngPicture};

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
    /// A volume picture of `volume()`: its screen image drawn by its job (the CLI's `.png`
    /// and `.tek` of `tunnelvis volume`); it has no vector form.
    Volume {
        job: Box<PictureJob>,
        image: DisplayImage,
        tek: SceneEncodeOptions,
        summary: String,
    },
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

    /// A volume picture: `image` drawn by `job` (`.tek` encoded with `tek`); `summary` is
    /// the line `tunnelvis volume` prints after its render.
    pub fn volume(
        job: PictureJob,
        image: DisplayImage,
        tek: SceneEncodeOptions,
        summary: String,
    ) -> Self {
        Self {
            content: Content::Volume {
                job: Box::new(job),
                image,
                tek,
                summary,
            },
            rgb: OnceLock::new(),
        }
    }

    /// A volume picture's job, screen image and `.tek` options (`None` for other pictures).
    pub fn volume_parts(&self) -> Option<(&PictureJob, &DisplayImage, &SceneEncodeOptions)> {
        match &self.content {
            Content::Volume {
                job, image, tek, ..
            } => Some((job, image, tek)),
            _ => None,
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
            Content::Volume { job, image, .. } => py.detach(|| volume_rgb(job, image)),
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
            Content::Volume {
                job, image, tek, ..
            } => {
                if job.drawing.depth == BitDepth::Sixteen {
                    // the CLI refuses `--bits 16` with a `.tek` output
                    volume::job::check_drawing(job.drawing_request(16, true)).map_err(to_py)?;
                }
                let page = py.detach(|| job.page(image)).map_err(to_py)?;
                py.detach(|| {
                    let mut out = Vec::new();
                    tek4115::encode_scene(&page, tek, &mut out).map(|_| out)
                })
                .map_err(to_py)
            }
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
            Content::Volume { .. } => Err(invalid(
                "a volume picture is a raster with no vector form: save it as .png or .tek \
                 (as tunnelvis volume writes it)",
            )),
        }
    }

    /// Width and height in pixels.
    fn size(&self, py: Python<'_>) -> (u32, u32) {
        match &self.content {
            Content::Scene { scene, .. } => (scene.width, scene.height),
            Content::Screen { .. } | Content::Volume { .. } => {
                let img = self.rgb(py);
                (img.width(), img.height())
            }
        }
    }

    /// The `.png` file, encoded as the CLI encodes it (the `image` crate's PNG encoder, its
    /// defaults).
    fn png(&self, py: Python<'_>) -> PyResult<Vec<u8>> {
        if let Content::Volume { job, image, .. } = &self.content {
            return py
                .detach(|| match job.png_picture(image)? {
                    PngPicture::Rgb(rgb) => png_bytes(&rgb).map_err(volume::VolumeError::Png),
                    PngPicture::Grey(depth) => {
                        let mut out = Vec::new();
                        volume::display::encode_png(image, job.drawing.zoom, depth, &mut out)
                            .map(|()| out)
                    }
                })
                .map_err(to_py);
        }
        let img = self.rgb(py);
        py.detach(|| png_bytes(img)).map_err(to_py)
    }
}

/// The pixels of a volume picture: its RGB PNG's, or the grey viewport's 8-bit levels
/// (a 16-bit PNG's samples rounded to the terminal's 256 levels) in all three channels.
fn volume_rgb(job: &PictureJob, image: &DisplayImage) -> image::RgbImage {
    match job.png_picture(image) {
        Ok(PngPicture::Rgb(rgb)) => rgb,
        // the picture was checked when it was made, so that its viewport fits
        Ok(PngPicture::Grey(_)) | Err(_) => {
            let zoom = job.drawing.zoom;
            let levels = image.levels();
            let (w, h) = ((image.width * zoom) as u32, (image.height * zoom) as u32);
            image::RgbImage::from_fn(w, h, |x, y| {
                let l = levels[(y as usize / zoom) * image.width + x as usize / zoom];
                image::Rgb([l, l, l])
            })
        }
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

    /// The line `tunnelvis volume` prints after rendering this picture (its lattice, display
    /// units, obstacle units, render time and rate); `None` for other pictures.
    #[getter]
    fn summary(&self) -> Option<String> {
        match &self.content {
            Content::Volume { summary, .. } => Some(summary.clone()),
            _ => None,
        }
    }

    fn __repr__(&self, py: Python<'_>) -> String {
        let (w, h) = self.size(py);
        format!("Picture({w}×{h})")
    }
}
