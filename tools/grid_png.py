#!/usr/bin/env python3
"""Colour picture of a tunnelvis grid CSV (x,y,z; any row order), for a quick look without a
plotting package: plain Python, no dependencies.

    python3 tools/grid_png.py fine.csv -o picture.png [--size 450] [--levels 16]

Colours follow the report (§2.3): red for high values, blue for low, in --levels bands
(the planar colour contour); nodes without a value are grey. The picture is --size pixels on its
longer side, y up, each pixel taking the value of the nearest grid node."""

import argparse
import csv
import math
import struct
import zlib


def read_grid(path):
    with open(path, encoding="utf-8-sig") as f:
        rows = [r for r in csv.reader(f) if r and not r[0].startswith("#")]
    head = [h.strip().lower() for h in rows[0]]
    ix, iy, iz = head.index("x"), head.index("y"), head.index("z")
    pts = [(float(r[ix]), float(r[iy]), r[iz].strip()) for r in rows[1:]]
    xs = sorted({p[0] for p in pts})
    ys = sorted({p[1] for p in pts})
    xi = {v: i for i, v in enumerate(xs)}
    yi = {v: j for j, v in enumerate(ys)}
    z = [[math.nan] * len(xs) for _ in ys]
    for x, y, v in pts:
        z[yi[y]][xi[x]] = float(v) if v and v.lower() != "nan" else math.nan
    return xs, ys, z


def colour(t):
    """Blue (0) → cyan → green → yellow → red (1)."""
    stops = [(0, 0, 255), (0, 255, 255), (0, 200, 0), (255, 255, 0), (255, 0, 0)]
    t = min(max(t, 0.0), 1.0) * (len(stops) - 1)
    k = min(int(t), len(stops) - 2)
    f = t - k
    a, b = stops[k], stops[k + 1]
    return tuple(int(round(a[c] + (b[c] - a[c]) * f)) for c in range(3))


def write_png(path, width, height, rows):
    raw = b"".join(b"\x00" + bytes(r) for r in rows)

    def chunk(kind, data):
        c = struct.pack(">I", len(data)) + kind + data
        return c + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF)

    png = b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, 2, 0, 0, 0))
    png += chunk(b"IDAT", zlib.compress(raw, 9)) + chunk(b"IEND", b"")
    with open(path, "wb") as f:
        f.write(png)


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("grid")
    ap.add_argument("-o", "--output", required=True)
    ap.add_argument("--size", type=int, default=450)
    ap.add_argument("--levels", type=int, default=16)
    a = ap.parse_args()
    xs, ys, z = read_grid(a.grid)
    vals = [v for row in z for v in row if not math.isnan(v)]
    lo, hi = min(vals), max(vals)
    span = (xs[-1] - xs[0], ys[-1] - ys[0])
    scale = a.size / max(span)
    w, h = max(1, round(span[0] * scale)), max(1, round(span[1] * scale))
    rows = []
    for py in range(h):
        y = ys[-1] - (py + 0.5) / h * span[1]
        j = min(range(len(ys)), key=lambda k: abs(ys[k] - y)) if len(ys) < 64 else nearest(ys, y)
        row = []
        for px in range(w):
            x = xs[0] + (px + 0.5) / w * span[0]
            v = z[j][nearest(xs, x)]
            if math.isnan(v):
                row.extend((128, 128, 128))
            else:
                band = min(int((v - lo) / (hi - lo) * a.levels), a.levels - 1) if hi > lo else 0
                row.extend(colour(band / max(a.levels - 1, 1)))
        rows.append(row)
    write_png(a.output, w, h, rows)
    print(f"{a.output}: {w}x{h}, z from {lo:.4g} (blue) to {hi:.4g} (red), {a.levels} levels")


def nearest(c, t):
    lo, hi = 0, len(c) - 1
    while hi - lo > 1:
        mid = (lo + hi) // 2
        if c[mid] <= t:
            lo = mid
        else:
            hi = mid
    return lo if t - c[lo] <= c[hi] - t else hi


if __name__ == "__main__":
    main()
