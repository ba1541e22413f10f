#!/usr/bin/env python3
"""Franke accuracy and speed: tunnelvis (Akima 1978, Akima + spline/Coons refine) against
scipy.interpolate.griddata (linear, cubic) on the SAME scattered points.

Setup:   pip install numpy scipy
Run:     cargo build --release -p tunnelvis
         python3 tools/franke_compare.py --bin target/release/tunnelvis [--n 100] [--seed 1]

The points come from the same SplitMix64 generator as `interp::franke::scattered_points`
(n uniform points in the unit square plus its four corners), so the Rust tests, the benches
and this script all see identical data. Errors are measured on a 65×65 grid of the unit square;
"refine" is Akima onto 17×17 followed by `tunnelvis refine --factor 4` onto the same 65×65 nodes.
The timing part grids 10⁴ points onto 500×500 with scipy (cubic and linear) and with
`tunnelvis grid` (process time, including CSV reading and writing)."""

import argparse
import csv
import math
import os
import subprocess
import sys
import tempfile
import time

import numpy as np
from scipy.interpolate import griddata

MASK = (1 << 64) - 1


def splitmix64(seed):
    state = seed & MASK
    while True:
        state = (state + 0x9E3779B97F4A7C15) & MASK
        z = state
        z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & MASK
        z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & MASK
        yield z ^ (z >> 31)


def scattered_points(n, seed):
    g = splitmix64(seed)
    pts = [(0.0, 0.0), (1.0, 0.0), (0.0, 1.0), (1.0, 1.0)]
    for _ in range(n):
        x = (next(g) >> 11) / float(1 << 53)
        y = (next(g) >> 11) / float(1 << 53)
        pts.append((x, y))
    return np.array(pts)


def franke(k, x, y):
    if k == 1:
        return (0.75 * np.exp(-((9 * x - 2) ** 2 + (9 * y - 2) ** 2) / 4)
                + 0.75 * np.exp(-(9 * x + 1) ** 2 / 49 - (9 * y + 1) / 10)
                + 0.5 * np.exp(-((9 * x - 7) ** 2 + (9 * y - 3) ** 2) / 4)
                - 0.2 * np.exp(-(9 * x - 4) ** 2 - (9 * y - 7) ** 2))
    if k == 2:
        return (np.tanh(9 * y - 9 * x) + 1) / 9
    if k == 3:
        return (1.25 + np.cos(5.4 * y)) / (6 * (1 + (3 * x - 1) ** 2))
    if k == 4:
        return np.exp(-81 / 16 * ((x - 0.5) ** 2 + (y - 0.5) ** 2)) / 3
    if k == 5:
        return np.exp(-81 / 4 * ((x - 0.5) ** 2 + (y - 0.5) ** 2)) / 3
    return np.sqrt(64 - 81 * ((x - 0.5) ** 2 + (y - 0.5) ** 2)) / 9 - 0.5


def write_points(path, pts, z):
    with open(path, "w") as f:
        f.write("x,y,z\n")
        for (x, y), v in zip(pts, z):
            f.write(f"{float(x)!r},{float(y)!r},{float(v)!r}\n")


def read_grid(path):
    """Grid CSV (x fastest) -> (xs, ys, Z[j, i])."""
    with open(path) as f:
        rows = list(csv.reader(f))[1:]
    xs = sorted({float(r[0]) for r in rows})
    ys = sorted({float(r[1]) for r in rows})
    z = np.full((len(ys), len(xs)), np.nan)
    xi = {v: i for i, v in enumerate(xs)}
    yi = {v: j for j, v in enumerate(ys)}
    for r in rows:
        z[yi[float(r[1])], xi[float(r[0])]] = float(r[2]) if r[2] not in ("", "NaN") else np.nan
    return np.array(xs), np.array(ys), z


def errs(z, truth):
    e = np.abs(z - truth)
    e = e[~np.isnan(e)]
    return e.max(), math.sqrt((e ** 2).mean())


def run(cmd):
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--bin", default="tunnelvis", help="path of the tunnelvis binary")
    ap.add_argument("--n", type=int, default=100, help="scattered points (plus 4 corners)")
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--no-timing", action="store_true")
    a = ap.parse_args()
    tmp = tempfile.mkdtemp(prefix="franke_")
    pts = scattered_points(a.n, a.seed)
    g = np.linspace(0.0, 1.0, 65)
    gx, gy = np.meshgrid(g, g)
    print(f"Franke functions, {a.n}+4 points (seed {a.seed}), errors on 65x65 nodes (max / RMS)\n")
    print("| f | tunnelvis Akima 1978 | Akima 1978 17² + refine ×4 | tunnelvis Akima 1996 | scipy linear | scipy cubic |")
    print("|---|---|---|---|---|---|")
    for k in range(1, 7):
        z = franke(k, pts[:, 0], pts[:, 1])
        src = os.path.join(tmp, f"f{k}.csv")
        write_points(src, pts, z)
        direct = os.path.join(tmp, f"f{k}_65.csv")
        coarse = os.path.join(tmp, f"f{k}_17.csv")
        fine = os.path.join(tmp, f"f{k}_fine.csv")
        revised = os.path.join(tmp, f"f{k}_1996.csv")
        run([a.bin, "grid", src, "-o", direct, "--nx", "65", "--ny", "65", "--xrange", "0:1", "--yrange", "0:1"])
        run([a.bin, "grid", src, "-o", revised, "--nx", "65", "--ny", "65", "--xrange", "0:1", "--yrange", "0:1",
             "--method", "akima1996"])
        run([a.bin, "grid", src, "-o", coarse, "--nx", "17", "--ny", "17", "--xrange", "0:1", "--yrange", "0:1"])
        run([a.bin, "refine", coarse, "-o", fine, "--factor", "4"])
        truth = franke(k, gx, gy)
        cells = []
        for path in (direct, fine, revised):
            xs, ys, zz = read_grid(path)
            assert len(xs) == 65 and len(ys) == 65
            cells.append(errs(zz, franke(k, *np.meshgrid(xs, ys))))
        for method in ("linear", "cubic"):
            cells.append(errs(griddata(pts, z, (gx, gy), method=method), truth))
        print(f"| F{k} | " + " | ".join(f"{m:.4f} / {r:.5f}" for m, r in cells) + " |")
    if a.no_timing:
        return
    print("\nTiming: 10^4 points -> 500x500 grid (best of 3)")
    big = scattered_points(10_000 - 4, 1)
    zb = franke(1, big[:, 0], big[:, 1])
    g5 = np.linspace(0.0, 1.0, 500)
    gx5, gy5 = np.meshgrid(g5, g5)
    for method in ("linear", "cubic"):
        best = min(timed(lambda: griddata(big, zb, (gx5, gy5), method=method)) for _ in range(3))
        print(f"  scipy griddata {method}: {best * 1e3:.1f} ms")
    src = os.path.join(tmp, "big.csv")
    write_points(src, big, zb)
    out = os.path.join(tmp, "big_grid.csv")
    best = min(timed(lambda: run([a.bin, "grid", src, "-o", out, "--nx", "500", "--ny", "500"])) for _ in range(3))
    print(f"  tunnelvis grid (whole process incl. CSV I/O): {best * 1e3:.1f} ms")


def timed(f):
    t = time.perf_counter()
    f()
    return time.perf_counter() - t


if __name__ == "__main__":
    sys.exit(main())
