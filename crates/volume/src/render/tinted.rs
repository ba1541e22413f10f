//! `--color-by` in the report's view along ±z in one pass (issue 24): every column carries the
//! three channels of [`crate::tint`] side by side — Eq. 3.2–3.3 with α_c = α·p_c(C) per voxel —
//! instead of three grey renders of channel volumes. The density and C are read once, N is
//! counted once per cube (Eq. 3.1, the job's window and scale: N = ⌊s·D/a⌋ as the grey
//! kernel counts it), and R_c(N) = (1 − (1 − α_c)^{2N})/(2 − α_c) is read from a table of the
//! palette's 256 levels × N < [`TABLE_PLANES`] (the grey table's closed form,
//! [`cube_reflectance`], per α_c), else computed. The obstacle's surface S and facets are
//! the density's, shaded once (Ch. 4) and lit in each channel by the light that channel
//! transmits to it (A12).
//!
//! The columns run as one serial loop front to back (no depth bricks): with the same R values
//! a column of at most 64 cubes is the grey kernel's bit for bit, a deeper one differs by the
//! rounding of the brick fold; tested within one grey level by `color_by_cli` against
//! `--alpha α·p_c`. Columns are split into blocks over the cores.

use formats::source::Volume;
use rayon::prelude::*;
use scene::palette::Palette;

use super::frame::{Axis, ViewAxis, display_shape};
use crate::error::VolumeError;
use crate::model::{ObstacleLight, PlaneCount, ReportReadings};
use crate::obstacle::{NO_SURFACE, ObstacleShader};
use crate::particles::cube_reflectance;
use crate::render::Rendering;

/// Natural columns per parallel block.
const BLOCK: usize = 2048;

/// Plane counts N < this are read from the per-level table (256 levels × 64 × 3 channels, 384
/// KiB), larger ones computed.
pub const TABLE_PLANES: usize = 64;

/// The code of an obstacle voxel.
const SOLID: u32 = u32::MAX;
/// Set in the code of a cube whose R is computed (N ≥ [`TABLE_PLANES`], fractional counts);
/// the low bits are its palette level.
const COMPUTED: u32 = 1 << 31;

/// True when [`render_tinted_z`] draws this view (±z; A3 is refused by `tint` anyway).
pub fn tints_in_one_pass(view: ViewAxis, readings: &ReportReadings) -> bool {
    view.axis == Axis::Z && !readings.return_attenuation
}

/// R_c(N) for every palette level q and N < [`TABLE_PLANES`], at `[q·TABLE_PLANES + N]`, and
/// α_c per level and channel.
fn level_tables(palette: &Palette, alpha: f64) -> (Vec<[f64; 3]>, Vec<[f64; 3]>) {
    let alphas: Vec<[f64; 3]> = (0..256)
        .map(|q| {
            let c = palette.at(q as f64 / 255.0);
            [c.r, c.g, c.b].map(|v| alpha * f64::from(v) / 255.0)
        })
        .collect();
    let table = alphas
        .iter()
        // R(0) = −expm1(−0)/(2 − α_c) = +0, as in the grey table
        .flat_map(|a| (0..TABLE_PLANES).map(move |n| a.map(|a| cube_reflectance(a, n as f64))))
        .collect();
    (table, alphas)
}

/// The state of one column: ΣIᵣ and Iₜ per channel, the obstacle hit.
#[derive(Clone, Copy)]
struct Column {
    reflected: [f64; 3],
    transmitted: [f64; 3],
    hit: u32,
}

/// The three channel pictures (red, green, blue) of `density` tinted by `values` (the palette
/// over `range`, as [`crate::tint::channel_volumes`]) looking along ±z.
pub fn render_tinted_z(
    density: &Volume,
    values: &[f32],
    readings: &ReportReadings,
    view: ViewAxis,
    palette: &Palette,
    range: (f64, f64),
) -> Result<[Rendering; 3], VolumeError> {
    readings.validate()?;
    let dims = density.dims();
    if view.axis != Axis::Z || values.len() != dims.len() {
        return Err(VolumeError::Request(
            "the one-pass tint draws views along ±z of two equal lattices".into(),
        ));
    }
    let (table, alphas) = level_tables(palette, readings.alpha);
    let (lo, hi) = range;
    let inv_span = 1.0 / (hi - lo);
    let per_density = readings.density_scale / readings.approx;
    let floor = readings.planes == PlaneCount::Floor;
    let plane = dims.plane_len();
    let data = density.data();
    let mut columns = vec![
        Column {
            reflected: [0.0; 3],
            transmitted: [1.0; 3],
            hit: NO_SURFACE,
        };
        plane
    ];
    let hit_light_of = |t: [f64; 3]| match readings.obstacle_light {
        ObstacleLight::Transmitted => t,
        ObstacleLight::Source => [1.0; 3],
    };
    let mut hit_light = vec![[0.0f64; 3]; plane];
    columns
        .par_chunks_mut(BLOCK)
        .zip(hit_light.par_chunks_mut(BLOCK))
        .enumerate()
        .for_each(|(b, (cols, lights))| {
            let first = b * BLOCK;
            // per plane: the cube codes of the block first (table slot, SOLID, or COMPUTED|q),
            // then the columns' update, whose only branches are the rare codes
            let mut codes = vec![0u32; cols.len()];
            for w in 0..dims.nz {
                let k = if view.reversed { dims.nz - 1 - w } else { w };
                let base = k * plane + first;
                let d = &data[base..base + cols.len()];
                let c = &values[base..base + cols.len()];
                for ((code, &density), &value) in codes.iter_mut().zip(d).zip(c) {
                    let q = crate::tint::level(value, lo, inv_span) as u32;
                    let x = f64::from(density) * per_density;
                    // N = ⌊s·D/a⌋ as `CubeOptics::plane_count` (0 for NaN and negatives)
                    let planes = x as u64;
                    *code = if density == f32::INFINITY {
                        SOLID
                    } else if floor && planes < TABLE_PLANES as u64 {
                        q * TABLE_PLANES as u32 + planes as u32
                    } else if !floor && (x.is_nan() || x <= 0.0) {
                        q * TABLE_PLANES as u32
                    } else {
                        COMPUTED | q
                    };
                }
                for (n, (col, &code)) in cols.iter_mut().zip(&codes).enumerate() {
                    let r: [f64; 3] = if code < COMPUTED {
                        table[code as usize]
                    } else if code == SOLID {
                        if col.hit == NO_SURFACE {
                            col.hit = w as u32;
                            lights[n] = hit_light_of(col.transmitted);
                            col.transmitted = [0.0; 3];
                        }
                        continue;
                    } else {
                        let x = f64::from(d[n]) * per_density;
                        let planes = if floor { (x as u64) as f64 } else { x };
                        alphas[(code & !COMPUTED) as usize].map(|a| cube_reflectance(a, planes))
                    };
                    // Iᵣ = R·Iₜ; ΣIᵣ += Iᵣ; Iₜ −= Iᵣ (the report's loop, per channel); an
                    // empty cube (R = +0) or a stopped column (Iₜ = +0) changes no bit
                    for ((sum, t), r) in col.reflected.iter_mut().zip(&mut col.transmitted).zip(r) {
                        let ir = r * *t;
                        *sum += ir;
                        *t -= ir;
                    }
                }
            }
        });
    // the display frame: u = i (mirrored looking along −z), v = j
    let (rows, cols, depth) = display_shape(dims, view);
    let mut surface = vec![NO_SURFACE; rows * cols];
    let mut particles = [
        vec![0.0; rows * cols],
        vec![0.0; rows * cols],
        vec![0.0; rows * cols],
    ];
    let mut light = vec![[0.0f64; 3]; rows * cols];
    for (n, col) in columns.iter().enumerate() {
        let (i, j) = (n % dims.nx, n / dims.nx);
        let u = if view.reversed { rows - 1 - i } else { i };
        let d = u * cols + j;
        surface[d] = col.hit;
        light[d] = hit_light[n];
        for (p, r) in particles.iter_mut().zip(col.reflected) {
            p[d] = readings.source * r;
        }
    }
    let mut shader = ObstacleShader::new(cols, readings);
    let mut gains = vec![0.0; cols];
    let mut intensity = particles.clone();
    for u in 0..rows {
        let row = u * cols..(u + 1) * cols;
        shader.push_row(&surface[row.clone()], &mut gains);
        for (v, &g) in gains.iter().enumerate() {
            let d = u * cols + v;
            if surface[d] != NO_SURFACE {
                for ch in 0..3 {
                    intensity[ch][d] = particles[ch][d] + readings.source * g * light[d][ch];
                }
            }
        }
    }
    let [ir, ig, ib] = intensity;
    let [pr, pg, pb] = particles;
    let rendering = |intensity, particles| Rendering {
        rows,
        cols,
        depth,
        intensity,
        particles,
        surface: surface.clone(),
        readings: *readings,
    };
    Ok([rendering(ir, pr), rendering(ig, pg), rendering(ib, pb)])
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::render::{RenderOptions, render_volume};

    /// A 20×12×30 smoke field with a solid block, integer densities up to 100 (N ≥ 64 too).
    fn smoke() -> Volume {
        let dims = formats::Dims::new(20, 12, 30).unwrap();
        let data = (0..dims.len())
            .map(|n| {
                let (i, j, k) = (n % 20, (n / 20) % 12, n / 240);
                if (5..9).contains(&i) && (4..8).contains(&j) && k >= 18 {
                    f32::INFINITY
                } else {
                    ((i * 7 + j * 3 + k * 5) % 11 * 10) as f32
                }
            })
            .collect();
        Volume::new(dims, data).unwrap()
    }

    #[test]
    fn a_constant_tint_is_the_grey_kernel_with_alpha_times_the_colour_bit_for_bit() {
        let vol = smoke();
        let palette = scene::palette::VIRIDIS;
        let values = vec![0.3f32; vol.dims().len()];
        let readings = ReportReadings::default();
        let p = palette.at(((0.3f64 * 255.0) + 0.5).floor() / 255.0);
        for reversed in [false, true] {
            let view = ViewAxis {
                axis: Axis::Z,
                reversed,
            };
            let tinted =
                render_tinted_z(&vol, &values, &readings, view, &palette, (0.0, 1.0)).unwrap();
            for (ch, v) in [p.r, p.g, p.b].into_iter().enumerate() {
                let grey = render_volume(
                    &vol,
                    &RenderOptions {
                        readings: ReportReadings {
                            alpha: readings.alpha * f64::from(v) / 255.0,
                            ..readings
                        },
                        view,
                        ..Default::default()
                    },
                )
                .unwrap();
                assert_eq!(tinted[ch].surface, grey.surface);
                assert_eq!(tinted[ch].intensity, grey.intensity, "channel {ch}");
            }
        }
    }
}
