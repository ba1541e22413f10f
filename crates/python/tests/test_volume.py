"""volume(): the CLI's picture of the same samples, byte for byte (PNG and .tek), for every
sample type and memory order, without a copy of the array; errors with the CLI's messages."""

import threading
import time

import numpy as np
import pytest

import tunnelvis
from conftest import FIXTURES, cli_error, run_cli

KITCHEN = FIXTURES / "data" / "kitchen.vtk"
NX, NY, NZ = 28, 22, 18


def plume(nx=NX, ny=NY, nz=NZ):
    """A smooth plume of densities 0…2.5 along k with a solid sphere (+∞), as a C-ordered
    array of shape (nz, ny, nx): a[k, j, i]."""
    k, j, i = np.meshgrid(np.arange(nz), np.arange(ny), np.arange(nx), indexing="ij")
    r2 = ((i - nx * 0.4) / nx) ** 2 + ((j - ny * 0.5) / ny) ** 2
    d = (2.5 * np.exp(-r2 * 12.0) * (0.4 + k / nz)).astype(np.float32)
    solid = ((i - nx * 0.6) ** 2 + (j - ny * 0.5) ** 2 + (k - nz * 0.5) ** 2) < (nz * 0.2) ** 2
    d[solid] = np.inf
    return d


def cli_outputs(tmp_path, raw, dims, flags, extensions=("png", "tek")):
    """The CLI's outputs of `raw` (a file of samples, i fastest) with `flags`."""
    outputs = {}
    for ext in extensions:
        out = tmp_path / f"cli.{ext}"
        run_cli("volume", raw, "--dims", ",".join(map(str, dims)), *flags, "-o", out)
        outputs[ext] = out.read_bytes()
    return outputs


def assert_cli_picture(tmp_path, array, flags, keywords, sample_flags=(), extensions=("png", "tek")):
    """volume(array, **keywords) equals `tunnelvis volume` of the array's bytes with flags."""
    raw = tmp_path / "volume.raw"
    np.ascontiguousarray(array).tofile(raw)
    nz, ny, nx = np.ascontiguousarray(array).shape
    expected = cli_outputs(tmp_path, raw, (nx, ny, nz), [*sample_flags, *flags], extensions)
    picture = tunnelvis.volume(array, **keywords)
    if "png" in expected:
        assert picture.png_bytes() == expected["png"]
    if "tek" in expected:
        assert picture.tek_bytes() == expected["tek"]
    return picture


OPTION_SETS = [
    ([], {}),
    (["--rotate", "30,20", "--method", "exact"], {"rotate": (30, 20), "method": "exact"}),
    (["--rotate", "25,-10,5"], {"rotate": (25, -10, 5)}),
    (["--view-dir", "1,0.5,2", "--method", "shear-warp"], {"view_dir": (1, 0.5, 2), "method": "shear-warp"}),
    (["--light", "1,1,1", "--phase", "hg", "--g", "0.3"], {"light": (1, 1, 1), "phase": "hg", "g": 0.3}),
    (["--normals", "smooth"], {"normals": "smooth"}),
    (["--view-axis", "-x", "--orientation", "xy"], {"view_axis": "-x", "orientation": "xy"}),
    (["--window", "0.2:2", "--palette", "viridis", "--colorbar", "--title", "plume"],
     {"window": (0.2, 2), "palette": "viridis", "colorbar": True, "title": "plume"}),
    (["--window", "auto", "--exposure", "auto"], {"window": "auto", "exposure": "auto"}),
    (["--upsample", "2", "--zoom", "2"], {"upsample": 2, "zoom": 2}),
    (["--fractional-planes", "--return-attenuation", "--alpha", "0.02", "--density-scale", "3"],
     {"fractional_planes": True, "return_attenuation": True, "alpha": 0.02, "density_scale": 3}),
    (["--pack", "2", "--facets", "s", "--obstacle-light", "source"],
     {"pack": 2, "facets": "s", "obstacle_light": "source"}),
    (["--runlength", "auto", "--color-coordinates", "machine", "--placement", "lower-left"],
     {"runlength": "auto", "color_coordinates": "machine", "placement": "lower-left"}),
    (["--spacing", "1,1.5,2", "--ray-spacing", "0.75"], {"spacing": (1, 1.5, 2), "ray_spacing": 0.75}),
]


@pytest.mark.parametrize("flags,keywords", OPTION_SETS, ids=lambda v: " ".join(v) if isinstance(v, list) else None)
def test_volume_is_the_clis_picture(tmp_path, flags, keywords):
    assert_cli_picture(tmp_path, plume(), flags, keywords)


def test_16_bit_and_screen_pngs_are_the_clis(tmp_path):
    assert_cli_picture(tmp_path, plume(), ["--bits", "16"], {"bits": 16}, extensions=("png",))
    assert_cli_picture(tmp_path, plume(), ["--screen"], {"screen": True}, extensions=("png",))


def test_every_sample_type_and_byte_order_is_the_clis(tmp_path):
    d = plume()
    finite = np.where(np.isfinite(d), d, 0)
    u8 = np.where(np.isfinite(d), np.minimum(finite * 40, 254), 255).astype(np.uint8)
    assert_cli_picture(tmp_path, u8, ["--sentinel", "255", "--density-scale", "0.05"],
                       {"sentinel": 255, "density_scale": 0.05}, ["--type", "u8"])
    u16 = np.where(np.isfinite(d), finite * 1000, 65535).astype(np.uint16)
    assert_cli_picture(tmp_path, u16, ["--sentinel", "65535", "--density-scale", "0.002"],
                       {"sentinel": 65535, "density_scale": 0.002}, ["--type", "u16"])
    big = d.astype(">f4")
    assert big.dtype.byteorder == ">"
    raw = tmp_path / "big.raw"
    big.tofile(raw)
    expected = cli_outputs(tmp_path, raw, (NX, NY, NZ), ["--endian", "big"])
    picture = tunnelvis.volume(big)
    assert picture.png_bytes() == expected["png"]
    assert picture.tek_bytes() == expected["tek"]


def test_fortran_order_is_the_same_lattice(tmp_path):
    c = plume()
    fortran = np.asfortranarray(c.transpose(2, 1, 0))  # a[i, j, k]
    assert fortran.flags.f_contiguous and not fortran.flags.c_contiguous
    assert fortran[3, 4, 5] == c[5, 4, 3]
    assert tunnelvis.volume(fortran).png_bytes() == tunnelvis.volume(c).png_bytes()
    assert_cli_picture(tmp_path, c, ["--rotate", "20,15"], {"rotate": (20, 15)})
    assert tunnelvis.volume(fortran, rotate=(20, 15)).png_bytes() == tunnelvis.volume(c, rotate=(20, 15)).png_bytes()


def test_contiguous_arrays_are_not_copied():
    c = plume()
    address = c.__array_interface__["data"][0]
    assert tunnelvis._borrowed_address(c) == address
    fortran = np.asfortranarray(c.transpose(2, 1, 0))
    assert tunnelvis._borrowed_address(fortran) == fortran.__array_interface__["data"][0]
    u8 = np.zeros((4, 5, 6), np.uint8)
    assert tunnelvis._borrowed_address(u8) == u8.__array_interface__["data"][0]
    # a strided view is not contiguous: it is copied (and renders as its copy)
    strided = plume(nx=2 * NX)[:, :, ::2]
    assert tunnelvis._borrowed_address(strided) != strided.__array_interface__["data"][0]
    copy = np.ascontiguousarray(strided)
    assert tunnelvis.volume(strided).png_bytes() == tunnelvis.volume(copy).png_bytes()


def test_the_obstacle_mask_is_the_clis(tmp_path):
    d = plume()
    d[~np.isfinite(d)] = 0
    mask = np.zeros(d.shape, np.uint8)
    mask[4:10, 5:15, 8:20] = 7
    np.ascontiguousarray(mask).tofile(tmp_path / "mask.raw")
    raw = tmp_path / "volume.raw"
    d.tofile(raw)
    expected = cli_outputs(tmp_path, raw, (NX, NY, NZ), ["--obstacle", tmp_path / "mask.raw"])
    picture = tunnelvis.volume(d, mask)
    assert picture.png_bytes() == expected["png"]
    assert picture.tek_bytes() == expected["tek"]
    assert picture.png_bytes() != tunnelvis.volume(d).png_bytes()
    # a Fortran-ordered mask is the same mask
    fortran_mask = np.asfortranarray(mask.transpose(2, 1, 0))
    assert tunnelvis.volume(d, fortran_mask).png_bytes() == expected["png"]
    run_cli("volume", raw, "--dims", f"{NX},{NY},{NZ}", "--obstacle", tmp_path / "mask.raw",
            "--solid-value", "7", "--obstacle-threshold", "2.4", "-o", tmp_path / "b.png")
    picture = tunnelvis.volume(d, mask, solid_value=7, obstacle_threshold=2.4)
    assert picture.png_bytes() == (tmp_path / "b.png").read_bytes()
    with pytest.raises(tunnelvis.TunnelvisError, match="mask"):
        tunnelvis.volume(d, mask[:, :, :-1])


def test_cfd_lattices_render_as_the_cli_renders_their_files(tmp_path):
    """Real data: the kitchen's c1 concentration and its solid mask (the VTK file's vpor = 0)
    as arrays render as `volume kitchen.vtk --array c1 --obstacle-array vpor --solid-value 0`
    with the kitchen's readings; hydrogen.vti as read by read_volume renders as its file."""
    kitchen = FIXTURES / "data"
    c1 = np.fromfile(kitchen / "kitchen_c1_28x24x17_f32le.raw", "<f4").reshape(17, 24, 28)
    solid = np.fromfile(kitchen / "kitchen_solid_vpor0_28x24x17_u8.raw", np.uint8).reshape(17, 24, 28)
    model = ["--clamp-negative", "--density-scale", "60", "--fractional-planes",
             "--view-axis=-x", "--orientation", "xy", "--zoom", "4"]
    out = tmp_path / "kitchen.png"
    run_cli("volume", KITCHEN, "--array", "c1", "--obstacle-array", "vpor", "--solid-value", "0",
            *model, "-o", out)
    picture = tunnelvis.volume(c1, solid, clamp_negative=True, density_scale=60,
                               fractional_planes=True, view_axis="-x", orientation="xy", zoom=4)
    assert picture.png_bytes() == out.read_bytes()
    assert picture.summary.startswith("volume 28×24×17: ")
    run_cli("volume", KITCHEN, "--array", "c1", "--obstacle-array", "vpor", "--solid-value", "0",
            *[f for f in model if f != "--view-axis=-x"], "--rotate", "30,20", "--light", "1,1,0.5",
            "-o", out)
    lit = tunnelvis.volume(c1, solid, clamp_negative=True, density_scale=60, fractional_planes=True,
                           orientation="xy", zoom=4, rotate=(30, 20), light=(1, 1, 0.5))
    assert lit.png_bytes() == out.read_bytes()

    values, lattice = tunnelvis.read_volume(FIXTURES / "data" / "hydrogen.vti")
    run_cli("volume", FIXTURES / "data" / "hydrogen.vti", "--rotate", "30,20", "--exposure", "auto", "-o", out)
    picture = tunnelvis.volume(values, rotate=(30, 20), exposure="auto")
    assert picture.png_bytes() == out.read_bytes()
    assert picture.summary.startswith("volume {}×{}×{}:".format(*lattice["dims"]))


def test_to_numpy_is_the_pngs_pixels(tmp_path):
    from PIL import Image
    import io

    for keywords in ({}, {"palette": "viridis", "title": "t"}):
        picture = tunnelvis.volume(plume(), **keywords)
        with Image.open(io.BytesIO(picture.png_bytes())) as image:
            pixels = np.asarray(image.convert("RGB"))
        assert np.array_equal(picture.to_numpy(), pixels)
        assert picture.to_numpy().shape == (picture.height, picture.width, 3)
    with pytest.raises(tunnelvis.TunnelvisError, match="no vector form"):
        picture.save(tmp_path / "v.svg")
    picture.save(tmp_path / "v.tek")
    assert (tmp_path / "v.tek").read_bytes() == picture.tek_bytes()


def test_errors_carry_the_clis_messages(tmp_path):
    d = plume()
    d[5, 4, 3] = np.nan
    raw = tmp_path / "nan.raw"
    d.tofile(raw)
    expected = cli_error("volume", raw, "--dims", f"{NX},{NY},{NZ}", "-o", tmp_path / "x.png")
    with pytest.raises(tunnelvis.TunnelvisError) as e:
        tunnelvis.volume(d)
    assert str(e.value) == expected.replace(str(raw), "<array>")
    plume().tofile(raw)
    for flags, keywords in (
        (["--alpha", "2"], {"alpha": 2}),
        (["--zoom", "60"], {"zoom": 60, "screen": True}),
        (["--g", "0.5"], {"g": 0.5}),
        (["--title", "t", "--bits", "16"], {"title": "t", "bits": 16}),
    ):
        screen = ["--screen"] if keywords.get("screen") else []
        expected = cli_error("volume", raw, "--dims", f"{NX},{NY},{NZ}", *flags, *screen, "-o", tmp_path / "x.png")
        with pytest.raises(tunnelvis.TunnelvisError) as e:
            tunnelvis.volume(plume(), **keywords)
        assert str(e.value) == expected, flags
    with pytest.raises(tunnelvis.TunnelvisError, match="3-D"):
        tunnelvis.volume(np.zeros((4, 4), np.float32))
    with pytest.raises(TypeError, match="float32, uint8 or uint16"):
        tunnelvis.volume(np.zeros((4, 4, 4)))
    with pytest.raises(tunnelvis.TunnelvisError, match="zoom"):
        tunnelvis.volume(plume(), zoom=0)
    with pytest.raises(tunnelvis.TunnelvisError, match="bits"):
        tunnelvis.volume(plume(), bits=16).tek_bytes()


def test_progress_reports_the_planes_and_the_gil_is_released(capsys):
    seen = []
    tunnelvis.volume(plume(), progress=lambda done, total: seen.append((done, total)))
    assert seen[0] == (0, NZ) and seen[-1] == (NZ, NZ), seen
    assert [d for d, _ in seen] == sorted(d for d, _ in seen)
    tunnelvis.volume(plume(), progress=True)
    assert f"{NZ}/{NZ} planes" in capsys.readouterr().err
    tunnelvis.volume(plume())
    assert capsys.readouterr().err == ""

    big = plume(nx=160, ny=160, nz=160)
    ticks = []
    done = threading.Event()

    def count():
        while not done.is_set():
            ticks.append(time.perf_counter())
            time.sleep(0.001)

    counter = threading.Thread(target=count)
    counter.start()
    start = time.perf_counter()
    tunnelvis.volume(big, rotate=(30, 20), method="exact")
    end = time.perf_counter()
    done.set()
    counter.join()
    during = [t for t in ticks if start < t < end]
    # the other thread ran while the render held no GIL (it ticks every millisecond)
    assert len(during) >= min(5, int((end - start) * 100)), (len(during), end - start)
