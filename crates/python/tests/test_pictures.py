"""contour() and mesh() Pictures: the CLI's PNG pixels and bytes, .tek bytes and .svg bytes."""

import numpy as np
import pytest

import tunnelvis
from conftest import ONERA, cli_error, decode_png, run_cli

UPPER = ["--z", "cp", "--filter", "surface=upper"]
NAMES = ("x", "y", "cp")


def planform_columns():
    """The physical planform of the upper-surface taps (the CLI's --planform columns)."""
    return tuple(
        tunnelvis.read_taps(ONERA, z=c, filter=["surface=upper"])[2]
        for c in ("x_planform_m", "y_span_m", "local_chord_m")
    )


def assert_same_outputs(tmp_path, picture, cli_args, extensions=("png", "tek", "svg")):
    for ext in extensions:
        out = tmp_path / f"cli.{ext}"
        run_cli(*cli_args, "-o", out)
        expected = out.read_bytes()
        if ext == "png":
            assert picture.png_bytes() == expected
            pixels = picture.to_numpy()
            assert pixels.dtype == np.uint8
            assert pixels.shape == (picture.height, picture.width, 3)
            assert np.array_equal(pixels, decode_png(expected))
            assert picture._repr_png_() == expected
        elif ext == "tek":
            assert picture.tek_bytes() == expected
        else:
            assert picture.svg_bytes() == expected
        saved = tmp_path / f"saved.{ext}"
        picture.save(saved)
        assert saved.read_bytes() == expected


CONTOUR_CASES = [
    ([], {}),
    (["--isolines", "--title", "Cp", "--levels", "12"], dict(isolines=True, title="Cp", levels=12)),
    (
        ["--isoline-labels", "--palette", "viridis", "--range=-1.2:1", "--taps"],
        dict(isoline_labels=True, palette="viridis", range=(-1.2, 1.0), taps=True),
    ),
    (["--method", "rbf", "--nx", "21", "--ny", "21", "--factor", "4"], dict(method="rbf", nx=21, ny=21, factor=4)),
    (["--map-only", "--size", "300x200"], dict(map_only=True, size=(300, 200))),
    (["--levels-at=-1,-0.5,0,0.5,1", "--row-encoding", "runlength", "--svg-cells"],
     dict(levels_at=[-1, -0.5, 0, 0.5, 1], row_encoding="runlength", svg_cells=True)),
]


@pytest.mark.parametrize("cli_flags, keywords", CONTOUR_CASES)
def test_contour_of_taps_matches_the_cli(tmp_path, onera_upper, cli_flags, keywords):
    picture = tunnelvis.contour(onera_upper, names=NAMES, **keywords)
    exts = ("png",) if "map_only" in keywords else ("png", "tek", "svg")
    assert_same_outputs(tmp_path, picture, ["contour", ONERA, *UPPER, *cli_flags], exts)


def test_contour_on_the_planform_matches_the_cli(tmp_path, onera_upper):
    picture = tunnelvis.contour(
        onera_upper, names=NAMES, planform=planform_columns(), isolines=True, title="Cp"
    )
    assert_same_outputs(
        tmp_path, picture, ["contour", ONERA, *UPPER, "--planform", "--isolines", "--title", "Cp"]
    )


def test_contour_of_a_grid_matches_the_cli(tmp_path):
    grid_csv = tmp_path / "grid.csv"
    run_cli("grid", ONERA, *UPPER, "--nx", "31", "--ny", "21", "-o", grid_csv)
    picture = tunnelvis.contour(tunnelvis.read_grid(grid_csv), factor=3, isolines=True)
    assert_same_outputs(tmp_path, picture, ["contour", grid_csv, "--factor", "3", "--isolines"])


MESH_CASES = [
    ([], {}),
    (
        ["--lines", "software", "--color-by", "z", "--azimuth=-60", "--elevation", "35"],
        dict(lines="software", color_by="z", azimuth=-60, elevation=35),
    ),
    (
        ["--axes", "--negate", "--exaggerate", "0.5", "--size", "800x600", "--color-coordinates", "machine"],
        dict(axes=True, negate=True, exaggerate=0.5, size=(800, 600), color_coordinates="machine"),
    ),
    (["--perspective", "4", "--elevation=-20"], dict(perspective=4.0, elevation=-20)),
]


@pytest.mark.parametrize("cli_flags, keywords", MESH_CASES)
def test_mesh_of_taps_matches_the_cli(tmp_path, onera_upper, cli_flags, keywords):
    picture = tunnelvis.mesh(onera_upper, names=NAMES, nx=21, ny=21, **keywords)
    assert_same_outputs(
        tmp_path, picture, ["mesh", ONERA, *UPPER, "--nx", "21", "--ny", "21", *cli_flags]
    )


def test_mesh_on_the_planform_matches_the_cli(tmp_path, onera_upper):
    picture = tunnelvis.mesh(
        onera_upper, names=NAMES, nx=21, ny=21, negate=True, planform=planform_columns(), axes=True
    )
    assert_same_outputs(
        tmp_path,
        picture,
        ["mesh", ONERA, *UPPER, "--nx", "21", "--ny", "21", "--negate", "--planform", "--axes"],
    )


def test_picture_errors_carry_the_cli_messages(tmp_path, onera_upper):
    out = tmp_path / "x.png"
    with pytest.raises(tunnelvis.TunnelvisError) as e:
        tunnelvis.contour(onera_upper, palette="rainbow")
    assert str(e.value) == cli_error("contour", ONERA, *UPPER, "--palette", "rainbow", "-o", out)
    with pytest.raises(tunnelvis.TunnelvisError) as e:
        tunnelvis.mesh(onera_upper, palette="rainbow")
    assert str(e.value) == cli_error("mesh", ONERA, *UPPER, "--palette", "rainbow", "-o", out)
    with pytest.raises(tunnelvis.TunnelvisError) as e:
        tunnelvis.contour(onera_upper, levels=0)
    assert str(e.value) == cli_error("contour", ONERA, *UPPER, "--levels", "0", "-o", out)
    with pytest.raises(tunnelvis.TunnelvisError) as e:
        tunnelvis.contour(onera_upper, map_only=True, isoline_labels=True)
    assert str(e.value) == cli_error(
        "contour", ONERA, *UPPER, "--map-only", "--isoline-labels", "-o", out
    )
    with pytest.raises(tunnelvis.TunnelvisError) as e:
        tunnelvis.contour(onera_upper, factor=0)
    assert str(e.value) == cli_error("contour", ONERA, *UPPER, "--factor", "0", "-o", out)
    g = tunnelvis.grid(*onera_upper, nx=5, ny=5)
    with pytest.raises(tunnelvis.TunnelvisError, match="tap markers need the taps"):
        tunnelvis.contour(g, taps=True)
    with pytest.raises(tunnelvis.TunnelvisError, match="not a grid"):
        tunnelvis.contour(g, planform=planform_columns())
    with pytest.raises(TypeError, match="Grid or taps"):
        tunnelvis.contour(42)
    picture = tunnelvis.contour(g)
    with pytest.raises(tunnelvis.TunnelvisError, match="unknown output type"):
        picture.save(tmp_path / "x.jpg")
    with pytest.raises(OSError, match="writing"):
        picture.save(tmp_path / "no-such-dir" / "x.png")
    assert not (tmp_path / "x.jpg").exists()
