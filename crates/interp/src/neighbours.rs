//! Nearest-neighbour queries over the data points, for Akima's derivative estimates (TOMS 526
//! routine IDCLDP). A uniform bucket grid with ring search: O(1) expected per query for
//! reasonably distributed data, exact results (ties broken by point index, so results do not
//! depend on anything but the point order, which the caller fixes by sorting).

/// A bucket grid over a point set.
pub(crate) struct NeighbourIndex<'a> {
    pts: &'a [(f64, f64)],
    x0: f64,
    y0: f64,
    cell: f64,
    nx: usize,
    ny: usize,
    start: Vec<u32>,
    items: Vec<u32>,
}

impl<'a> NeighbourIndex<'a> {
    /// Builds the index (about two points per bucket on average).
    pub(crate) fn new(pts: &'a [(f64, f64)]) -> Self {
        let n = pts.len().max(1);
        let (mut x0, mut x1, mut y0, mut y1) = (
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::INFINITY,
            f64::NEG_INFINITY,
        );
        for &(x, y) in pts {
            x0 = x0.min(x);
            x1 = x1.max(x);
            y0 = y0.min(y);
            y1 = y1.max(y);
        }
        let (w, h) = ((x1 - x0).max(0.0), (y1 - y0).max(0.0));
        let span = w.max(h).max(f64::MIN_POSITIVE);
        // Square buckets holding ~2 points each for area-filling data; never more buckets per
        // side than points, so thin strips of data do not create huge empty bucket arrays.
        let mut cell = ((w * h) * 2.0 / n as f64).sqrt();
        if cell.is_nan() || cell <= 0.0 || span / cell > n as f64 {
            cell = span / n as f64;
        }
        let nx = ((w / cell) as usize + 1).min(n + 1);
        let ny = ((h / cell) as usize + 1).min(n + 1);
        let mut count = vec![0u32; nx * ny + 1];
        let key = |x: f64, y: f64| -> usize {
            let i = (((x - x0) / cell) as usize).min(nx - 1);
            let j = (((y - y0) / cell) as usize).min(ny - 1);
            j * nx + i
        };
        for &(x, y) in pts {
            count[key(x, y) + 1] += 1;
        }
        for k in 1..count.len() {
            count[k] += count[k - 1];
        }
        let start = count.clone();
        let mut fill = count;
        let mut items = vec![0u32; pts.len()];
        for (idx, &(x, y)) in pts.iter().enumerate() {
            let k = key(x, y);
            items[fill[k] as usize] = idx as u32;
            fill[k] += 1;
        }
        Self {
            pts,
            x0,
            y0,
            cell,
            nx,
            ny,
            start,
            items,
        }
    }

    /// The `k` points nearest to point `p` (excluding `p`), nearest first, ties by index, and
    /// only points for which `accept` holds.
    pub(crate) fn nearest(&self, p: usize, k: usize, accept: impl Fn(usize) -> bool) -> Vec<usize> {
        let (px, py) = self.pts[p];
        self.nearest_to(px, py, k, |q| q != p && accept(q))
            .into_iter()
            .map(|(_, q)| q)
            .collect()
    }

    /// The `k` points nearest to the position `(px, py)` for which `accept` holds, nearest
    /// first, ties by index, each with its squared distance.
    pub(crate) fn nearest_to(
        &self,
        px: f64,
        py: f64,
        k: usize,
        accept: impl Fn(usize) -> bool,
    ) -> Vec<(f64, usize)> {
        if k == 0 {
            return Vec::new();
        }
        let ci = (((px - self.x0) / self.cell) as isize).clamp(0, self.nx as isize - 1);
        let cj = (((py - self.y0) / self.cell) as isize).clamp(0, self.ny as isize - 1);
        let mut best: Vec<(f64, usize)> = Vec::with_capacity(k + 1);
        let max_ring = self.nx.max(self.ny) as isize;
        for r in 0..=max_ring {
            for j in (cj - r)..=(cj + r) {
                if j < 0 || j >= self.ny as isize {
                    continue;
                }
                let on_edge_row = j == cj - r || j == cj + r;
                let mut i = ci - r;
                while i <= ci + r {
                    if i >= 0 && i < self.nx as isize {
                        let b = j as usize * self.nx + i as usize;
                        for &q in &self.items[self.start[b] as usize..self.start[b + 1] as usize] {
                            let q = q as usize;
                            if !accept(q) {
                                continue;
                            }
                            let (qx, qy) = self.pts[q];
                            let d = (qx - px) * (qx - px) + (qy - py) * (qy - py);
                            let key = (d, q);
                            if best.len() < k || key < best[best.len() - 1] {
                                let at = best.partition_point(|e| *e < key);
                                best.insert(at, key);
                                best.truncate(k);
                            }
                        }
                    }
                    // Interior rows of the ring only have their two end buckets.
                    i += if on_edge_row || r == 0 { 1 } else { 2 * r };
                }
            }
            if best.len() == k {
                // Every point not yet seen is at least r·cell away (outside the (2r+1)² block).
                let reach = r as f64 * self.cell;
                if best[k - 1].0 <= reach * reach {
                    break;
                }
            }
        }
        best
    }

    /// Every point whose squared distance from `(px, py)` is at most `r2`, in index order.
    pub(crate) fn within(&self, px: f64, py: f64, r2: f64) -> Vec<usize> {
        let r = r2.sqrt();
        let cell_of = |v: f64, o: f64, n: usize| -> usize {
            let t = ((v - o) / self.cell).floor();
            if t < 0.0 { 0 } else { (t as usize).min(n - 1) }
        };
        let (i0, i1) = (
            cell_of(px - r, self.x0, self.nx),
            cell_of(px + r, self.x0, self.nx),
        );
        let (j0, j1) = (
            cell_of(py - r, self.y0, self.ny),
            cell_of(py + r, self.y0, self.ny),
        );
        let mut out = Vec::new();
        for j in j0..=j1 {
            for i in i0..=i1 {
                let b = j * self.nx + i;
                for &q in &self.items[self.start[b] as usize..self.start[b + 1] as usize] {
                    let (qx, qy) = self.pts[q as usize];
                    let (dx, dy) = (qx - px, qy - py);
                    if dx * dx + dy * dy <= r2 {
                        out.push(q as usize);
                    }
                }
            }
        }
        out.sort_unstable();
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matches_brute_force() {
        let mut s = 12345u64;
        let mut rnd = || {
            s = s
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (s >> 11) as f64 / (1u64 << 53) as f64
        };
        let pts: Vec<(f64, f64)> = (0..500).map(|_| (rnd() * 3.0, rnd() * 0.5)).collect();
        let idx = NeighbourIndex::new(&pts);
        for p in (0..500).step_by(7) {
            let got = idx.nearest(p, 6, |q| q % 3 != 0);
            let mut all: Vec<(f64, usize)> = (0..500)
                .filter(|&q| q != p && q % 3 != 0)
                .map(|q| {
                    (
                        (pts[q].0 - pts[p].0).powi(2) + (pts[q].1 - pts[p].1).powi(2),
                        q,
                    )
                })
                .collect();
            all.sort_by(|a, b| a.partial_cmp(b).unwrap());
            assert_eq!(got, all[..6].iter().map(|e| e.1).collect::<Vec<_>>());
        }
        // Queries from any position: nearest_to and within against brute force.
        for (px, py, r) in [(1.5, 0.25, 0.1), (-0.3, 0.6, 0.5), (2.9, -0.1, 0.05)] {
            let d2 = |q: usize| (pts[q].0 - px).powi(2) + (pts[q].1 - py).powi(2);
            let brute: Vec<usize> = (0..500).filter(|&q| d2(q) <= r * r).collect();
            assert_eq!(idx.within(px, py, r * r), brute);
            let mut all: Vec<(f64, usize)> = (0..500).map(|q| (d2(q), q)).collect();
            all.sort_by(|a, b| a.partial_cmp(b).unwrap());
            assert_eq!(idx.nearest_to(px, py, 9, |_| true), all[..9].to_vec());
        }
    }
}
