"""256³ float32: tunnelvis.volume() against `tunnelvis volume` (release), alternating runs.

Usage (after `maturin develop --release -m crates/python/Cargo.toml` and
`cargo build --release`):

    python3 crates/python/benches/volume_vs_cli.py target/release/tunnelvis

Prints, per view, the medians of 5 alternating runs of the CLI's render time (its summary
line) and of the `volume()` call, their ratio, and checks that both PNGs are the same bytes
(docs/python.md, "Speed against the CLI").
"""
import re, subprocess, sys, tempfile, time
from pathlib import Path
import numpy as np
import tunnelvis

cli = sys.argv[1]
n = 256
scratch = Path(tempfile.mkdtemp(prefix="tunnelvis-bench-"))
raw = scratch / "v256.raw"
out = scratch / "c.png"
k, j, i = np.meshgrid(*(np.arange(n, dtype=np.float32),) * 3, indexing="ij")
r2 = ((i - n * 0.4) / n) ** 2 + ((j - n * 0.5) / n) ** 2
a = (2.5 * np.exp(-r2 * 12.0) * (0.4 + k / n)).astype(np.float32)
a[((i - n * 0.6) ** 2 + (j - n * 0.5) ** 2 + (k - n * 0.5) ** 2) < (n * 0.2) ** 2] = np.inf
del k, j, i, r2
a.tofile(raw)
rendered = lambda s: float(re.search(r"rendered in ([0-9.]+) s", s).group(1))
for view, flags, kw in (("axis", [], {}), ("rotate 30,20 (auto: shear-warp)", ["--rotate", "30,20"], {"rotate": (30, 20)})):
    cli_r, cli_w, py_r, py_w = [], [], [], []
    for rep in range(5):
        t = time.perf_counter()
        done = subprocess.run([cli, "volume", raw, "--dims", f"{n},{n},{n}", *flags, "-o", out], capture_output=True, text=True, check=True)
        cli_w.append(time.perf_counter() - t)
        cli_r.append(rendered(done.stderr))
        t = time.perf_counter()
        p = tunnelvis.volume(a, **kw)
        py_w.append(time.perf_counter() - t)
        py_r.append(rendered(p.summary))
    assert p.png_bytes() == out.read_bytes()
    med = lambda v: sorted(v)[len(v) // 2]
    print(f"{view}: CLI render {med(cli_r):.3f} s (process {med(cli_w):.3f} s); "
          f"volume() render {med(py_r):.3f} s (call {med(py_w):.3f} s); "
          f"ratio call/CLI render {med(py_w) / med(cli_r):.3f}, render/render {med(py_r) / med(cli_r):.3f}")
    print("   CLI", cli_r, " py", py_r, " py call", [round(x, 3) for x in py_w])
