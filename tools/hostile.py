#!/usr/bin/env python3
"""Hostile inputs against the tunnelvis binary (issue 23, every category; issue 8's set stays in
crates/cli/tests/volume_hardening.rs).

    python3 tools/hostile.py [path/to/tunnelvis] [-k SUBSTRING] [-v] [--min-handled N]

Each case runs in a fresh scratch folder, with standard input closed. The binary is capped at
20 s of wall time (then its process group, a session of its own, is killed with SIGKILL) and
4 GiB of address space (RLIMIT_AS, as `ulimit -v 4194304`); the whole case, the script's own
setup and checks included, is capped at 40 s by a SIGALRM timer. A case is *handled* when:

- it expects an error: the exit code is non-zero and not a crash (no signal, no 101 panic, no
  abort, no timeout); standard error holds exactly one `error:` line, which has no doubled text
  and names what the case says it must (the file, the flag, an offset or line);
- it expects success: exit 0 and the case's own check of the result passes;
- always: no `panicked` in the output, no temporary file (`.*.tunnelvis-*.tmp`) left in the
  folder, and every output that existed before the run (pre-filled with `PREVIOUS`) is intact
  unless the run succeeded.

Prints one line per failing case, the list of failing cases, then `N/M handled`. Exit status
0 when every case is handled, or, with `--min-handled N`, when at least N are (a floor while
cases are open: a regression fails, the open cases are listed).
"""

import os
import re
import resource
import shutil
import signal
import struct
import subprocess
import sys
import tempfile
import threading
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
FIX = os.path.join(ROOT, "fixtures")
TIME_LIMIT = 20  # the binary's wall time per case
CASE_LIMIT = TIME_LIMIT + 20  # the whole case: setup, the run, the checks, the clean-up
MEMORY_LIMIT = 4 * 1024 * 1024 * 1024
PREVIOUS = b"PREVIOUS"


# ---------------------------------------------------------------- file builders


def write(path, data):
    os.makedirs(os.path.dirname(path) or ".", exist_ok=True)
    with open(path, "wb") as f:
        f.write(data if isinstance(data, bytes) else data.encode())


def plot3d_grid(path, dims, points, iblank=None, blocks=False, endian="<"):
    """A plain-binary single-precision 3-D PLOT3D grid (one block): points = [(x, y, z)]."""
    ni, nj, nk = dims
    assert len(points) == ni * nj * nk
    head = struct.pack(endian + "i", 1) if blocks else b""
    head += struct.pack(endian + "3i", ni, nj, nk)
    body = b"".join(
        struct.pack(endian + "%df" % len(points), *[p[a] for p in points]) for a in range(3)
    )
    if iblank is not None:
        body += struct.pack(endian + "%di" % len(iblank), *iblank)
    write(path, head + body)


def plot3d_q(path, dims, values, endian="<"):
    """A plain-binary single-precision 3-D PLOT3D solution with ρ = values, u = v = w = 0, e₀ = 2.5."""
    ni, nj, nk = dims
    n = ni * nj * nk
    data = struct.pack(endian + "3i", ni, nj, nk) + struct.pack(endian + "4f", 0.5, 0, 1e6, 0)
    arrays = [values, [0.0] * n, [0.0] * n, [0.0] * n, [2.5] * n]
    data += b"".join(struct.pack(endian + "%df" % n, *a) for a in arrays)
    write(path, data)


def lattice_points(dims, f=lambda i, j, k: (float(i), float(j), float(k))):
    ni, nj, nk = dims
    return [f(i, j, k) for k in range(nk) for j in range(nj) for i in range(ni)]


def scrambled_points(dims, seed=7):
    state = seed
    out = []
    for _ in range(dims[0] * dims[1] * dims[2]):
        p = []
        for _ in range(3):
            state = (state * 6364136223846793005 + 1442695040888963407) % (1 << 64)
            p.append((state >> 33) / float(1 << 31))
        out.append(tuple(p))
    return out


def vti(path, spacing="1 1 1", extent="0 1 0 1 0 1", values=None, origin="0 0 0"):
    e = [int(v) for v in extent.split()]
    n = (e[1] - e[0] + 1) * (e[3] - e[2] + 1) * (e[5] - e[4] + 1)
    values = values if values is not None else [1.0] * n
    text = (
        '<?xml version="1.0"?>\n<VTKFile type="ImageData" version="0.1" byte_order="LittleEndian">\n'
        f'<ImageData WholeExtent="{extent}" Origin="{origin}" Spacing="{spacing}">\n'
        f'<Piece Extent="{extent}"><PointData Scalars="d">\n'
        '<DataArray type="Float32" Name="d" format="ascii">'
        + " ".join(repr(float(v)) for v in values)
        + "</DataArray>\n</PointData></Piece></ImageData></VTKFile>\n"
    )
    write(path, text)


def vtk_structured_grid(path, dims, points, values):
    n = dims[0] * dims[1] * dims[2]
    text = "# vtk DataFile Version 3.0\nhostile\nASCII\nDATASET STRUCTURED_GRID\n"
    text += "DIMENSIONS %d %d %d\nPOINTS %d float\n" % (dims[0], dims[1], dims[2], n)
    text += "\n".join("%r %r %r" % p for p in points)
    text += "\nPOINT_DATA %d\nSCALARS d float 1\nLOOKUP_TABLE default\n" % n
    text += "\n".join(repr(float(v)) for v in values) + "\n"
    write(path, text)


def raw_f32(path, n, value=1.0):
    write(path, struct.pack("<%df" % n, *([value] * n)))


def grid_csv(path, n, value=lambda i, j: float(i + j)):
    rows = ["x,y,z"] + [
        "%r,%r,%r" % (i / (n - 1), j / (n - 1), value(i, j)) for j in range(n) for i in range(n)
    ]
    write(path, "\n".join(rows) + "\n")


def tek_stream():
    with open(os.path.join(FIX, "protocol/gnuplot/lines.tek"), "rb") as f:
        return f.read()


def copy_fixture(rel, dst):
    shutil.copyfile(os.path.join(FIX, rel), dst)


def taps(dst):
    """The small tap fixture with its value column named z (the verbs' default)."""
    with open(os.path.join(FIX, "interp/taps_small.csv")) as f:
        lines = f.read().replace("x,y,cp,", "x,y,z,").splitlines()
    seen, keep = set(), []
    for l in lines:
        xy = tuple(l.split(",")[:2])
        if l.startswith("#") or xy not in seen:
            seen.add(xy)
            keep.append(l)
    write(dst, "\n".join(keep) + "\n")


def png_colours(path):
    """Number of distinct colours in a PNG (needs Pillow; None without it). Counted in C
    (`getcolors`): a Python loop over the pixels of a large picture would outlast the case."""
    try:
        from PIL import Image
    except ImportError:
        return None
    with Image.open(path) as im:
        colours = im.convert("RGB").getcolors(maxcolors=1 << 24)
    return len(colours) if colours is not None else 1 << 24


# ---------------------------------------------------------------- cases


class Case:
    def __init__(self, cat, name, args, expect="error", must=(), setup=None, prev=(), check=None,
                 kill=None, pty=False, any_of=None):
        self.cat, self.name, self.args, self.expect = cat, name, args, expect
        self.must = must  # substrings the error line must hold ({d} = the scratch folder)
        self.any_of = any_of  # at least one of these substrings (e.g. offset|line|node)
        self.setup = setup
        self.prev = prev  # outputs pre-filled with PREVIOUS, intact unless the run succeeds
        self.check = check  # check(d, stdout, stderr) -> None | "what is wrong" (exit 0 only)
        self.kill = kill  # (signal, delay s, expected exit code)
        self.pty = pty  # pass a pseudo-terminal as {pty}


CASES = []


def case(*a, **k):
    CASES.append(Case(*a, **k))


def png_exists(name):
    def check(d, out, err):
        p = os.path.join(d, name)
        if not os.path.isfile(p) or open(p, "rb").read(8) != b"\x89PNG\r\n\x1a\n":
            return "no PNG written at " + name
        return None

    return check


def png_varied(name, least=3):
    def check(d, out, err):
        bad = png_exists(name)(d, out, err)
        if bad:
            return bad
        c = png_colours(os.path.join(d, name))
        if c is not None and c < least:
            return "%s has %d colours: the picture is empty" % (name, c)
        return None

    return check


def stdout_has(*words):
    def check(d, out, err):
        for w in words:
            if w not in out:
                return "stdout lacks %r" % w
        return None

    return check


OFFSET = ("offset", "line", "node", "byte", "position")

# 1. allocations sized by geometry or flags -------------------------------------------------
def with_q(dims, points):
    def setup(d):
        plot3d_grid(f"{d}/g.xyz", dims, points() if callable(points) else points)
        plot3d_q(f"{d}/s.q", dims, [1.0] * (dims[0] * dims[1] * dims[2]))
    return setup


ONE_POINT = with_q((8, 8, 8), [(1.0, 1.0, 1.0)] * 512)
FLAT = with_q((20, 20, 3), lambda: lattice_points((20, 20, 3), lambda i, j, k: (i, j, 0.0)))
LINE = with_q((20, 20, 3), lambda: lattice_points((20, 20, 3), lambda i, j, k: (i + j + k, 0.0, 0.0)))
TANGLED = with_q((40, 40, 40), lambda: scrambled_points((40, 40, 40)))
TANGLED_WIDE = with_q((40, 40, 40), lambda: [
    (x * 1e-3 if n % 97 else x * 1e6, y, z) for n, (x, y, z) in enumerate(scrambled_points((40, 40, 40)))])
for label, setup in [("one point", ONE_POINT), ("flat plane", FLAT), ("on a line", LINE),
                     ("scrambled", TANGLED), ("scrambled, far outliers", TANGLED_WIDE)]:
    case(1, f"info: PLOT3D grid + q with nodes {label}", ["info", "g.xyz", "--q", "s.q"], "either", setup=setup, must=["g.xyz"])
    case(1, f"convert: PLOT3D grid with nodes {label} resampled", ["convert", "g.xyz", "--q", "s.q", "-o", "o.vti"],
         "either", setup=setup, must=["g.xyz"], prev=["o.vti"])
case(1, "volume: scrambled PLOT3D grid rendered", ["volume", "g.xyz", "--q", "s.q", "-o", "o.png"], "either",
     setup=TANGLED, must=["g.xyz"], prev=["o.png"])
case(1, "convert: scrambled grid with --resample 64^3", ["convert", "g.xyz", "--q", "s.q", "--resample", "64,64,64", "-o", "o.vti"],
     "either", setup=TANGLED, must=["g.xyz"], prev=["o.vti"])
case(1, "VTK STRUCTURED_GRID with every node at one point",
     ["convert", "s.vtk", "-o", "o.vti"], "either", must=["s.vtk"], prev=["o.vti"],
     setup=lambda d: vtk_structured_grid(f"{d}/s.vtk", (6, 6, 6), [(0.5, 0.5, 0.5)] * 216, [1.0] * 216))
case(1, "VTK STRUCTURED_GRID scrambled", ["info", "s.vtk"], "either", must=["s.vtk"],
     setup=lambda d: vtk_structured_grid(f"{d}/s.vtk", (30, 30, 30), scrambled_points((30, 30, 30)), [1.0] * 27000))
SMALL_GRID = lambda d: plot3d_grid(f"{d}/g.xyz", (4, 4, 4), lattice_points((4, 4, 4)))
SMALL_GRID_Q = with_q((4, 4, 4), lambda: lattice_points((4, 4, 4), lambda i, j, k: (i + 0.1 * j, j, k)))
case(1, "--resample with a huge lattice", ["convert", "g.xyz", "--q", "s.q", "--resample", "100000,100000,100000", "-o", "o.vti"],
     must=["--resample"], setup=SMALL_GRID_Q, prev=["o.vti"])
case(1, "--resample 2^32 on one axis", ["info", "g.xyz", "--q", "s.q", "--resample", "4294967296,1,1"], must=["--resample"], setup=SMALL_GRID_Q)
case(1, "--resample 0", ["info", "g.xyz", "--q", "s.q", "--resample", "0,4,4"], must=["--resample"], setup=SMALL_GRID_Q)
case(1, "--resample 3000^3 on volume", ["volume", "g.xyz", "--q", "s.q", "--resample", "3000,3000,3000", "-o", "o.png"],
     must=["--resample"], setup=SMALL_GRID_Q, prev=["o.png"])
for method in ["exact", "nearest"]:
    case(1, f"--ray-spacing 1e-9 ({method})",
         ["volume", "--synthetic", "sphere", "--size", "16", "--rotate", "30,20", "--method", method,
          "--ray-spacing", "1e-9", "-o", "o.png"], must=["--ray-spacing"], prev=["o.png"])
    case(1, f"--ray-spacing 0 ({method})",
         ["volume", "--synthetic", "sphere", "--size", "16", "--rotate", "30,20", "--method", method,
          "--ray-spacing", "0", "-o", "o.png"], must=["--ray-spacing"], prev=["o.png"])
case(1, "--oversample huge", ["volume", "--synthetic", "sphere", "--size", "16", "--rotate", "30,20",
                              "--method", "nearest", "--oversample", "100000", "-o", "o.png"],
     must=["--oversample"], prev=["o.png"])
case(1, "animate --frame-count 1e9 with --frames 0..1",
     ["animate", "--synthetic", "sphere", "--size", "8", "--frame-count", "1000000000", "--frames", "0..1", "-o", "o.gif"],
     "either", must=["--frame-count"], prev=["o.gif"])
case(1, "animate --frame-count 2^40", ["animate", "--synthetic", "sphere", "--size", "8", "--frame-count",
                                       "1099511627776", "-o", "o.gif"], must=["--frame-count"], prev=["o.gif"])
case(1, "term --buffer 1e12", ["term", "--pty", "--once", "--buffer", "1000000000000"], must=["--buffer"])
case(1, "term --buffer 0", ["term", "--pty", "--once", "--buffer", "0"], must=["--buffer"])
case(1, "tap file header with a million columns", ["contour", "t.csv", "-o", "o.png"], must=["t.csv"],
     prev=["o.png"], setup=lambda d: write(f"{d}/t.csv", "x,y,z," + ",".join("c%d" % i for i in range(1_000_000)) + "\n0,0,1\n"))
case(1, "tap file with one 100 MB line", ["mesh", "t.csv", "-o", "o.png"], must=["t.csv"], prev=["o.png"],
     setup=lambda d: write(f"{d}/t.csv", "x,y,z\n" + "1" * 100_000_000 + "\n"))
case(1, "contour --nx 1e9", ["contour", "t.csv", "--nx", "1000000000", "-o", "o.png"], must=["--nx"],
     prev=["o.png"], setup=lambda d: taps(f"{d}/t.csv"))
case(1, "contour --factor 1e6", ["contour", "t.csv", "--factor", "1000000", "-o", "o.png"], must=["--factor"],
     prev=["o.png"], setup=lambda d: taps(f"{d}/t.csv"))
case(1, "mesh --size 1e6x1e6", ["mesh", "g.csv", "--size", "1000000x1000000", "-o", "o.png"], must=["--size"],
     prev=["o.png"], setup=lambda d: grid_csv(f"{d}/g.csv", 5))
case(1, "PLOT3D header declaring 2^31 nodes", ["info", "g.xyz"], must=["g.xyz"],
     setup=lambda d: write(f"{d}/g.xyz", struct.pack("<3i", 2048, 2048, 512) + b"\0" * 64))
case(1, "PLOT3D header declaring 1e6 blocks", ["info", "g.xyz"], must=["g.xyz"],
     setup=lambda d: write(f"{d}/g.xyz", struct.pack("<i", 1_000_000) + struct.pack("<3i", 2, 2, 2) * 4))

# 2. outputs are all-or-nothing ----------------------------------------------------------------
LONG_VOLUME = ["volume", "--synthetic", "sphere", "--size", "200", "--rotate", "30,20", "--light", "1,1,1", "-o", "o.png"]
case(2, "SIGINT during volume", LONG_VOLUME, "killed", prev=["o.png"], kill=(signal.SIGINT, 1.0, 130))
case(2, "SIGTERM during volume", LONG_VOLUME, "killed", prev=["o.png"], kill=(signal.SIGTERM, 1.0, 143))
case(2, "SIGTERM during animate to numbered PNGs",
     ["animate", "--synthetic", "sphere", "--size", "96", "--frame-count", "400", "-o", "f%04d.png"],
     "killed", prev=["f0000.png", "f0001.png"], kill=(signal.SIGTERM, 2.0, 143))
case(2, "SIGINT during animate to GIF",
     ["animate", "--synthetic", "sphere", "--size", "96", "--frame-count", "400", "-o", "o.gif"],
     "killed", prev=["o.gif"], kill=(signal.SIGINT, 2.0, 130))
# (the first version gave no --q, so convert refused the grid at once with exit 1: no test)
BENT = with_q((30, 30, 30), lambda: lattice_points((30, 30, 30), lambda i, j, k: (i + 0.3 * j, j, k + 0.1 * i * j / 30)))
case(2, "SIGTERM during convert", ["convert", "g.xyz", "--q", "s.q", "--resample", "200,200,200", "-o", "o.raw"], "killed",
     prev=["o.raw", "o.nhdr"], kill=(signal.SIGTERM, 1.0, 143), setup=BENT)
case(2, "SIGINT during convert", ["convert", "g.xyz", "--q", "s.q", "--resample", "200,200,200", "-o", "o.vti"], "killed",
     prev=["o.vti"], kill=(signal.SIGINT, 1.0, 130), setup=BENT)
BIG_GRID = lambda d: grid_csv(f"{d}/g.csv", 400, lambda i, j: ((i * 7 + j * 3) % 50) / 50.0)
case(2, "SIGINT during mesh (400 x 400 grid, about 10 s)", ["mesh", "g.csv", "-o", "o.png"], "killed",
     prev=["o.png"], kill=(signal.SIGINT, 1.0, 130), setup=BIG_GRID)
case(2, "SIGTERM during refine (400 x 400 grid x 3)", ["refine", "g.csv", "--factor", "3", "-o", "o.csv"], "killed",
     prev=["o.csv"], kill=(signal.SIGTERM, 0.5, 143), setup=BIG_GRID)
case(2, "SIGTERM during send (paced at 300 baud, about 8 s)", ["send", "s.tek", "--port", "{pty}", "--baud", "300", "--pace"],
     "killed", pty=True, kill=(signal.SIGTERM, 1.0, 143), setup=lambda d: write(f"{d}/s.tek", tek_stream()))
case(2, "convert -o ./in.raw destroys the input", ["convert", "in.raw", "--dims", "4,4,4", "-o", "./in.raw"],
     must=["in.raw", "input"], setup=lambda d: raw_f32(f"{d}/in.raw", 64), prev=[])
case(2, "convert -o through a symlink to the input", ["convert", "in.raw", "--dims", "4,4,4", "-o", "link.raw"],
     must=["input"], setup=lambda d: (raw_f32(f"{d}/in.raw", 64), os.symlink("in.raw", f"{d}/link.raw")))
case(2, "convert -o a hard link of the input", ["convert", "in.raw", "--dims", "4,4,4", "-o", "hard.raw"],
     must=["input"], setup=lambda d: (raw_f32(f"{d}/in.raw", 64), os.link(f"{d}/in.raw", f"{d}/hard.raw")))
case(2, "convert whose .nhdr would overwrite the input", ["convert", "o.nhdr", "--dims", "4,4,4", "--type", "f32", "-o", "o.raw"],
     must=["o.nhdr", "input"], setup=lambda d: raw_f32(f"{d}/o.nhdr", 64))
case(2, "convert with the grid's --q as the output", ["convert", "g.xyz", "--q", "s.raw", "-o", "./s.raw"],
     must=["s.raw", "input"], setup=lambda d: (SMALL_GRID(d), plot3d_q(f"{d}/s.raw", (4, 4, 4), [1.0] * 64)))
case(2, "volume -o the raw input (named .tek)", ["volume", "in.tek", "--dims", "4,4,4", "-o", "./in.tek"],
     must=["in.tek", "input"], setup=lambda d: raw_f32(f"{d}/in.tek", 64))
case(2, "volume -o the obstacle mask", ["volume", "in.raw", "--dims", "4,4,4", "--obstacle", "m.png", "-o", "m.png"],
     must=["m.png", "input"], setup=lambda d: (raw_f32(f"{d}/in.raw", 64), write(f"{d}/m.png", b"\0" * 64)))
case(2, "view -o the input stream", ["view", "s.png", "-o", "./s.png"], must=["s.png", "input"],
     setup=lambda d: write(f"{d}/s.png", tek_stream()))
case(2, "mesh -o the input grid", ["mesh", "g.csv", "-o", "./g.csv"], must=["g.csv", "input"],
     setup=lambda d: grid_csv(f"{d}/g.csv", 5))
case(2, "contour -o the input (named .svg)", ["contour", "t.svg", "-o", "sub/../t.svg"], must=["t.svg", "input"],
     setup=lambda d: (taps(f"{d}/t.svg"), os.makedirs(f"{d}/sub")))
case(2, "grid -o the input", ["grid", "t.csv", "-o", "./t.csv"], must=["t.csv", "input"],
     setup=lambda d: taps(f"{d}/t.csv"))
case(2, "refine -o the input", ["refine", "g.csv", "-o", "./g.csv"], must=["g.csv", "input"],
     setup=lambda d: grid_csv(f"{d}/g.csv", 5))
case(2, "animate numbered PNGs over input frames", ["animate", "f0.png", "f1.png", "--dims", "4,4,4", "-o", "f%d.png"],
     must=["input"], setup=lambda d: (raw_f32(f"{d}/f0.png", 64), raw_f32(f"{d}/f1.png", 64)))
case(2, "animate GIF over an input frame", ["animate", "f0.raw", "f1.gif", "--dims", "4,4,4", "-o", "./f1.gif"],
     must=["f1.gif", "input"], setup=lambda d: (raw_f32(f"{d}/f0.raw", 64), raw_f32(f"{d}/f1.gif", 64)))
case(2, "transcript? view --pages over the input", ["view", "p/page-0001.png", "--pages", "p", "-o", "o.png"],
     must=["input"], setup=lambda d: write(f"{d}/p/page-0001.png", tek_stream()))
case(2, "convert .raw whose .nhdr is a directory", ["convert", "h.vti", "-o", "o.raw"], must=["o.nhdr"],
     prev=["o.raw"], setup=lambda d: (copy_fixture("data/hydrogen.vti", f"{d}/h.vti"), os.makedirs(f"{d}/o.nhdr")))
case(2, "numbered frames with one frame path a directory", ["animate", "--synthetic", "sphere", "--size", "8",
                                                            "--frame-count", "4", "-o", "f%04d.png"],
     must=["f0002.png"], prev=["f0000.png", "f0001.png"], setup=lambda d: os.makedirs(f"{d}/f0002.png"))
case(2, "frames of different sizes: no frame replaced",
     ["animate", "a.raw", "b.raw", "c.raw", "--dims", "4,4,4", "-o", "f%04d.png"], "error",
     prev=["f0000.png", "f0001.png", "f0002.png"],
     setup=lambda d: (raw_f32(f"{d}/a.raw", 64), raw_f32(f"{d}/b.raw", 64), vti(f"{d}/c.raw", extent="0 4 0 4 0 4")))
case(2, "frames of different sizes (.vti frames): no frame replaced",
     ["animate", "a.vti", "b.vti", "c.vti", "-o", "f%04d.png"], "error", must=["frame 2"],
     prev=["f0000.png", "f0001.png", "f0002.png"],
     setup=lambda d: (vti(f"{d}/a.vti", extent="0 3 0 3 0 3"), vti(f"{d}/b.vti", extent="0 3 0 3 0 3"),
                      vti(f"{d}/c.vti", extent="0 5 0 5 0 3")))
case(2, "view --pages where a page path is a directory", ["view", "s.tek", "--pages", "p", "-o", "o.png"],
     must=["page-0001.png"], prev=["o.png"],
     setup=lambda d: (write(f"{d}/s.tek", tek_stream()), os.makedirs(f"{d}/p/page-0001.png")))
case(2, "-o into a folder that does not exist", ["volume", "--synthetic", "sphere", "--size", "8", "-o", "no/such/o.png"],
     must=["no/such"])
case(2, "-o a directory", ["convert", "h.vti", "-o", "d.vti"], must=["d.vti"],
     setup=lambda d: (copy_fixture("data/hydrogen.vti", f"{d}/h.vti"), os.makedirs(f"{d}/d.vti")))
case(2, "-o in a read-only folder", ["convert", "h.vti", "-o", "ro/o.vti"], "error-or-root", must=["ro/o.vti"],
     setup=lambda d: (copy_fixture("data/hydrogen.vti", f"{d}/h.vti"), os.makedirs(f"{d}/ro"), os.chmod(f"{d}/ro", 0o500)))

# 3. patterns and formats -------------------------------------------------------------------
case(3, "output pattern %099999d", ["animate", "--synthetic", "sphere", "--size", "8", "--frame-count", "2",
                                    "-o", "f%099999d.png"], must=["%099999d"])
case(3, "output pattern %0100d", ["animate", "--synthetic", "sphere", "--size", "8", "--frame-count", "2",
                                  "-o", "f%0100d.png"], must=["%0100d"])
case(3, "output pattern %099999999999999999999d", ["animate", "--synthetic", "sphere", "--size", "8", "--frame-count", "2",
                                                   "-o", "f%099999999999999999999d.png"], must=["%0"])
case(3, "input pattern %099999d", ["animate", "f%099999d.raw", "--dims", "4,4,4", "-o", "o.gif"], must=["%099999d"],
     setup=lambda d: raw_f32(f"{d}/f0.raw", 64))
case(3, "input pattern with two fields", ["animate", "f%d_%d.raw", "--dims", "4,4,4", "-o", "o.gif"], must=["f%d_%d.raw"],
     setup=lambda d: raw_f32(f"{d}/f0_0.raw", 64))
STARS = "a*" * 40 + "b"
case(3, "glob with 40 stars against long names", ["animate", STARS, "--dims", "4,4,4", "-o", "o.gif"], must=["no file matches"],
     setup=lambda d: [write(f"{d}/" + "a" * (60 + i), b"x") for i in range(20)])
case(3, "glob with ? and sets against long names", ["animate", "*?*?*?*?*?*?*?*?*?*?*?*?*?*[!a]", "--dims", "4,4,4", "-o", "o.gif"],
     must=["no file matches"], setup=lambda d: [write(f"{d}/" + "a" * (100 + i), b"x") for i in range(20)])
case(3, "glob matching frames", ["animate", "f*.raw", "--dims", "4,4,4", "-o", "o.gif"], "ok", check=lambda d, o, e: None
     if os.path.isfile(f"{d}/o.gif") else "no GIF", setup=lambda d: [raw_f32(f"{d}/f{i}.raw", 64) for i in range(3)])
case(3, "unclosed set in a glob", ["animate", "f[0-.raw", "--dims", "4,4,4", "-o", "o.gif"], must=["f[0-.raw"],
     setup=lambda d: raw_f32(f"{d}/f0.raw", 64))

# 4. exit 0 with a wrong result -------------------------------------------------------------
case(4, "--range whose width overflows", ["contour", "g.csv", "--range=-1e308:1e308", "-o", "o.png"], "either",
     must=["--range"], setup=lambda d: grid_csv(f"{d}/g.csv", 5), check=png_varied("o.png"))
case(4, "--range with inf", ["contour", "g.csv", "--range=0:inf", "-o", "o.png"], must=["--range"],
     setup=lambda d: grid_csv(f"{d}/g.csv", 5))
case(4, "--levels-at with NaN", ["contour", "g.csv", "--levels-at", "0,nan,2", "-o", "o.png"], must=["--levels-at"],
     setup=lambda d: grid_csv(f"{d}/g.csv", 5))
HUGE = lambda d: grid_csv(f"{d}/g.csv", 6, lambda i, j: 1e308 if (i + j) % 2 else -1e308)
case(4, "contour of a grid with values ±1e308", ["contour", "g.csv", "-o", "o.png"], "either", must=["g.csv"],
     setup=HUGE, check=png_varied("o.png"))
case(4, "mesh of a grid with values ±1e308", ["mesh", "g.csv", "-o", "o.png"], "either", must=["g.csv"],
     setup=HUGE, check=png_varied("o.png", 2))
case(4, "mesh of a grid with x near 1e308", ["mesh", "g.csv", "-o", "o.png"], "either", must=["g.csv"],
     setup=lambda d: write(f"{d}/g.csv", "x,y,z\n-1e308,0,1\n1e308,0,2\n-1e308,1,3\n1e308,1,4\n"), check=png_varied("o.png", 2))
case(4, "contour of a grid with x near 1e308", ["contour", "g.csv", "-o", "o.png"], "either", must=["g.csv"],
     setup=lambda d: write(f"{d}/g.csv", "x,y,z\n-1e308,0,1\n1e308,0,2\n-1e308,1,3\n1e308,1,4\n"), check=png_varied("o.png"))
case(4, "mesh --exaggerate 1e308", ["mesh", "g.csv", "--exaggerate", "1e308", "-o", "o.png"], "either",
     must=["--exaggerate"], setup=lambda d: grid_csv(f"{d}/g.csv", 5), check=png_varied("o.png", 2))
case(4, "mesh --perspective 1e-300", ["mesh", "g.csv", "--perspective", "1e-300", "-o", "o.png"], "either",
     must=["--perspective"], setup=lambda d: grid_csv(f"{d}/g.csv", 5), check=png_varied("o.png", 2))
case(4, "taps with x = 1e308 gridded", ["contour", "t.csv", "-o", "o.png"], "either", must=["t.csv"],
     setup=lambda d: write(f"{d}/t.csv", "x,y,z\n0,0,1\n1e308,0,2\n0,1,3\n1e308,1,4\n0.5,0.5,2\n"), check=png_varied("o.png"))
for sp in ["1 inf 1", "0 0 0", "1 -1 1", "nan 1 1", "1e-320 1 1"]:
    case(4, f".vti with Spacing=\"{sp}\" (info)", ["info", "s.vti"], must=["s.vti", "Spacing"],
         setup=lambda d, sp=sp: vti(f"{d}/s.vti", spacing=sp))
case(4, ".vti with Spacing=\"1 inf 1\" (volume --spacing file)", ["volume", "s.vti", "--spacing", "file", "-o", "o.png"],
     must=["s.vti", "Spacing"], prev=["o.png"], setup=lambda d: vti(f"{d}/s.vti", spacing="1 inf 1"))
case(4, ".vti with Origin inf", ["info", "s.vti"], must=["s.vti", "Origin"], setup=lambda d: vti(f"{d}/s.vti", origin="inf 0 0"))
COMB_G = os.path.join(FIX, "data/combustor/combxyz.bin")
COMB_Q = os.path.join(FIX, "data/combustor/combq.bin")


def truncated(src, dst, frac):
    data = open(src, "rb").read()
    write(dst, data[: int(len(data) * frac)])


case(4, "truncated PLOT3D grid (half)", ["info", "g.xyz"], must=["g.xyz"], any_of=OFFSET,
     setup=lambda d: truncated(COMB_G, f"{d}/g.xyz", 0.5))
case(4, "truncated PLOT3D grid (one byte short)", ["info", "g.xyz"], must=["g.xyz"],
     setup=lambda d: truncated(COMB_G, f"{d}/g.xyz", 1 - 1 / 564312))
case(4, "truncated PLOT3D grid rendered", ["volume", "g.xyz", "-o", "o.png"], must=["g.xyz"], prev=["o.png"],
     setup=lambda d: truncated(COMB_G, f"{d}/g.xyz", 0.9))
case(4, "PLOT3D .q passed as a grid (info)", ["info", "s.xyz"], must=["s.xyz", "solution"],
     setup=lambda d: shutil.copyfile(COMB_Q, f"{d}/s.xyz"))
case(4, "PLOT3D .q passed as a grid (convert)", ["convert", "s.q", "-o", "o.vti"], must=["s.q"], prev=["o.vti"],
     setup=lambda d: shutil.copyfile(COMB_Q, f"{d}/s.q"))
case(4, "PLOT3D grid passed as --q", ["convert", "g.xyz", "--q", "g2.q", "-o", "o.vti"], must=["g2.q"], prev=["o.vti"],
     setup=lambda d: (shutil.copyfile(COMB_G, f"{d}/g.xyz"), shutil.copyfile(COMB_G, f"{d}/g2.q")))
case(4, "PLOT3D grid with garbage appended mid-array", ["info", "g.xyz"], "either", must=["g.xyz"],
     setup=lambda d: write(f"{d}/g.xyz", open(COMB_G, "rb").read()[:300000] + b"\x7f" * 13 + open(COMB_G, "rb").read()[300000:]))
case(4, "PLOT3D grid + solution of other dims", ["convert", "g.xyz", "--q", "s.q", "-o", "o.vti"], must=["s.q"],
     prev=["o.vti"], setup=lambda d: (SMALL_GRID(d), plot3d_q(f"{d}/s.q", (5, 4, 4), [1.0] * 80)))
case(4, "PLOT3D grid with NaN coordinates", ["convert", "g.xyz", "-o", "o.vti"], must=["g.xyz"], prev=["o.vti"],
     setup=lambda d: plot3d_grid(f"{d}/g.xyz", (4, 4, 4), [(float("nan"), 0.0, 0.0)] + lattice_points((4, 4, 4))[1:]))
# Bytes that fit no 4100-series command: a PNG signature and chunk header (0x89 is neither
# text nor a command byte). The first version injected ESC M FF FF FF ESC ESC ESC ZZZ, which the
# decoder accepts as commands: `send --strict` sent it, and the cases tested nothing.
NOT_A_COMMAND = b"\x89PNG\r\n\x1a\n\0\0\0\rIHDR"
STREAM_CUT = 200  # inside the gnuplot stream's SET LINE STYLE: the warning names offset 200
case(4, "send bytes that do not decode: warns with the offset", ["send", "s.tek", "--port", "{pty}"], "ok", pty=True,
     setup=lambda d: write(f"{d}/s.tek", tek_stream()[:STREAM_CUT] + NOT_A_COMMAND + tek_stream()[STREAM_CUT:]),
     check=lambda d, o, e: None if re.search(r"(?i)warn.*offset %d\b|offset %d\b.*warn" % (STREAM_CUT, STREAM_CUT), e) else "no warning naming offset %d" % STREAM_CUT)
case(4, "send --strict refuses bytes that do not decode", ["send", "s.tek", "--strict", "--port", "{pty}"], pty=True,
     must=["s.tek", "offset 0"], setup=lambda d: write(f"{d}/s.tek", NOT_A_COMMAND + tek_stream()))
case(4, "send of a PNG: warns", ["send", "p.tek", "--port", "{pty}"], "ok", pty=True,
     setup=lambda d: copy_fixture("emulator/markers.png", f"{d}/p.tek"),
     check=lambda d, o, e: None if "offset" in e else "no warning naming an offset")
case(4, "raw with --density-scale 1e308 overflows", ["volume", "in.raw", "--dims", "4,4,4", "--density-scale", "1e308", "-o", "o.png"],
     "either", must=["--density-scale"], setup=lambda d: raw_f32(f"{d}/in.raw", 64, 1e30), check=png_exists("o.png"))

# 5. blocking and unbounded reads ------------------------------------------------------------
FIFO = lambda d: os.mkfifo(f"{d}/p.xyz")
for verb, args in [("info", ["info", "p.xyz"]), ("view", ["view", "p.xyz", "-o", "o.png"]),
                   ("send", ["send", "p.xyz", "--port", "{pty}"]), ("transcript", ["transcript", "p.xyz"]),
                   ("volume", ["volume", "p.xyz", "--dims", "4,4,4", "-o", "o.png"]),
                   ("contour", ["contour", "p.xyz", "-o", "o.png"]), ("convert", ["convert", "p.xyz", "-o", "o.vti"])]:
    case(5, f"{verb} of a FIFO", args, must=["p.xyz"], setup=FIFO, pty=verb == "send")
for verb, args in [("info", ["info", "/dev/zero"]), ("view", ["view", "/dev/zero", "-o", "o.png"]),
                   ("send", ["send", "/dev/zero", "--port", "{pty}"]), ("transcript", ["transcript", "/dev/zero"]),
                   ("volume", ["volume", "/dev/zero", "--dims", "4,4,4", "-o", "o.png"]),
                   ("mesh", ["mesh", "/dev/zero", "-o", "o.png"]), ("convert", ["convert", "/dev/urandom", "--dims", "4,4,4", "-o", "o.vti"]),
                   ("animate", ["animate", "/dev/zero", "/dev/zero", "--dims", "4,4,4", "-o", "o.gif"])]:
    case(5, f"{verb} of a device", args, must=["/dev/"], pty=verb == "send")
case(5, "info of a directory", ["info", "."], must=["."])
case(5, "view - reads standard input (empty)", ["view", "-", "-o", "o.png"], "ok", check=png_exists("o.png"))
case(5, "volume --obstacle /dev/zero", ["volume", "in.raw", "--dims", "4,4,4", "--obstacle", "/dev/zero", "-o", "o.png"],
     must=["/dev/zero"], setup=lambda d: raw_f32(f"{d}/in.raw", 64))

# 6. messages ------------------------------------------------------------------------------
case(6, "an empty directory of frames: said once", ["animate", "empty", "--dims", "4,4,4", "-o", "o.gif"],
     must=["empty", "no frame files"], setup=lambda d: os.makedirs(f"{d}/empty"))
case(6, "a missing file: said once, with the path", ["info", "nosuch.vtk"], must=["nosuch.vtk"])
case(6, "a missing raw file", ["volume", "nosuch.raw", "--dims", "4,4,4", "-o", "o.png"], must=["nosuch.raw"])
case(6, "a missing .tek for view", ["view", "nosuch.tek", "-o", "o.png"], must=["nosuch.tek"])
case(6, "a missing .tek for send", ["send", "nosuch.tek", "--port", "{pty}"], must=["nosuch.tek"], pty=True)
case(6, "a missing port", ["send", "s.tek", "--port", "/dev/nosuch-port"], must=["/dev/nosuch-port"],
     setup=lambda d: write(f"{d}/s.tek", tek_stream()))
case(6, "a missing obstacle mask", ["volume", "in.raw", "--dims", "4,4,4", "--obstacle", "m.raw", "-o", "o.png"],
     must=["m.raw"], setup=lambda d: raw_f32(f"{d}/in.raw", 64))
case(6, "a missing --q", ["info", "g.xyz", "--q", "nosuch.q"], must=["nosuch.q"], setup=SMALL_GRID)
case(6, "a directory as the .tek input", ["view", "d", "-o", "o.png"], must=["d"], setup=lambda d: os.makedirs(f"{d}/d"))
for flag, args in [("--zoom", ["volume", "--synthetic", "sphere", "--zoom", "-1", "-o", "o.png"]),
                   ("--levels", ["contour", "g.csv", "--levels", "-3", "-o", "o.png"]),
                   ("--nx", ["contour", "t.csv", "--nx", "-5", "-o", "o.png"]),
                   ("--frame-count", ["animate", "--synthetic", "sphere", "--frame-count", "-2", "-o", "o.gif"]),
                   ("--buffer", ["term", "--pty", "--buffer", "-1"]),
                   ("--size", ["volume", "--synthetic", "sphere", "--size", "-8", "-o", "o.png"]),
                   ("--pack", ["volume", "--synthetic", "sphere", "--pack", "-2", "-o", "o.png"]),
                   ("--ray-spacing", ["volume", "--synthetic", "sphere", "--ray-spacing", "-1", "-o", "o.png"]),
                   ("--baud", ["send", "s.tek", "--port", "/dev/null", "--baud", "-9600"]),
                   ("--resume-from", ["send", "s.tek", "--port", "/dev/null", "--resume-from", "-4"])]:
    case(6, f"negative {flag}", args, must=[flag],
         setup=lambda d: (grid_csv(f"{d}/g.csv", 5), taps(f"{d}/t.csv"),
                          write(f"{d}/s.tek", tek_stream())))
case(6, "a too-long --timeout states the maximum", ["send", "s.tek", "--port", "{pty}", "--timeout", "99999999999999s"],
     must=["--timeout", "at most"], pty=True, setup=lambda d: write(f"{d}/s.tek", tek_stream()))
case(6, "--timeout 0", ["send", "s.tek", "--port", "{pty}", "--timeout", "0s"], must=["--timeout"], pty=True,
     setup=lambda d: write(f"{d}/s.tek", tek_stream()))
for name, args in [("g.xyz", ["info", "g.xyz"]), ("e.vti", ["info", "e.vti"]), ("e.vtk", ["convert", "e.vtk", "-o", "o.vti"]),
                   ("e.csv", ["contour", "e.csv", "-o", "o.png"]), ("e.raw", ["volume", "e.raw", "--dims", "4,4,4", "-o", "o.png"]),
                   ("e.q", ["info", "g2.xyz", "--q", "e.q"])]:
    case(6, f"an empty {name} says it is empty", args, must=[name, "empty"],
         setup=lambda d, name=name: (write(f"{d}/{name}", b""), SMALL_GRID(d), os.rename(f"{d}/g.xyz", f"{d}/g2.xyz"),
                                     write(f"{d}/{name}", b"") if name == "g.xyz" else None))
case(6, "a bad number in a tap file names file and line", ["contour", "t.csv", "-o", "o.png"], must=["t.csv:3"],
     setup=lambda d: write(f"{d}/t.csv", "x,y,z\n0,0,1\n0,1,abc\n1,0,2\n1,1,3\n"))
case(6, "a truncated VTK names the file and where", ["info", "k.vtk"], must=["k.vtk"], any_of=OFFSET,
     setup=lambda d: write(f"{d}/k.vtk", open(os.path.join(FIX, "data/kitchen.vtk"), "rb").read()[:100000]))
case(6, "a truncated .vti names the file and where", ["info", "h.vti"], must=["h.vti"], any_of=OFFSET,
     setup=lambda d: write(f"{d}/h.vti", open(os.path.join(FIX, "data/hydrogen.vti"), "rb").read()[:5000]))
case(6, "a NaN density names the file and the node", ["volume", "in.raw", "--dims", "4,4,4", "-o", "o.png"],
     must=["in.raw"], any_of=OFFSET, setup=lambda d: write(f"{d}/in.raw", struct.pack("<64f", *([1.0] * 20 + [float("nan")] + [1.0] * 43))))
case(6, "a grid CSV with NaN z names the line", ["mesh", "g.csv", "-o", "o.png"], "either", must=["g.csv"],
     setup=lambda d: write(f"{d}/g.csv", "x,y,z\n0,0,1\n1,0,2\n0,1,inf\n1,1,3\n"), check=png_exists("o.png"))
case(6, "raw of the wrong size says the sizes", ["volume", "in.raw", "--dims", "4,4,5", "-o", "o.png"], must=["in.raw", "256"],
     setup=lambda d: raw_f32(f"{d}/in.raw", 64))
case(6, "PLOT3D block out of range", ["info", "g.xyz", "--block", "7"], must=["--block", "g.xyz"], setup=SMALL_GRID)

# 8. info and IBLANK -------------------------------------------------------------------------
IB = [1] * 30 + [0] * 10 + [-2] * 12 + [7] * 12
case(8, "info counts every IBLANK value", ["info", "g.xyz"], "ok",
     setup=lambda d: plot3d_grid(f"{d}/g.xyz", (4, 4, 4), lattice_points((4, 4, 4)), iblank=IB),
     check=lambda d, o, e: None if all(w in o for w in ["30", "10", "-2", "12", "fringe", "hole"]) else "IBLANK counts missing:\n" + o)
case(8, "info --json counts every IBLANK value", ["info", "g.xyz", "--json"], "ok",
     setup=lambda d: plot3d_grid(f"{d}/g.xyz", (4, 4, 4), lattice_points((4, 4, 4)), iblank=IB),
     check=lambda d, o, e: None if "fringe" in o and "-2" in o else "IBLANK counts missing in JSON")
case(8, "resampling a grid with fringe points", ["convert", "g.xyz", "--q", "s.q", "--resample", "4,4,4", "-o", "o.vti"], "ok",
     setup=lambda d: (plot3d_grid(f"{d}/g.xyz", (4, 4, 4), lattice_points((4, 4, 4)), iblank=IB),
                      plot3d_q(f"{d}/s.q", (4, 4, 4), [1.0] * 64)),
     check=lambda d, o, e: None if os.path.isfile(f"{d}/o.vti") else "no .vti")

# the first batch still passes: valid inputs give exit 0
case(0, "kitchen.vtk renders", ["volume", "k.vtk", "--array", "c1", "--clamp-negative", "-o", "o.png"], "ok", prev=["o.png"],
     setup=lambda d: copy_fixture("data/kitchen.vtk", f"{d}/k.vtk"), check=png_exists("o.png"))
case(0, "combustor converts", ["convert", "g.xyz", "--q", "s.q", "--resample", "20,20,20", "-o", "o.vti"], "ok",
     prev=["o.vti"], setup=lambda d: (shutil.copyfile(COMB_G, f"{d}/g.xyz"), shutil.copyfile(COMB_Q, f"{d}/s.q")),
     check=lambda d, o, e: None if open(f"{d}/o.vti", "rb").read(5) == b"<?xml" else "not a .vti")
case(0, "taps contour", ["contour", "t.csv", "-o", "o.png"], "ok", prev=["o.png"],
     setup=lambda d: taps(f"{d}/t.csv"), check=png_varied("o.png"))


# ---------------------------------------------------------------- runner


def limits():
    os.setsid()
    resource.setrlimit(resource.RLIMIT_AS, (MEMORY_LIMIT, MEMORY_LIMIT))


class Pty:
    """A pseudo-terminal whose master end is drained (what a patient terminal would do)."""

    def __init__(self):
        import tty

        self.master, self.slave = os.openpty()
        tty.setraw(self.slave)
        self.name = os.ttyname(self.slave)
        self.done = False
        self.thread = threading.Thread(target=self.drain, daemon=True)
        self.thread.start()

    def drain(self):
        import select

        while not self.done:
            r, _, _ = select.select([self.master], [], [], 0.1)
            if r:
                try:
                    os.read(self.master, 65536)
                except OSError:
                    return

    def close(self):
        self.done = True
        self.thread.join(timeout=1)
        os.close(self.master)
        os.close(self.slave)


def doubled(line):
    line = line[:2000]  # a message quoting a huge input is judged on its start
    parts = [p.strip() for p in line.split(": ")]
    for a, b in zip(parts, parts[1:]):
        if a and a == b:
            return a
    for p in parts:
        if len(p) > 12 and line.count(p) > 1:
            return p
    return None


def temporaries(d):
    found = []
    for base, _, files in os.walk(d):
        found += [os.path.join(base, f) for f in files if ".tunnelvis-" in f or f.endswith(".tmp")]
    return found


class CaseTimeout(Exception):
    """The case as a whole (setup, run, check) outlasted CASE_LIMIT."""


def on_alarm(signum, frame):
    raise CaseTimeout()


def kill_group(proc):
    """SIGKILL the binary's process group (it is a session leader: `limits`)."""
    if proc is not None and proc.poll() is None:
        try:
            os.killpg(proc.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass


def run(binary, c, scratch):
    """One case under a hard wall-clock limit: the binary gets TIME_LIMIT s (then its process
    group is killed), the whole case CASE_LIMIT s (a SIGALRM timer; it interrupts a setup or a
    check that hangs, and kills the group if the binary is still running)."""
    d = tempfile.mkdtemp(prefix="case-", dir=scratch)
    state = {"proc": None, "pty": None, "start": time.time()}
    signal.signal(signal.SIGALRM, on_alarm)
    signal.setitimer(signal.ITIMER_REAL, CASE_LIMIT)
    try:
        return run_bounded(binary, c, d, state)
    except CaseTimeout:
        kill_group(state["proc"])
        return (["the case exceeded %d s (setup, run or check)" % CASE_LIMIT],
                time.time() - state["start"], "")
    except Exception as e:  # a setup or check of the script itself that fails is a failure too
        return (["the case's own code raised %s: %s" % (type(e).__name__, e)],
                time.time() - state["start"], "")
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        kill_group(state["proc"])
        if state["proc"] is not None:
            for stream in (state["proc"].stdout, state["proc"].stderr):
                if stream:
                    stream.close()
            state["proc"].wait()
        if state["pty"]:
            state["pty"].close()
        shutil.rmtree(d, ignore_errors=True)


def run_bounded(binary, c, d, state):
    if c.setup:
        c.setup(d)
    for p in c.prev:
        write(os.path.join(d, p), PREVIOUS)
    pty = state["pty"] = Pty() if c.pty else None
    args = [a.replace("{d}", d).replace("{pty}", pty.name if pty else "") for a in c.args]
    start = time.time()
    proc = state["proc"] = subprocess.Popen(
        [binary] + args, cwd=d, stdin=subprocess.DEVNULL, stdout=subprocess.PIPE,
        stderr=subprocess.PIPE, preexec_fn=limits)
    timed_out = False
    try:
        if c.kill:
            time.sleep(c.kill[1])
            if proc.poll() is None:
                proc.send_signal(c.kill[0])
        out, err = proc.communicate(timeout=TIME_LIMIT)
    except subprocess.TimeoutExpired:
        timed_out = True
        kill_group(proc)
        out, err = proc.communicate()
    elapsed = time.time() - start
    out, err = out.decode(errors="replace"), err.decode(errors="replace")
    if len(err) > 100_000:
        problems_long = ["%d bytes on standard error (a message should be one line)" % len(err)]
        err = err[:50_000] + err[-50_000:]
    else:
        problems_long = []
    rc = proc.returncode
    problems = list(problems_long)
    if timed_out:
        problems.append("timed out after %d s" % TIME_LIMIT)
    elif rc < 0:
        problems.append("killed by signal %d (an abort or a crash)" % -rc)
    elif rc == 101 or "panicked" in err or "memory allocation of" in err:
        problems.append("panic or allocation abort")
    errors = [l for l in err.splitlines() if re.match(r"^(tunnelvis: )?error:", l)]
    failed = rc != 0
    expect = c.expect
    if expect == "error-or-root":
        expect = "either" if os.geteuid() == 0 else "error"
    if not problems:
        if c.kill:
            if rc != c.kill[2] and not (rc == 0 and elapsed < c.kill[1]):
                problems.append("exit %d after signal %s, expected %d" % (rc, c.kill[0].name, c.kill[2]))
        elif expect == "ok" and failed:
            problems.append("exit %d on a valid input: %s" % (rc, (errors or err.splitlines() or [""])[-1]))
        elif expect == "error" and not failed:
            problems.append("exit 0 where an error was expected")
        if failed and not c.kill:
            if len(errors) != 1:
                problems.append("%d error lines (want one): %r" % (len(errors), err[-300:]))
            else:
                line = errors[0]
                if doubled(line):
                    problems.append("doubled text %r in: %s" % (doubled(line), line))
                for m in c.must:
                    if m.replace("{d}", d) not in line:
                        problems.append("message lacks %r: %s" % (m, line))
                if c.any_of and not any(w in line.lower() for w in c.any_of):
                    problems.append("message names no offset/line/node: %s" % line)
                if "tip:" in err and "-- -" in err:
                    problems.append("clap's `-- -N` tip instead of a range message")
        if not failed and c.check and not c.kill:
            bad = c.check(d, out, err)
            if bad:
                problems.append(bad)
    left = temporaries(d)
    if left:
        problems.append("temporary files left: " + ", ".join(os.path.relpath(p, d) for p in left))
    if failed or c.kill:
        for p in c.prev:
            path = os.path.join(d, p)
            if not os.path.isfile(path):
                problems.append("previous output %s removed" % p)
            elif open(path, "rb").read() != PREVIOUS:
                if not (c.kill and rc == 0):
                    problems.append("previous output %s replaced" % p)
    return problems, elapsed, (errors[-1] if errors else "")


def main():
    argv = sys.argv[1:]
    verbose = "-v" in argv
    argv = [a for a in argv if a != "-v"]
    only = None
    floor = None
    if "--min-handled" in argv:
        i = argv.index("--min-handled")
        floor = int(argv[i + 1])
        del argv[i: i + 2]
    if "-k" in argv:
        i = argv.index("-k")
        only = argv[i + 1]
        del argv[i: i + 2]
    binary = os.path.abspath(argv[0]) if argv else os.path.join(ROOT, "target/release/tunnelvis")
    if not os.access(binary, os.X_OK):
        sys.exit("hostile: no binary at %s (cargo build --release first)" % binary)
    scratch = tempfile.mkdtemp(prefix="tunnelvis-hostile-")
    cases = [c for c in CASES if only is None or only in c.name]
    handled = 0
    failures = []
    try:
        for n, c in enumerate(cases, 1):
            problems, elapsed, line = run(binary, c, scratch)
            if problems:
                failures.append((c, problems))
                print("FAIL [%d] %s (%.1f s): %s" % (c.cat, c.name, elapsed, "; ".join(problems)), flush=True)
            else:
                handled += 1
                if verbose:
                    print("ok   [%d] %s (%.1f s) %s" % (c.cat, c.name, elapsed, line), flush=True)
    finally:
        shutil.rmtree(scratch, ignore_errors=True)
    if failures:
        print("failing cases:")
        for c, problems in failures:
            print("  [%d] %s" % (c.cat, c.name))
    print("%d/%d handled" % (handled, len(cases)))
    if floor is not None:
        sys.exit(0 if handled >= floor else 1)
    sys.exit(0 if handled == len(cases) else 1)


if __name__ == "__main__":
    main()
