"""Shared pieces of the tests: the CLI they compare with, the fixtures, a PNG decoder."""

import io
import os
import subprocess
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[3]
FIXTURES = ROOT / "fixtures"
ONERA = FIXTURES / "data" / "onera_m6_test2308_cp.csv"


def cli_path():
    path = os.environ.get("TUNNELVIS_CLI", str(ROOT / "target" / "debug" / "tunnelvis"))
    if not Path(path).exists():
        pytest.fail(f"the CLI {path} is missing: run `cargo build -p tunnelvis` (or set TUNNELVIS_CLI)")
    return path


def run_cli(*args, ok=True):
    """Run the CLI; returns (returncode, stderr). With ok=True a failure fails the test."""
    done = subprocess.run(
        [cli_path(), *map(str, args)], capture_output=True, text=True, check=False
    )
    if ok and done.returncode != 0:
        pytest.fail(f"tunnelvis {' '.join(map(str, args))} failed: {done.stderr}")
    return done.returncode, done.stderr


def cli_error(*args):
    """The CLI's error message for args (the text after `tunnelvis: error: `)."""
    code, err = run_cli(*args, ok=False)
    assert code != 0, f"tunnelvis {args} succeeded"
    lines = [l for l in err.splitlines() if l.startswith("tunnelvis: error: ")]
    assert lines, err
    return lines[-1][len("tunnelvis: error: "):]


def read_grid_csv(path):
    """A grid CSV the CLI wrote, parsed independently of tunnelvis: (x, y, values[ny, nx])."""
    rows = Path(path).read_text().splitlines()[1:]
    triples = [tuple(float(v) for v in r.split(",")) for r in rows if r.strip()]
    x = sorted({t[0] for t in triples})
    y = sorted({t[1] for t in triples})
    values = np.full((len(y), len(x)), np.nan)
    xi = {v: i for i, v in enumerate(x)}
    yi = {v: j for j, v in enumerate(y)}
    for a, b, v in triples:
        values[yi[b], xi[a]] = v
    return np.array(x), np.array(y), values


def decode_png(data):
    """Pixels of a PNG (decoded by Pillow, independently of tunnelvis) as H×W×3 uint8."""
    from PIL import Image

    with Image.open(io.BytesIO(data)) as image:
        assert image.mode == "RGB"
        return np.asarray(image).copy()


@pytest.fixture
def onera_upper():
    import tunnelvis

    return tunnelvis.read_taps(ONERA, z="cp", filter=["surface=upper"])
