"""grid(), refine(), read_grid(), read_taps(): the CLI's grid values, bit for bit."""

import numpy as np
import pytest

import tunnelvis
from conftest import FIXTURES, ONERA, cli_error, read_grid_csv, run_cli

UPPER = ["--z", "cp", "--filter", "surface=upper"]


def assert_bits_equal(a, b):
    """Equal float64 bit patterns (NaN where NaN), not merely close."""
    a, b = np.asarray(a, dtype=np.float64), np.asarray(b, dtype=np.float64)
    assert a.shape == b.shape
    assert np.array_equal(np.isnan(a), np.isnan(b))
    assert np.array_equal(a.view(np.uint64)[~np.isnan(a)], b.view(np.uint64)[~np.isnan(b)])


@pytest.mark.parametrize(
    "method, extra",
    [
        ("akima1978", []),
        ("akima1996", []),
        ("rbf", []),
        ("rbf", ["--limit", "--extrapolate"]),
        ("akima1978", ["--extrapolate", "--nx", "17", "--ny", "9"]),
    ],
)
def test_grid_matches_the_cli(tmp_path, onera_upper, method, extra):
    out = tmp_path / "grid.csv"
    run_cli("grid", ONERA, *UPPER, "--method", method, *extra, "-o", out)
    x, y, values = read_grid_csv(out)
    nx = int(extra[extra.index("--nx") + 1]) if "--nx" in extra else 41
    ny = int(extra[extra.index("--ny") + 1]) if "--ny" in extra else 41
    g = tunnelvis.grid(
        *onera_upper,
        nx=nx,
        ny=ny,
        method=method,
        limit="--limit" in extra,
        extrapolate="--extrapolate" in extra,
    )
    assert g.shape == (ny, nx)
    assert_bits_equal(g.x, x)
    assert_bits_equal(g.y, y)
    assert_bits_equal(g.values, values)
    # the reader agrees with the independent parse
    back = tunnelvis.read_grid(out)
    assert back.names == ("x", "y", "cp")
    assert_bits_equal(back.values, values)


def test_grid_takes_lists_and_other_dtypes(onera_upper):
    x, y, z = onera_upper
    reference = tunnelvis.grid(x, y, z, nx=11, ny=11).values
    as_lists = tunnelvis.grid(list(x), list(y), list(z), nx=11, ny=11).values
    strided = tunnelvis.grid(
        np.repeat(x, 2)[::2], np.repeat(y, 2)[::2], np.repeat(z, 2)[::2], nx=11, ny=11
    ).values
    assert_bits_equal(as_lists, reference)
    assert_bits_equal(strided, reference)


def test_refine_matches_the_cli(tmp_path):
    coarse = tmp_path / "coarse.csv"
    fine = tmp_path / "fine.csv"
    run_cli("grid", ONERA, *UPPER, "--nx", "21", "--ny", "11", "-o", coarse)
    run_cli("refine", coarse, "--factor", "4", "--fy", "3", "-o", fine)
    x, y, values = read_grid_csv(fine)
    g = tunnelvis.refine(tunnelvis.read_grid(coarse), factor=4, fy=3)
    assert g.shape == (len(y), len(x)) == (31, 81)
    assert_bits_equal(g.values, values)
    assert_bits_equal(g.x, x)


def test_grid_constructor_round_trips():
    x = np.array([0.0, 1.0, 3.0])
    y = np.array([0.0, 2.0])
    values = np.arange(6.0).reshape(2, 3)
    g = tunnelvis.Grid(x, y, values, names=("a", "b", "c"))
    assert_bits_equal(g.values, values)
    assert g.names == ("a", "b", "c")
    with pytest.raises(tunnelvis.TunnelvisError, match=r"shape \[3, 2\]"):
        tunnelvis.Grid(x, y, values.T.copy())
    with pytest.raises(tunnelvis.TunnelvisError, match="increasing"):
        tunnelvis.Grid(x[::-1].copy(), y, values)


def test_read_taps_matches_the_file():
    x, y, z = tunnelvis.read_taps(FIXTURES / "interp" / "taps_small.csv", z="cp")
    rows = [
        l.split(",")
        for l in (FIXTURES / "interp" / "taps_small.csv").read_text().splitlines()
        if l and not l.startswith("#")
    ][1:]
    assert list(z) == [float(r[2]) for r in rows]
    assert list(x) == [float(r[0]) for r in rows]


def test_errors_carry_the_cli_messages(tmp_path, onera_upper):
    missing = tmp_path / "missing.csv"
    with pytest.raises(OSError) as e:
        tunnelvis.read_taps(missing)
    assert str(e.value) == cli_error("grid", missing, "-o", tmp_path / "g.csv")
    with pytest.raises(tunnelvis.TunnelvisError) as e:
        tunnelvis.read_taps(ONERA, z="nope")
    assert str(e.value) == cli_error("grid", ONERA, "--z", "nope", "-o", tmp_path / "g.csv")
    with pytest.raises(tunnelvis.TunnelvisError) as e:
        tunnelvis.grid(*onera_upper, limit=True)
    assert str(e.value) == cli_error("grid", ONERA, *UPPER, "--limit", "-o", tmp_path / "g.csv")
    with pytest.raises(tunnelvis.TunnelvisError) as e:
        tunnelvis.grid(*onera_upper, nx=1)
    assert str(e.value) == cli_error("grid", ONERA, *UPPER, "--nx", "1", "-o", tmp_path / "g.csv")
    with pytest.raises(ValueError, match="method"):
        tunnelvis.grid(*onera_upper, method="kriging")
    with pytest.raises(tunnelvis.TunnelvisError, match="2 x, 3 y, 3 z"):
        tunnelvis.grid([0.0, 1.0], [0.0, 1.0, 2.0], [0.0, 1.0, 2.0])
