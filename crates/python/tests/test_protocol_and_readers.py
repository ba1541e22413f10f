"""tunnelvis.tek (decode, transcript, view), send, read_volume and read_plot3d against the CLI
and against independent readings of the files (numpy, Pillow, a pty)."""

import os
import subprocess
import threading
import tty
import warnings

import numpy as np
import pytest

import tunnelvis
from conftest import FIXTURES, ONERA, cli_error, cli_path, decode_png, run_cli

REAL = FIXTURES / "emulator" / "real"
STREAMS = [
    REAL / "gnuplot-tek410x.tek",  # 4100-series commands
    REAL / "gnuplot-tek40xx.tek",  # a 4010/4014 program: text on the graphics
    REAL / "plotutils-graph.tek",
    FIXTURES / "protocol" / "gnuplot" / "full.tek",
]
PNG_HEADER = b"\x89PNG\r\n\x1a\n\0\0\0\rIHDR"
KITCHEN = FIXTURES / "data" / "kitchen.vtk"
COMBUSTOR = FIXTURES / "data" / "combustor"


def cli_stdout(*args):
    done = subprocess.run([cli_path(), *map(str, args)], capture_output=True, check=True)
    return done.stdout


@pytest.fixture(scope="module")
def contour_tek():
    taps = tunnelvis.read_taps(ONERA, z="cp", filter=["surface=upper"])
    return tunnelvis.contour(taps, levels=8, size=(320, 240)).tek_bytes()


@pytest.mark.parametrize("path", STREAMS, ids=lambda p: p.name)
def test_transcript_is_the_clis(path):
    data = path.read_bytes()
    assert tunnelvis.tek.transcript(data) == cli_stdout("transcript", path).decode()
    assert tunnelvis.tek.transcript(data, offsets=True, max_values=3) == cli_stdout(
        "transcript", path, "--offsets", "--max-values", "3"
    ).decode()


@pytest.mark.parametrize("path", STREAMS, ids=lambda p: p.name)
def test_decode_lists_every_command_with_its_bytes(path):
    data = path.read_bytes()
    items = tunnelvis.tek.decode(data)
    lines = tunnelvis.tek.transcript(data).splitlines()
    assert len(items) == len(lines) > 0
    end = 0
    for item, line in zip(items, lines):
        if item["name"] == "WARNING":
            assert line.startswith("!! WARNING")
            continue
        assert item["offset"] >= end, item
        end = item["offset"] + item["length"]
        assert item["bytes"] == data[item["offset"] : end]
        assert line.rstrip() == f"{item['letters']:2} {item['text']}".rstrip()


def test_decode_round_trips_a_picture(contour_tek):
    items = tunnelvis.tek.decode(contour_tek, strict=True)
    names = [i["name"] for i in items]
    assert "WARNING" not in names
    assert b"".join(i["bytes"] for i in items) == contour_tek
    assert {"SET LINE INDEX", "ENTER VECTOR MODE", "VECTOR ADDRESS"} <= set(names), set(names)


def test_strict_decode_names_the_offset(contour_tek):
    bad = contour_tek[:40] + b"\xc1" + contour_tek[40:]
    with pytest.raises(tunnelvis.TunnelvisError, match=r"byte offset \d+"):
        tunnelvis.tek.decode(bad, strict=True)
    lenient = tunnelvis.tek.decode(bad)
    assert any(i["name"] == "WARNING" for i in lenient)


@pytest.mark.parametrize("path", STREAMS, ids=lambda p: p.name)
def test_view_is_the_clis_screen(path, tmp_path):
    out = tmp_path / "screen.png"
    run_cli("view", path, "-o", out, "--quiet")
    picture = tunnelvis.tek.view(path.read_bytes())
    assert (picture.width, picture.height) == (1280, 1024)
    assert picture.png_bytes() == out.read_bytes()
    assert np.array_equal(picture.to_numpy(), decode_png(out.read_bytes()))


def test_view_dialog_choice_is_the_clis(tmp_path):
    path = REAL / "gnuplot-tek40xx.tek"
    for flag, dialog in (("--dialog", True), ("--no-dialog", False)):
        out = tmp_path / f"{dialog}.png"
        run_cli("view", path, "-o", out, "--quiet", flag)
        assert tunnelvis.tek.view(path.read_bytes(), dialog=dialog).png_bytes() == out.read_bytes()
    on = tunnelvis.tek.view(path.read_bytes(), dialog=True).to_numpy()
    off = tunnelvis.tek.view(path.read_bytes(), dialog=False).to_numpy()
    assert not np.array_equal(on, off)


def test_view_draws_a_contour_stream(contour_tek):
    screen = tunnelvis.tek.view(contour_tek).to_numpy()
    assert screen.shape == (1024, 1280, 3)
    assert len(np.unique(screen.reshape(-1, 3), axis=0)) > 8


def test_screen_saves_as_png_and_tek_but_not_svg(tmp_path, contour_tek):
    picture = tunnelvis.tek.view(contour_tek)
    picture.save(tmp_path / "s.tek")
    assert (tmp_path / "s.tek").read_bytes() == contour_tek
    picture.save(tmp_path / "s.png")
    assert (tmp_path / "s.png").read_bytes() == picture.png_bytes()
    with pytest.raises(tunnelvis.TunnelvisError, match="no vector form"):
        picture.save(tmp_path / "s.svg")
    assert not (tmp_path / "s.svg").exists()


def test_strict_view_refuses_like_the_cli(tmp_path, contour_tek):
    bad = tmp_path / "bad.tek"
    bad.write_bytes(contour_tek[:40] + b"\xc1" + contour_tek[40:])
    message = cli_error("view", bad, "-o", tmp_path / "x.png", "--strict")
    with pytest.raises(tunnelvis.TunnelvisError) as raised:
        tunnelvis.tek.view(bad.read_bytes(), strict=True)
    # the same cause after the name of the input
    assert str(raised.value).split("): ", 1)[1] == message.split("): ", 1)[1]


def test_send_delivers_every_byte_through_a_pty(contour_tek):
    master, slave = os.openpty()
    port = os.ttyname(slave)
    received = bytearray()

    def read():
        while len(received) < len(contour_tek):
            try:
                chunk = os.read(master, 65536)
            except OSError:
                return
            if not chunk:
                return
            received.extend(chunk)

    reader = threading.Thread(target=read, daemon=True)
    reader.start()
    tty.setraw(slave)
    report = tunnelvis.send(contour_tek, port=port, baud=38400, timeout=10)
    reader.join(10)
    os.close(slave)
    os.close(master)
    assert bytes(received) == contour_tek
    assert report["delivered"] == len(contour_tek)
    assert report["xoff_pauses"] == 0


def test_send_errors(contour_tek, tmp_path):
    with pytest.raises(OSError, match="/nonexistent/port"):
        tunnelvis.send(contour_tek, port="/nonexistent/port")
    with pytest.raises(tunnelvis.TunnelvisError, match="flow="):
        tunnelvis.send(contour_tek, port="/dev/null", flow="sometimes")
    with pytest.raises(tunnelvis.TunnelvisError, match="timeout="):
        tunnelvis.send(contour_tek, port="/dev/null", timeout=0)
    with pytest.raises(tunnelvis.TunnelvisError, match="strict=True"):
        tunnelvis.send(PNG_HEADER, port="/dev/null", strict=True)
    # without strict: a warning, then the port's error
    with warnings.catch_warnings(record=True) as caught, pytest.raises(OSError):
        warnings.simplefilter("always")
        tunnelvis.send(PNG_HEADER, port="/nonexistent/port")
    assert any("byte offset" in str(w.message) for w in caught)


def test_read_volume_raw_axis_order(tmp_path):
    nx, ny, nz = 5, 4, 3
    flat = np.arange(nx * ny * nz, dtype="<f4")
    path = tmp_path / "v.raw"
    flat.tofile(path)
    values, meta = tunnelvis.read_volume(path, dims=(nx, ny, nz))
    assert values.shape == (nz, ny, nx) and values.dtype == np.float32
    i, j, k = 3, 2, 1
    assert values[k, j, i] == flat[i + nx * (j + ny * k)]
    assert meta == {"name": "v", "dims": (nx, ny, nz), "origin": (0.0, 0.0, 0.0), "spacing": (1.0, 1.0, 1.0)}
    (flat.astype(">u2")).tofile(tmp_path / "b.raw")
    big, _ = tunnelvis.read_volume(tmp_path / "b.raw", dims=(nx, ny, nz), type="u16", endian="big")
    assert np.array_equal(big.ravel(), flat)


def test_read_volume_is_what_convert_writes(tmp_path):
    for source, extra in (
        (KITCHEN, ["--array", "c1", "--resample", "28,24,17"]),
        (FIXTURES / "data" / "hydrogen.vti", []),
        (COMBUSTOR / "combxyz.bin", ["--q", COMBUSTOR / "combq.bin", "--resample", "30,20,16"]),
    ):
        out = tmp_path / f"{source.stem}.raw"
        run_cli("convert", source, "-o", out, *extra)
        header = dict(
            line.split(": ", 1)
            for line in (tmp_path / f"{source.stem}.nhdr").read_text().splitlines()
            if ": " in line
        )
        nx, ny, nz = map(int, header["sizes"].split())
        kwargs = {"array": "c1", "resample": (28, 24, 17)} if source == KITCHEN else {}
        if source.parent == COMBUSTOR:
            kwargs = {"q": COMBUSTOR / "combq.bin", "resample": (30, 20, 16)}
        values, meta = tunnelvis.read_volume(source, **kwargs)
        assert meta["dims"] == (nx, ny, nz)
        expected = np.fromfile(out, dtype="<f4").reshape(nz, ny, nx)
        assert np.array_equal(values, expected, equal_nan=True), source


def test_read_volume_errors(tmp_path):
    with pytest.raises(tunnelvis.TunnelvisError, match="--dims"):
        tunnelvis.read_volume(tmp_path / "nothing.raw")
    short = tmp_path / "short.raw"
    short.write_bytes(b"\0" * 10)
    with pytest.raises((tunnelvis.TunnelvisError, OSError), match="short.raw"):
        tunnelvis.read_volume(short, dims=(4, 4, 4))
    with pytest.raises(tunnelvis.TunnelvisError, match="type="):
        tunnelvis.read_volume(short, dims=(1, 1, 1), type="f64")


def test_read_plot3d_matches_an_independent_reading():
    xyz, q = COMBUSTOR / "combxyz.bin", COMBUSTOR / "combq.bin"
    (block,) = tunnelvis.read_plot3d(xyz, q=q)
    ni, nj, nk = block["dims"]
    assert (ni, nj, nk) == (57, 33, 25)
    # whole-file binary, big-endian: 3 int32 dims, then x, y, z as float32
    raw = np.fromfile(xyz, dtype=">i4", count=3)
    assert tuple(raw) == (ni, nj, nk)
    coords = np.fromfile(xyz, dtype=">f4", offset=12).reshape(3, nk, nj, ni)
    for axis, name in enumerate("xyz"):
        assert block[name].shape == (nk, nj, ni)
        assert np.array_equal(block[name], coords[axis].astype(np.float64))
    assert block["iblank"] is None
    # the solution: dims, then mach, alpha, re, time, then 5 arrays
    header = np.fromfile(q, dtype=">f4", offset=12, count=4)
    assert block["mach"] == pytest.approx(float(header[0]))
    qs = np.fromfile(q, dtype=">f4", offset=28).reshape(5, nk, nj, ni)
    assert block["q"].shape == (5, nk, nj, ni)
    assert np.array_equal(block["q"], qs.astype(np.float64))
    assert 0.19 < block["q"][0].min() < block["q"][0].max() < 0.72


def test_read_plot3d_refuses_mismatched_files(tmp_path):
    with pytest.raises(tunnelvis.TunnelvisError, match="kitchen.vtk"):
        tunnelvis.read_plot3d(KITCHEN)
