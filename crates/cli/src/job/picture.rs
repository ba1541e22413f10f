//! [`PictureOptions`]: the picture options of issue 24 inside a [`VolumeJob`] — the transfer
//! window and the exposure, which turn a job's plane source and readings into the ones
//! rendered (`volume::transfer`, `volume::exposure`), and the palette and annotations, which
//! decide how the rendered picture is drawn (`volume::annotate`).

use anyhow::Context;
use formats::Volume;
use formats::open::BoxedSource;
use scene::palette::Palette;
use volume::annotate::{Annotations, ColorBar};
use volume::exposure::auto_exposure;
use volume::model::ReportReadings;
use volume::transfer::{Windowed, auto_window};

use super::volume::VolumeJob;
use crate::flags::picture::{ExposureArg, WindowArg};

/// The picture options of one volume job (issue 24); `Default` is the report's picture.
#[derive(Debug, Clone, PartialEq)]
pub struct PictureOptions {
    /// `--window LO:HI|auto`.
    pub window: Option<WindowArg>,
    /// `--exposure auto`.
    pub exposure: Option<ExposureArg>,
    /// `--upsample K` (1: the input's own lattice).
    pub upsample: usize,
    /// `--palette NAME`.
    pub palette: Option<Palette>,
    /// `--colorbar`.
    pub colorbar: bool,
    /// `--title TEXT`.
    pub title: Option<String>,
}

/// What the picture options make of a source: the source and readings to render, and the
/// flags that reproduce the values chosen automatically (`None` when nothing was chosen).
pub struct Transferred {
    /// The windowed source (in memory when something was chosen from the data).
    pub source: BoxedSource,
    /// The readings, with the chosen density scale.
    pub readings: ReportReadings,
    /// `--window LO:HI --density-scale S` when `auto` chose them.
    pub chosen: Option<String>,
}

impl Default for PictureOptions {
    fn default() -> Self {
        Self {
            window: None,
            exposure: None,
            upsample: 1,
            palette: None,
            colorbar: false,
            title: None,
        }
    }
}

impl PictureOptions {
    /// The palette and annotations of the picture (a colour bar of the grey levels 0–255).
    pub fn annotations(&self) -> Annotations {
        Annotations {
            palette: self.palette,
            title: self.title.clone(),
            colorbar: self.colorbar.then(|| ColorBar {
                label: "grey level".into(),
                lo: 0.0,
                hi: 255.0,
            }),
            axes: None,
        }
    }

    /// True when the picture is drawn other than as the report's grey raster.
    pub fn draws(&self) -> bool {
        self.palette.is_some() || self.colorbar || self.title.is_some()
    }

    /// True when a value is chosen from the data (`auto`): the volume is read into memory.
    pub fn chooses(&self) -> bool {
        self.window == Some(WindowArg::Auto) || self.exposure.is_some()
    }

    /// Apply the window to `source` and choose what `auto` asks for. A fixed window streams
    /// plane by plane; `auto` reads the volume into memory first (percentiles, and the renders
    /// of the exposure bisection).
    pub fn transfer(
        &self,
        job: &VolumeJob,
        mut source: BoxedSource,
    ) -> anyhow::Result<Transferred> {
        let mut readings = job.readings;
        if !self.chooses() {
            let source: BoxedSource = match self.window {
                Some(WindowArg::Range(w)) => Box::new(Windowed::new(source, w)),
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
            Some(WindowArg::Range(w)) => Some(w),
            Some(WindowArg::Auto) => Some(auto_window(&vol)?),
            None => None,
        };
        if let Some(w) = window {
            vol = w.apply_volume(&vol)?;
            chosen.push(w.flag());
        }
        if self.exposure.is_some() {
            let max_density = vol
                .data()
                .iter()
                .filter(|d| d.is_finite())
                .fold(0.0f64, |m, &d| m.max(d as f64));
            let exposure = auto_exposure(max_density, readings.approx, &mut |s| {
                let mut r = readings;
                r.density_scale = s;
                job.render_rendering(&vol, r)
                    .map_err(|e| volume::VolumeError::Picture(format!("{e:#}")))
            })
            .context("--exposure auto")?;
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
