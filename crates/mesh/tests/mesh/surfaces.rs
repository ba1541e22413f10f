//! The surfaces and views the tests share.

use interp::{Grid, linspace};
use mesh::View;

/// An orthographic view at azimuth `az`, elevation `el` (degrees), exaggeration `s`.
pub fn view(az: f64, el: f64, s: f64) -> View {
    View {
        azimuth_deg: az,
        elevation_deg: el,
        exaggeration: s,
        perspective_distance: None,
    }
}

/// The two-bump surface of the benchmarks on [−1, 1]², `nx × ny` nodes.
pub fn two_bumps_grid(nx: usize, ny: usize) -> Grid {
    Grid::from_fn(linspace(-1.0, 1.0, nx), linspace(-1.0, 1.0, ny), |x, y| {
        (-((x - 0.35).powi(2) + (y - 0.2).powi(2)) * 8.0).exp()
            - 0.7 * (-((x + 0.4).powi(2) + (y + 0.3).powi(2)) * 6.0).exp()
    })
    .unwrap()
}

/// [`two_bumps_grid`] with `n × n` nodes: a smooth surface.
pub fn two_bumps(n: usize) -> Grid {
    two_bumps_grid(n, n)
}

/// A rough surface on [0, 1]²: hash noise (0.4) over a smooth wave (0.3); `seed` varies the
/// noise. Seen from most views it folds over itself between almost every pair of cells.
pub fn rough(n: usize, seed: u64) -> Grid {
    rough_grid(linspace(0.0, 1.0, n), linspace(0.0, 1.0, n), seed)
}

/// [`rough`] over any lattice (e.g. long and thin, or graded).
pub fn rough_grid(x: Vec<f64>, y: Vec<f64>, seed: u64) -> Grid {
    Grid::from_fn(x, y, |x, y| {
        let h = ((x * 7.3 + y * 3.1 + seed as f64 * 0.37).sin() * 43758.5453).fract();
        0.4 * h + 0.3 * (5.0 * x).sin() * (4.0 * y).cos()
    })
    .unwrap()
}

/// `n` coordinates on [−1, 1] clustered towards −1 (cosine, like a leading edge).
pub fn graded(n: usize) -> Vec<f64> {
    (0..n)
        .map(|i| {
            let t = i as f64 / (n - 1) as f64;
            -1.0 + 2.0 * (1.0 - (t * std::f64::consts::FRAC_PI_2).cos())
        })
        .collect()
}
