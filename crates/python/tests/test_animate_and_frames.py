"""animate() against `tunnelvis animate` (GIF, APNG, .tek bytes), and read_taps as a pandas
DataFrame (with pandas, and as arrays when it is missing)."""

import sys

import numpy as np
import pytest

import tunnelvis
from conftest import ONERA, cli_error, run_cli
from test_volume import NX, NY, NZ, plume


def sequence(n=3):
    """n frames of a plume drifting along i (C order, shape (nz, ny, nx))."""
    base = plume(nx=NX + 2 * n)
    return [np.ascontiguousarray(base[:, :, 2 * f : 2 * f + NX]) for f in range(n)]


def cli_movie(tmp_path, frames, name, flags):
    files = []
    for n, frame in enumerate(frames):
        path = tmp_path / f"frame{n}.raw"
        frame.tofile(path)
        files.append(path)
    out = tmp_path / name
    run_cli("animate", *files, "--dims", f"{NX},{NY},{NZ}", *flags, "-o", out)
    return out.read_bytes()


@pytest.mark.parametrize(
    "name,flags,keywords",
    [
        ("m.gif", [], {}),
        ("m.gif", ["--fps", "7", "--label", "frame", "--rotate", "20,10"], {"fps": 7, "label": "frame", "rotate": (20, 10)}),
        ("m.png", ["--label", "time", "--zoom", "2"], {"label": "time", "zoom": 2}),
        ("m.tek", ["--runlength", "rows"], {"runlength": "rows"}),
        ("m.gif", ["--palette", "viridis", "--colorbar", "--title", "plume"],
         {"palette": "viridis", "colorbar": True, "title": "plume"}),
        ("m.png", ["--palette", "diverging"], {"palette": "diverging"}),
        ("m.tek", ["--palette", "viridis", "--title", "t"], {"palette": "viridis", "title": "t"}),
        ("m.tek", ["--label", "frame"], {"label": "frame"}),
    ],
)
def test_animate_is_the_clis_movie(tmp_path, name, flags, keywords):
    frames = sequence()
    expected = cli_movie(tmp_path, frames, name, flags)
    out = tmp_path / f"py-{name}"
    assert tunnelvis.animate(frames, out, **keywords) is None
    assert out.read_bytes() == expected
    kind = {"gif": "gif", "png": "apng", "tek": "tek"}[name.rsplit(".", 1)[1]]
    assert tunnelvis.animate(iter(frames), kind=kind, **keywords) == expected


def test_a_4d_array_is_its_frames_along_the_first_axis(tmp_path):
    frames = sequence()
    stacked = np.stack(frames)
    assert tunnelvis.animate(stacked) == tunnelvis.animate(frames)
    # each frame of a C-ordered 4-D array is read in place
    assert tunnelvis._borrowed_address(stacked[1]) == stacked[1].__array_interface__["data"][0]


def test_animate_refuses_what_the_cli_refuses(tmp_path):
    frames = sequence(2)
    files = []
    for n, f in enumerate(frames):
        files.append(tmp_path / f"f{n}.raw")
        f.tofile(files[-1])
    dims = ["--dims", f"{NX},{NY},{NZ}"]
    for flags, keywords, name in (
        (["--exposure", "auto"], {"exposure": "auto"}, "m.gif"),
        (["--fps", "0"], {"fps": 0}, "m.gif"),
    ):
        expected = cli_error("animate", *files, *dims, *flags, "-o", tmp_path / name)
        with pytest.raises(tunnelvis.TunnelvisError) as e:
            tunnelvis.animate(frames, tmp_path / name, **keywords)
        assert str(e.value) == expected, flags
        assert not (tmp_path / name).exists()
    with pytest.raises(tunnelvis.TunnelvisError, match="no frames"):
        tunnelvis.animate([])
    with pytest.raises(tunnelvis.TunnelvisError, match="numbered PNG"):
        tunnelvis.animate(frames, tmp_path / "f%04d.png")


def test_animate_progress(capsys):
    seen = []
    tunnelvis.animate(iter(sequence(2)), progress=lambda done, total: seen.append((done, total)))
    assert seen == [(1, None), (2, None)]
    tunnelvis.animate(sequence(2), progress=True)
    assert capsys.readouterr().err.splitlines() == ["frame 1/2", "frame 2/2"]


def test_read_taps_as_a_dataframe_and_without_pandas(monkeypatch):
    pandas = pytest.importorskip("pandas")
    x, y, cp = tunnelvis.read_taps(ONERA, z="cp", filter=["surface=upper"])
    frame = tunnelvis.read_taps(ONERA, z="cp", filter=["surface=upper"], as_frame=True)
    assert isinstance(frame, pandas.DataFrame)
    assert list(frame.columns) == ["x", "y", "cp"]
    assert np.array_equal(frame["cp"].to_numpy(), cp) and np.array_equal(frame["x"].to_numpy(), x)
    # a DataFrame draws the picture of its arrays, its columns naming the axes
    assert (
        tunnelvis.contour(frame, levels=8).png_bytes()
        == tunnelvis.contour((x, y, cp), levels=8, names=("x", "y", "cp")).png_bytes()
    )
    monkeypatch.setitem(sys.modules, "pandas", None)  # pandas missing: import fails
    arrays = tunnelvis.read_taps(ONERA, z="cp", filter=["surface=upper"], as_frame="auto")
    assert isinstance(arrays, tuple) and np.array_equal(arrays[2], cp)
    with pytest.raises(ImportError, match="pip install pandas"):
        tunnelvis.read_taps(ONERA, z="cp", as_frame=True)
