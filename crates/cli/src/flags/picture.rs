//! The picture flags of issue 24 for `tunnelvis volume` and `tunnelvis animate`: which band of
//! densities is smoke (`--window`), at what resolution (`--upsample`), how bright it is drawn (`--exposure`), its colours
//! (`--palette`) and annotations (`--colorbar`, `--title`). Without any of them the report's
//! model and picture are unchanged, bit for bit.

use scene::palette::Palette;
use volume::picture::{PictureOptions, WindowChoice};
use volume::transfer::Window;

/// `--exposure auto`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum ExposureArg {
    /// Choose `--density-scale` so that the brightest display units come near full intensity.
    Auto,
}

/// `--normals smooth|facets`: how obstacles are shaded.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum NormalsArg {
    /// The gradient of the smoothed solid occupancy at each hit (`volume::normals`).
    Smooth,
    /// The report's facets of the visible-surface depth map (Ch. 4).
    Facets,
}

impl NormalsArg {
    /// The renderer's choice.
    pub fn normals(self) -> volume::normals::Normals {
        match self {
            Self::Smooth => volume::normals::Normals::Smooth,
            Self::Facets => volume::normals::Normals::Facets,
        }
    }
}

/// Transfer window and exposure (issue 24).
#[derive(clap::Args, Debug, Clone, Default)]
pub struct PictureArgs {
    /// Transfer window: each density D becomes D′ = clamp((D − LO)/(HI − LO), 0, 1) before
    /// Eq. 3.1 (N = ⌊s·D′/a⌋, s = --density-scale), so a background level LO disappears; `auto`
    /// takes LO and HI from the 1st and 99.9th percentiles of the non-zero, non-obstacle
    /// samples (reads the volume into memory). The summary prints the values chosen.
    #[arg(long, value_name = "LO:HI|auto", value_parser = parse_window, allow_hyphen_values = true)]
    pub window: Option<WindowChoice>,
    /// `auto`: choose --density-scale so that the 99th percentile of the particle intensities
    /// reaches 90 % of the brightest it can be (bisection, about 18 renders of the volume held
    /// in memory); the summary prints the scale chosen as `--density-scale S`.
    #[arg(long, value_enum, conflicts_with = "density_scale")]
    pub exposure: Option<ExposureArg>,
    /// Colour the final intensity: grey level L is drawn in the palette's colour at L/255
    /// (diverging, viridis, grey — the contour palettes), in PNG and in the .tek colour map.
    #[arg(long, value_name = "NAME", value_parser = parse_palette)]
    pub palette: Option<Palette>,
    /// Draw a colour bar right of the picture, with ticks of the grey levels it shows (PNG:
    /// the picture, bar and labels cut from the page; .tek and --screen: the same page).
    #[arg(long)]
    pub colorbar: bool,
    /// Resample the volume trilinearly K× per axis before rendering (K·(N − 1) + 1 nodes, every
    /// original node kept; obstacles follow the nearest node), streamed two planes at a time.
    #[arg(long, value_name = "K", default_value_t = 1, value_parser = parse_upsample)]
    pub upsample: usize,
    /// A title above the picture (printable ASCII).
    #[arg(long, value_name = "TEXT")]
    pub title: Option<String>,
    /// Draw the volume's bounding box over the picture in its view, edges behind the volume
    /// dashed, with ticks in world coordinates: a .vti's Origin and Spacing, a uniform VTK
    /// grid's coordinates, a resampled PLOT3D or curvilinear grid's lattice; raw input and
    /// uneven rectilinear grids are labelled in sample indices i, j, k.
    #[arg(long)]
    pub axes: bool,
    /// Obstacle normals: `smooth` (the gradient of the B-spline-smoothed solid occupancy at each
    /// hit, no staircase facets; the default in turned views and under --light) or `facets`
    /// (the report's facets of the depth map, the default of the axis-aligned report view).
    /// `smooth` in the axis-aligned view renders it by rays (`--method exact` at rotation 0).
    #[arg(long, value_enum)]
    pub normals: Option<NormalsArg>,
    /// Tint the smoke by a second scalar C of the same lattice: each channel follows Eq. 3.1–3.3
    /// with α scaled by that channel of the --palette colour (default diverging: red high, blue
    /// low) at the voxel's C; N still comes from the density. ARRAY is an array of the same VTK
    /// or .vti file (kitchen: p1 u1 v1 w1 ke ep h1 c1 c11), a PLOT3D Q variable (as --array),
    /// or for raw input a second raw file read with the same --dims/--type/--endian. Read into
    /// memory; resampled, packed and upsampled node on node with the density.
    #[arg(long, value_name = "ARRAY")]
    pub color_by: Option<String>,
    /// The values of --color-by that map onto the ends of the palette (default: min–max of C
    /// over the non-obstacle voxels; the summary prints the range used).
    #[arg(long, value_name = "LO:HI", value_parser = parse_color_range, allow_hyphen_values = true, requires = "color_by")]
    pub color_range: Option<(f64, f64)>,
}

impl PictureArgs {
    /// True when any picture flag is given (the report's model is then no longer the whole
    /// story).
    pub fn active(&self) -> bool {
        self.window.is_some()
            || self.exposure.is_some()
            || self.upsample > 1
            || self.palette.is_some()
            || self.colorbar
            || self.title.is_some()
            || self.axes
            || self.color_by.is_some()
    }

    /// The library's picture options of these flags.
    pub fn options(&self) -> PictureOptions {
        PictureOptions {
            window: self.window,
            auto_exposure: self.exposure.is_some(),
            upsample: self.upsample,
            palette: self.palette,
            colorbar: self.colorbar,
            title: self.title.clone(),
            // the lattice is known once the input is open (`cmd::volume::run`)
            axes: None,
            color_by: self.color_by.as_ref().map(|name| volume::tint::ColorBy {
                name: name.clone(),
                palette: self.palette.unwrap_or(volume::tint::DEFAULT_PALETTE),
                range: self.color_range,
            }),
        }
    }

    /// True when a flag changes how the picture is drawn (palette or annotations), not only
    /// its intensities.
    pub fn draws(&self) -> bool {
        self.palette.is_some()
            || self.colorbar
            || self.title.is_some()
            || self.axes
            || self.color_by.is_some()
    }

    /// True when the picture is annotated (drawn centred on the page with its annotations).
    pub fn annotates(&self) -> bool {
        self.colorbar || self.title.is_some() || self.axes
    }
}

fn parse_upsample(s: &str) -> Result<usize, String> {
    match s.parse::<usize>() {
        Ok(k) if (1..=16).contains(&k) => Ok(k),
        _ => Err(format!("{s:?}: expected an upsampling factor from 1 to 16")),
    }
}

fn parse_palette(s: &str) -> Result<Palette, String> {
    Palette::by_name(s).ok_or_else(|| format!("{s:?}: expected one of {}", Palette::names()))
}

fn parse_color_range(s: &str) -> Result<(f64, f64), String> {
    let (lo, hi) = s
        .split_once(':')
        .ok_or_else(|| format!("{s:?}: expected LO:HI (e.g. 0:0.2)"))?;
    let number = |t: &str| {
        t.trim()
            .parse::<f64>()
            .map_err(|_| format!("{s:?}: {t:?} is not a number; expected LO:HI"))
    };
    let (lo, hi) = (number(lo)?, number(hi)?);
    if !(lo.is_finite() && hi.is_finite() && hi > lo) {
        return Err(format!("{s:?}: expected finite LO < HI"));
    }
    Ok((lo, hi))
}

fn parse_window(s: &str) -> Result<WindowChoice, String> {
    if s == "auto" {
        return Ok(WindowChoice::Auto);
    }
    let (lo, hi) = s
        .split_once(':')
        .ok_or_else(|| format!("{s:?}: expected LO:HI (e.g. 0.2:0.7) or auto"))?;
    let number = |t: &str| {
        t.trim()
            .parse::<f64>()
            .map_err(|_| format!("{s:?}: {t:?} is not a number; expected LO:HI or auto"))
    };
    Window::new(number(lo)?, number(hi)?)
        .map(WindowChoice::Range)
        .map_err(|e| e.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn windows_parse_and_bad_ones_are_named() {
        assert_eq!(
            parse_window("0.2:0.7").unwrap(),
            WindowChoice::Range(Window::new(0.2, 0.7).unwrap())
        );
        assert_eq!(
            parse_window("-1:1e3").unwrap(),
            WindowChoice::Range(Window::new(-1.0, 1e3).unwrap())
        );
        assert_eq!(parse_window("auto").unwrap(), WindowChoice::Auto);
        assert!(parse_window("0.7:0.2").unwrap_err().contains("LO < HI"));
        assert!(parse_window("0.7").unwrap_err().contains("LO:HI"));
        assert!(parse_window("a:1").unwrap_err().contains("not a number"));
        assert_eq!(parse_palette("Viridis").unwrap().name, "viridis");
        assert_eq!(parse_color_range("-1:2.5").unwrap(), (-1.0, 2.5));
        assert!(parse_color_range("2:1").unwrap_err().contains("LO < HI"));
        assert!(parse_color_range("2").unwrap_err().contains("LO:HI"));
        assert!(
            parse_palette("jet")
                .unwrap_err()
                .contains("diverging, viridis, grey")
        );
    }
}
