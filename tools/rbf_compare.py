#!/usr/bin/env python3
"""`--method rbf` against scipy: the Franke node-set protocol and the whole-process speed.

Setup:   pip install numpy scipy
Run:     cargo build --release -p tunnelvis
         python3 tools/rbf_compare.py --bin target/release/tunnelvis [--runs 5] [--no-timing]

Accuracy (issue 30's protocol): Franke's six functions sampled on Franke's 100- and 33-node sets
(fixtures/interp/franke_nodes.csv), gridded onto the 33x33 grid of the unit square; the RMS
error over the nodes inside the convex hull (where scipy's Clough-Tocher has values), divided by
scipy.interpolate.griddata(method="cubic")'s. Printed: each method's 12 ratios, their geometric
mean and the worst; the last row is the committed test's Clough-Tocher RMS values.

Speed: 10^4 scattered points (the SplitMix64 points of interp::franke, F1) onto 500x500, as whole
processes: `tunnelvis grid --method rbf` and `--method akima1996` (reading and writing CSV), and
scipy griddata cubic (a Python process that reads the same CSV and grids it; numpy's reading is
included, writing is not). Runs alternate between the tools; best and median are printed."""

import argparse
import math
import os
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np
from scipy.interpolate import griddata

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from franke_compare import franke, read_grid, scattered_points, write_points  # noqa: E402

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))


def node_sets():
    sets = {100: [], 33: []}
    with open(os.path.join(ROOT, "fixtures", "interp", "franke_nodes.csv")) as f:
        next(f)
        for line in f:
            s, x, y = line.strip().split(",")
            sets[int(s)].append((float(x), float(y)))
    return {k: np.array(v) for k, v in sets.items()}


def run(cmd):
    subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)


def accuracy(binary, tmp):
    g = np.linspace(0.0, 1.0, 33)
    gx, gy = np.meshgrid(g, g)
    methods = ["rbf", "rbf --limit", "akima1978", "akima1996"]
    ratios = {m: [] for m in methods}
    ct_rms = []
    for n, pts in node_sets().items():
        for k in range(1, 7):
            z = franke(k, pts[:, 0], pts[:, 1])
            truth = franke(k, gx, gy)
            ct = griddata(pts, z, (gx, gy), method="cubic")
            inside = ~np.isnan(ct)
            rms = lambda v: math.sqrt(((v - truth)[inside] ** 2).mean())
            ct_rms.append(rms(ct))
            src = os.path.join(tmp, f"n{n}_f{k}.csv")
            write_points(src, pts, z)
            for m in methods:
                out = os.path.join(tmp, f"n{n}_f{k}_{m.replace(' ', '')}.csv")
                run([binary, "grid", src, "-o", out, "--nx", "33", "--ny", "33", "--xrange", "0:1",
                     "--yrange", "0:1", "--method"] + m.split())
                _, _, zz = read_grid(out)
                ratios[m].append(rms(zz) / ct_rms[-1])
    print("Franke F1-F6 on the 100-node set, then the 33-node set: RMS / RMS(scipy griddata cubic)\n")
    print("| method | " + " | ".join(f"{n}:F{k}" for n in (100, 33) for k in range(1, 7))
          + " | geometric mean | worst |")
    print("|---" * 15 + "|")
    for m in methods:
        r = ratios[m]
        geo = math.exp(sum(math.log(v) for v in r) / len(r))
        print(f"| {m} | " + " | ".join(f"{v:.2f}" for v in r) + f" | **{geo:.3f}** | {max(r):.3f} |")
    print("\nClough-Tocher RMS: " + ", ".join(f"{v:.6e}" for v in ct_rms))


def timing(binary, tmp, runs):
    big = scattered_points(10_000 - 4, 1)
    src = os.path.join(tmp, "big.csv")
    write_points(src, big, franke(1, big[:, 0], big[:, 1]))
    out = os.path.join(tmp, "big_grid.csv")
    script = ("import numpy as np; from scipy.interpolate import griddata;"
              f"d = np.loadtxt({src!r}, delimiter=',', skiprows=1);"
              "g = np.linspace(0, 1, 500); gx, gy = np.meshgrid(g, g);"
              "griddata(d[:, :2], d[:, 2], (gx, gy), method='cubic')")
    tools = {
        "tunnelvis grid --method rbf": [binary, "grid", src, "-o", out, "--nx", "500", "--ny", "500",
                                        "--method", "rbf"],
        "tunnelvis grid --method akima1996": [binary, "grid", src, "-o", out, "--nx", "500", "--ny",
                                              "500", "--method", "akima1996"],
        "python3 + scipy griddata cubic": [sys.executable, "-c", script],
    }
    times = {name: [] for name in tools}
    for _ in range(runs):
        for name, cmd in tools.items():
            t = time.perf_counter()
            run(cmd)
            times[name].append(time.perf_counter() - t)
    print(f"\nWhole process, 10^4 points -> 500x500 ({runs} alternating runs): best / median")
    for name, t in times.items():
        print(f"  {name}: {min(t) * 1e3:.0f} ms / {statistics.median(t) * 1e3:.0f} ms")


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--bin", default="tunnelvis", help="path of the tunnelvis binary")
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("--no-timing", action="store_true")
    a = ap.parse_args()
    tmp = tempfile.mkdtemp(prefix="rbf_compare_")
    accuracy(a.bin, tmp)
    if not a.no_timing:
        timing(a.bin, tmp, a.runs)


if __name__ == "__main__":
    sys.exit(main())
