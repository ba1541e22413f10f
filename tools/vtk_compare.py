#!/usr/bin/env python3
"""`tunnelvis volume` beside VTK's two volume mappers on the same lattice (issue 28).

Setup:   pip install numpy vtk
Run:     cargo build --release -p tunnelvis
         VTK_DEFAULT_OPENGL_WINDOW=vtkEGLRenderWindow \\
             python3 tools/vtk_compare.py --bin target/release/tunnelvis [--sizes 256,512] [--runs 3]

The lattice is the benches' dense volume (crates/volume/benches: N = floor(0.65 h) planes with
h = 0..31 a hash of the voxel index, and a solid sphere of radius 0.15 n), written as a raw
little-endian f32 file (--data-dir, default a temporary directory; an existing file of the right
size is reused). Every case is a whole process, and the runs alternate between the cases:

  tunnelvis axis        tunnelvis volume F --dims n,n,n -o x.png            (view along +k)
  tunnelvis shear-warp  ... --rotate 35,25 --method shear-warp
  tunnelvis exact       ... --rotate 35,25 --method exact
  VTK cpu / gpu         this script as a child: numpy reads the file (+inf, the solid, becomes
                        an opaque 1e4), vtkFixedPointVolumeRayCastMapper (2 threads) or
                        vtkGPUVolumeRayCastMapper (Mesa llvmpipe through EGL, no display),
                        orthographic camera along the same view, a window of the same display
                        units, one sample per voxel (sample distance 1, no auto-adjust), the
                        first frame written as PNG, then FRAMES more frames timed.

The transfer function is the report's Eq. 3.1-3.3 with alpha = 0.005 and a = 1: a cube of
density D holds N = floor(D) planes and reflects R(N) = (1 - (1 - alpha)^(2N)) / (2 - alpha) of
the light reaching it, the rest going on; in VTK's emission-absorption terms a white scalar of
opacity R(N) per unit length (scalar opacity unit distance 1), as a step function of D.

Printed per size and view: the median whole-process wall time of each case and its peak resident
set; per frame, VTK's median warm Render() and tunnelvis's own 'rendered in' time (which for a
rotated view includes reading the file: conservative against tunnelvis), and, when the example
`warm_frames` is built (cargo build --release -p tunnelvis-volume --example warm_frames; found
beside --bin or given by --warm-bin), shear-warp frames of the volume already in memory, the
same measure as VTK's warm Render(), run alternately with the other cases; and the ratios
tunnelvis / VTK for both mappers, and shear-warp / axis-aligned (the issue's acceptance: <= 3x
the axis-aligned whole process, >= 3x faster per frame than VTK's best mapper)."""

import argparse
import json
import os
import re
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np

ALPHA = 0.005
VIEW = (35.0, 25.0)


def dense_volume_file(n, path):
    """The bytes of the benches' dense_volume(n) (benches/shear_warp.rs), plane by plane."""
    if os.path.exists(path) and os.path.getsize(path) == 4 * n**3:
        return
    c = (n - 1) / 2
    r2 = (0.15 * n) ** 2
    i = np.arange(n, dtype=np.float64)
    with open(path, "wb") as f:
        for k in range(n):
            idx = np.arange(k * n * n, (k + 1) * n * n, dtype=np.uint64)
            h = (idx * np.uint64(0x9E3779B97F4A7C15)) >> np.uint64(59)
            d = h.astype(np.float32) * np.float32(0.65)
            d2 = ((i[None, :] - c) ** 2 + (i[:, None] - c) ** 2) + (k - c) ** 2
            d[(d2 < r2).ravel()] = np.float32(np.inf)
            f.write(d.astype("<f4").tobytes())


def frame(yaw, pitch):
    """(U, V, W) of tunnelvis's view convention (crates/volume/src/view.rs), roll 0."""
    y, p = np.radians(yaw), np.radians(pitch)
    u = np.array([np.cos(y), 0.0, -np.sin(y)])
    v = np.array([np.sin(p) * np.sin(y), np.cos(p), np.sin(p) * np.cos(y)])
    w = np.array([np.cos(p) * np.sin(y), -np.sin(p), np.cos(p) * np.cos(y)])
    return u, v, w


def picture(n, yaw, pitch):
    """Display units (rows, cols) of the view, as ViewGrid counts them (ray spacing 1)."""
    u, v, _ = frame(yaw, pitch)
    corners = np.array([[a, b, c] for a in (0, n) for b in (0, n) for c in (0, n)], float)
    extent = lambda d: (corners @ d).max() - (corners @ d).min()  # noqa: E731
    return max(1, int(np.ceil(extent(u) - 1e-9))), max(1, int(np.ceil(extent(v) - 1e-9)))


def child(args):
    """One VTK whole process: read, set up, render the first frame, write it, time more."""
    import vtk
    from vtk.util import numpy_support

    n, yaw, pitch = args.n, args.yaw, args.pitch
    start = time.perf_counter()
    data = np.fromfile(args.file, dtype="<f4")
    data[np.isinf(data)] = 1e4
    image = vtk.vtkImageData()
    image.SetDimensions(n, n, n)
    image.GetPointData().SetScalars(numpy_support.numpy_to_vtk(data, deep=False))
    loaded = time.perf_counter()
    if args.mapper == "cpu":
        mapper = vtk.vtkFixedPointVolumeRayCastMapper()
        mapper.SetNumberOfThreads(2)
    else:
        mapper = vtk.vtkGPUVolumeRayCastMapper()
    mapper.SetInputData(image)
    mapper.AutoAdjustSampleDistancesOff()
    mapper.SetSampleDistance(1.0)
    opacity = vtk.vtkPiecewiseFunction()
    colour = vtk.vtkColorTransferFunction()
    for planes in range(0, 21):
        r = (1.0 - (1.0 - ALPHA) ** (2 * planes)) / (2.0 - ALPHA)
        opacity.AddPoint(planes, r)
        opacity.AddPoint(planes + 0.999, r)
    opacity.AddPoint(1e3, 1.0)
    colour.AddRGBPoint(0.0, 1.0, 1.0, 1.0)
    colour.AddRGBPoint(1e4, 0.8, 0.8, 0.8)
    prop = vtk.vtkVolumeProperty()
    prop.SetScalarOpacity(opacity)
    prop.SetColor(colour)
    prop.SetScalarOpacityUnitDistance(1.0)
    prop.SetInterpolationTypeToNearest()
    volume = vtk.vtkVolume()
    volume.SetMapper(mapper)
    volume.SetProperty(prop)
    renderer = vtk.vtkRenderer()
    renderer.AddVolume(volume)
    window = vtk.vtkRenderWindow()
    window.SetOffScreenRendering(1)
    window.AddRenderer(renderer)
    rows, cols = picture(n, yaw, pitch)
    window.SetSize(cols, rows)
    u, _, w = frame(yaw, pitch)
    camera = renderer.GetActiveCamera()
    camera.ParallelProjectionOn()
    centre = np.array([n / 2 - 0.5] * 3)
    camera.SetFocalPoint(*centre)
    camera.SetPosition(*(centre - 3 * n * w))
    camera.SetViewUp(*(-u))
    camera.SetParallelScale(rows / 2)
    renderer.ResetCameraClippingRange()
    window.Render()
    first = time.perf_counter()
    grab = vtk.vtkWindowToImageFilter()
    grab.SetInput(window)
    grab.Update()
    writer = vtk.vtkPNGWriter()
    writer.SetFileName(args.out)
    writer.SetInputConnection(grab.GetOutputPort())
    writer.Write()
    frames = []
    for f in range(args.frames):
        camera.Azimuth(1e-3 if f % 2 == 0 else -1e-3)
        t = time.perf_counter()
        window.Render()
        frames.append(time.perf_counter() - t)
    print(
        json.dumps(
            {
                "load": loaded - start,
                "first": first - loaded,
                "frames": frames,
                "window": [cols, rows],
                "class": window.GetClassName(),
            }
        )
    )


def run(cmd, env=None):
    """Wall seconds, stdout and stderr of a whole process."""
    start = time.perf_counter()
    proc = subprocess.Popen(
        cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, env=env, text=True
    )
    out, err = proc.communicate()
    wall = time.perf_counter() - start
    if proc.returncode != 0:
        sys.exit(f"{' '.join(cmd)} failed:\n{err}")
    return wall, out, err


def peak_mib(cmd, env=None):
    """Peak resident set of one run (GNU time's maximum resident set size), MiB."""
    res = subprocess.run(
        ["/usr/bin/time", "-f", "%M"] + cmd,
        stdout=subprocess.DEVNULL,
        stderr=subprocess.PIPE,
        env=env,
        text=True,
        check=True,
    )
    return int(res.stderr.strip().splitlines()[-1]) / 1024


def rendered_in(stderr):
    m = re.search(r"rendered in ([0-9.]+) s", stderr)
    return float(m.group(1)) if m else float("nan")


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--bin", default="target/release/tunnelvis")
    parser.add_argument("--sizes", default="256,512")
    parser.add_argument("--runs", type=int, default=3)
    parser.add_argument("--frames", type=int, default=5)
    parser.add_argument("--data-dir", default=None)
    parser.add_argument("--no-exact", action="store_true", help="skip --method exact")
    parser.add_argument(
        "--warm-bin",
        help="the warm_frames example (default: examples/warm_frames beside --bin, if built)",
    )
    parser.add_argument("--child", action="store_true", help=argparse.SUPPRESS)
    parser.add_argument("--file")
    parser.add_argument("--n", type=int)
    parser.add_argument("--mapper")
    parser.add_argument("--yaw", type=float, default=0.0)
    parser.add_argument("--pitch", type=float, default=0.0)
    parser.add_argument("--out")
    args = parser.parse_args()
    if args.child:
        return child(args)

    env = dict(os.environ)
    env.setdefault("VTK_DEFAULT_OPENGL_WINDOW", "vtkEGLRenderWindow")
    data_dir = args.data_dir or tempfile.mkdtemp(prefix="tunnelvis-vtk-")
    out_dir = tempfile.mkdtemp(prefix="tunnelvis-vtk-out-")
    for n in [int(s) for s in args.sizes.split(",")]:
        path = os.path.join(data_dir, f"dense{n}.raw")
        dense_volume_file(n, path)
        dims = f"{n},{n},{n}"
        png = lambda name: os.path.join(out_dir, f"{name}_{n}.png")  # noqa: E731
        ours = {
            "tunnelvis axis": [args.bin, "volume", path, "--dims", dims, "-o", png("axis")],
            "tunnelvis shear-warp": [
                args.bin, "volume", path, "--dims", dims, "--rotate", "35,25",
                "--method", "shear-warp", "-o", png("sw"),
            ],
        }
        if not args.no_exact:
            ours["tunnelvis exact"] = [
                args.bin, "volume", path, "--dims", dims, "--rotate", "35,25",
                "--method", "exact", "-o", png("exact"),
            ]
        vtk_cases = {}
        for mapper in ("cpu", "gpu"):
            for view, (yaw, pitch) in (("axis", (0.0, 0.0)), ("rotated", VIEW)):
                vtk_cases[f"VTK {mapper} {view}"] = [
                    sys.executable, os.path.abspath(__file__), "--child", "--file", path,
                    "--n", str(n), "--mapper", mapper, "--yaw", str(yaw), "--pitch", str(pitch),
                    "--frames", str(args.frames), "--out", png(f"vtk_{mapper}_{view}"),
                ]
        warm_bin = args.warm_bin or os.path.join(
            os.path.dirname(os.path.abspath(args.bin)), "examples", "warm_frames"
        )
        if os.path.exists(warm_bin):
            ours["tunnelvis sw in memory"] = [
                warm_bin, path, str(n), str(args.frames), str(VIEW[0]), str(VIEW[1]),
            ]
        cases = {**ours, **vtk_cases}
        walls = {name: [] for name in cases}
        frames = {name: [] for name in cases}
        subprocess.run(["cat", path], stdout=subprocess.DEVNULL, check=True)
        for _ in range(args.runs):
            for name, cmd in cases.items():
                wall, out, err = run(cmd, env)
                walls[name].append(wall)
                if name.startswith("VTK") or name == "tunnelvis sw in memory":
                    report = json.loads(out.strip().splitlines()[-1])
                    frames[name].extend(report["frames"])
                else:
                    frames[name].append(rendered_in(err))
        peaks = {name: peak_mib(cmd, env) for name, cmd in cases.items()}
        med = {name: statistics.median(v) for name, v in walls.items()}
        per_frame = {name: statistics.median(v) for name, v in frames.items()}
        print(f"\n{n}^3 (load average {os.getloadavg()[0]:.1f}), runs alternated x{args.runs}:")
        print(f"  {'case':24} {'whole process':>14} {'per frame':>11} {'peak RSS':>10}")
        for name in cases:
            print(
                f"  {name:24} {med[name]:12.3f} s {per_frame[name]:9.3f} s "
                f"{peaks[name]:7.0f} MiB"
            )
        print("  ratios (tunnelvis / VTK; < 1: tunnelvis faster):")
        for mapper in ("cpu", "gpu"):
            print(
                f"    {mapper}: axis whole process "
                f"{med['tunnelvis axis'] / med[f'VTK {mapper} axis']:.3f}, rotated whole process "
                f"{med['tunnelvis shear-warp'] / med[f'VTK {mapper} rotated']:.3f}, rotated per "
                f"frame {per_frame['tunnelvis shear-warp'] / per_frame[f'VTK {mapper} rotated']:.3f}"
            )
        best = min(per_frame["VTK cpu rotated"], per_frame["VTK gpu rotated"])
        print(
            f"  shear-warp / axis-aligned whole process: "
            f"{med['tunnelvis shear-warp'] / med['tunnelvis axis']:.2f}x; "
            f"VTK's best mapper / shear-warp per frame: "
            f"{best / per_frame['tunnelvis shear-warp']:.2f}x"
        )
        if "tunnelvis sw in memory" in per_frame:
            print(
                f"  VTK's best mapper / shear-warp per frame with the volume in memory (as VTK's "
                f"warm Render()): {best / per_frame['tunnelvis sw in memory']:.2f}x"
            )
        if "tunnelvis exact" in med:
            print(
                f"  exact / shear-warp whole process: "
                f"{med['tunnelvis exact'] / med['tunnelvis shear-warp']:.2f}x"
            )
        print(f"  pictures in {out_dir}")


if __name__ == "__main__":
    main()
