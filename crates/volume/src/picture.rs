//! [`PictureOptions`]: the picture options of issue 24 — the transfer window and the exposure,
//! which turn a plane source and readings into the ones rendered ([`crate::transfer`],
//! [`crate::exposure`]), the upsampling factor, and the palette and annotations, which decide
//! how the rendered picture is drawn ([`crate::annotate`]). `Default` is the report's picture,
//! bit for bit.

use formats::Volume;
use scene::palette::Palette;

use crate::VolumeError;
use crate::annotate::{Annotations, ColorBar};
use crate::axes::AxesLattice;
use crate::exposure::auto_exposure;
use crate::job::Source;
use crate::model::ReportReadings;
use crate::render::Rendering;
use crate::tint::ColorBy;
use crate::transfer::{Window, Windowed, auto_window};

/// `--window LO:HI` or `--window auto`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum WindowChoice {
    /// The densities LO…HI map onto 0…1.
    Range(Window),
    /// LO and HI from percentiles of the non-empty samples ([`auto_window`]).
    Auto,
}

/// The picture options of one volume picture (issue 24); `Default` is the report's picture.
#[derive(Debug, Clone, PartialEq)]
pub struct PictureOptions {
    /// `--window LO:HI|auto`.
    pub window: Option<WindowChoice>,
    /// `--exposure auto`: choose the density scale by bisection ([`auto_exposure`]).
    pub auto_exposure: bool,
    /// `--upsample K` (1: the input's own lattice).
    pub upsample: usize,
    /// `--palette NAME`.
    pub palette: Option<Palette>,
    /// `--colorbar`.
    pub colorbar: bool,
    /// `--title TEXT`.
    pub title: Option<String>,
    /// `--axes`: the box of this lattice (the rendered one, with its world coordinates) over
    /// the picture ([`crate::axes`]); the caller fills it in once the source is open.
    pub axes: Option<AxesLattice>,
    /// `--color-by ARRAY`: tint the smoke by a second scalar ([`crate::tint`]); its values come
    /// with the render (`PictureJob::render_color_by`).
    pub color_by: Option<ColorBy>,
}

/// What the picture options make of a source: the source and readings to render, and the
/// flags that reproduce the values chosen automatically (`None` when nothing was chosen).
pub struct Transferred<'a> {
    /// The windowed source (in memory when something was chosen from the data).
    pub source: Source<'a>,
    /// The readings, with the chosen density scale.
    pub readings: ReportReadings,
    /// `--window LO:HI --density-scale S` when `auto` chose them.
    pub chosen: Option<String>,
}

impl Default for PictureOptions {
    fn default() -> Self {
        Self {
            window: None,
            auto_exposure: false,
            upsample: 1,
            palette: None,
            colorbar: false,
            title: None,
            axes: None,
            color_by: None,
        }
    }
}

/// Renders an in-memory volume with some readings (the renders of the exposure bisection).
pub type RenderInMemory<'a> =
    dyn FnMut(&Volume, ReportReadings) -> Result<Rendering, VolumeError> + 'a;

impl PictureOptions {
    /// The palette and annotations of the picture (a colour bar of the grey levels 0–255; with
    /// `--color-by` the tint's palette and a bar of the array over its range, 0–1 until the
    /// range is known), without the axes box (which needs the view: `PictureJob::annotations`).
    pub fn annotations(&self) -> Annotations {
        let bar = match &self.color_by {
            Some(c) => {
                let (lo, hi) = c.range.unwrap_or((0.0, 1.0));
                ColorBar {
                    label: c.name.clone(),
                    lo,
                    hi,
                }
            }
            None => ColorBar {
                label: "grey level".into(),
                lo: 0.0,
                hi: 255.0,
            },
        };
        Annotations {
            palette: match &self.color_by {
                Some(c) => Some(c.palette),
                None => self.palette,
            },
            title: self.title.clone(),
            colorbar: self.colorbar.then_some(bar),
            axes: None,
        }
    }

    /// True when the picture is drawn other than as the report's grey raster.
    pub fn draws(&self) -> bool {
        self.palette.is_some()
            || self.colorbar
            || self.title.is_some()
            || self.axes.is_some()
            || self.color_by.is_some()
    }

    /// True when the picture is annotated (a colour bar, a title or the axes box: drawn
    /// centred on the page with its annotations).
    pub fn annotates(&self) -> bool {
        self.colorbar || self.title.is_some() || self.axes.is_some()
    }

    /// True when a value is chosen from the data (`auto`): the volume is read into memory.
    pub fn chooses(&self) -> bool {
        self.window == Some(WindowChoice::Auto) || self.auto_exposure
    }

    /// Apply the window to `source` (with `readings`) and choose what `auto` asks for. A
    /// fixed window streams plane by plane; `auto` reads the volume into memory first
    /// (percentiles, and the renders `render` makes for the exposure bisection).
    pub fn transfer<'a>(
        &self,
        readings: ReportReadings,
        mut source: Source<'a>,
        render: &mut RenderInMemory<'_>,
    ) -> Result<Transferred<'a>, VolumeError> {
        let mut readings = readings;
        if !self.chooses() {
            let source: Source<'a> = match self.window {
                Some(WindowChoice::Range(w)) => Box::new(Windowed::new(source, w)),
                _ => source,
            };
            return Ok(Transferred {
                source,
                readings,
                chosen: None,
            });
        }
        let mut vol = Volume::read_from(source.as_mut())?;
        let mut chosen = Vec::new();
        let window = match self.window {
            Some(WindowChoice::Range(w)) => Some(w),
            Some(WindowChoice::Auto) => Some(auto_window(&vol)?),
            None => None,
        };
        if let Some(w) = window {
            vol = w.apply_volume(&vol)?;
            chosen.push(w.flag());
        }
        if self.auto_exposure {
            let max_density = vol
                .data()
                .iter()
                .filter(|d| d.is_finite())
                .fold(0.0f64, |m, &d| m.max(d as f64));
            let exposure = auto_exposure(max_density, readings.approx, &mut |s| {
                let mut r = readings;
                r.density_scale = s;
                render(&vol, r)
            })
            .map_err(|e| VolumeError::Exposure(Box::new(e)))?;
            readings.density_scale = exposure.density_scale;
            chosen.push(format!("--density-scale {}", exposure.density_scale));
        }
        Ok(Transferred {
            source: Box::new(vol),
            readings,
            chosen: Some(chosen.join(" ")),
        })
    }
}
