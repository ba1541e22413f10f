"""Type stubs of `tunnelvis` (the API is documented in docs/python.md)."""

from os import PathLike
from typing import Any, Callable, Dict, Iterable, List, Literal, Optional, Sequence, Tuple, Union

from . import tek as tek

import numpy as np
import numpy.typing as npt

__version__: str

_Path = Union[str, PathLike[str]]
_Floats = npt.ArrayLike
_Names = Tuple[str, str, str]
_Method = Literal["akima1978", "akima1996", "rbf"]
_Palette = Literal["diverging", "viridis", "grey"]

class TunnelvisError(ValueError):
    """An input tunnelvis rejects, with the CLI's message."""

class Grid:
    """values[j, i] is the value at (x[i], y[j]); NaN = no value."""

    def __init__(
        self,
        x: npt.NDArray[np.float64],
        y: npt.NDArray[np.float64],
        values: npt.NDArray[np.float64],
        names: _Names = ("x", "y", "z"),
    ) -> None: ...
    @property
    def x(self) -> npt.NDArray[np.float64]: ...
    @property
    def y(self) -> npt.NDArray[np.float64]: ...
    @property
    def values(self) -> npt.NDArray[np.float64]: ...
    @property
    def names(self) -> _Names: ...
    @property
    def shape(self) -> Tuple[int, int]: ...

class Picture:
    """A picture with the CLI's outputs: PNG pixels and bytes, .tek and .svg bytes."""

    @property
    def width(self) -> int: ...
    @property
    def height(self) -> int: ...
    def to_numpy(self) -> npt.NDArray[np.uint8]:
        """H × W × 3 uint8 (the CLI's .png pixels)."""
    def png_bytes(self) -> bytes: ...
    def tek_bytes(self) -> bytes: ...
    def svg_bytes(self) -> bytes: ...
    def save(self, path: _Path) -> None:
        """Write .png, .svg or .tek by the extension (atomically)."""
    def _repr_png_(self) -> bytes: ...
    @property
    def summary(self) -> Optional[str]:
        """The line `tunnelvis volume` prints after its render (volume pictures only)."""

_Source = Union[Grid, Tuple[_Floats, _Floats, _Floats]]
_Planform = Optional[Tuple[_Floats, _Floats, _Floats]]

def read_taps(
    path: _Path,
    x: str = "x",
    y: str = "y",
    z: str = "z",
    filter: Sequence[str] = (),
    as_frame: Union[bool, Literal["auto"]] = False,
) -> Any:
    """(x, y, z) float64 arrays; a pandas DataFrame with as_frame=True (or "auto" with pandas)."""
def read_grid(path: _Path, x: str = "x", y: str = "y") -> Grid: ...
def grid(
    x: _Floats,
    y: _Floats,
    z: _Floats,
    *,
    nx: int = 41,
    ny: int = 41,
    method: _Method = "akima1978",
    xrange: Optional[Tuple[float, float]] = None,
    yrange: Optional[Tuple[float, float]] = None,
    extrapolate: bool = False,
    limit: bool = False,
    ncp: int = ...,
    merge_duplicates: bool = False,
    names: _Names = ("x", "y", "z"),
) -> Grid: ...
def refine(
    grid: Grid, factor: int = 8, fx: Optional[int] = None, fy: Optional[int] = None
) -> Grid: ...
def contour(
    source: _Source,
    *,
    levels: int = 16,
    levels_at: Optional[Sequence[float]] = None,
    palette: _Palette = "diverging",
    range: Optional[Tuple[float, float]] = None,
    size: Optional[Tuple[int, int]] = None,
    isolines: bool = False,
    isoline_labels: bool = False,
    taps: bool = False,
    planform: _Planform = None,
    title: Optional[str] = None,
    map_only: bool = False,
    svg_cells: bool = False,
    row_encoding: Literal["auto", "raster", "runlength"] = "auto",
    factor: Optional[int] = None,
    nx: int = 41,
    ny: int = 41,
    method: _Method = "akima1978",
    xrange: Optional[Tuple[float, float]] = None,
    yrange: Optional[Tuple[float, float]] = None,
    extrapolate: bool = False,
    limit: bool = False,
    ncp: int = ...,
    merge_duplicates: bool = False,
    names: _Names = ("x", "y", "z"),
) -> Picture: ...
def mesh(
    source: _Source,
    *,
    azimuth: float = 30.0,
    elevation: float = 25.0,
    exaggerate: float = 1.0,
    perspective: Optional[float] = None,
    lines: Literal["hardware", "software"] = "hardware",
    size: Tuple[int, int] = (1280, 1024),
    negate: bool = False,
    planform: _Planform = None,
    axes: bool = False,
    color_by: Optional[Literal["z"]] = None,
    palette: _Palette = "viridis",
    color_coordinates: Literal["percent", "machine"] = "percent",
    factor: Optional[int] = None,
    nx: int = 41,
    ny: int = 41,
    method: _Method = "akima1978",
    xrange: Optional[Tuple[float, float]] = None,
    yrange: Optional[Tuple[float, float]] = None,
    extrapolate: bool = False,
    limit: bool = False,
    ncp: int = ...,
    merge_duplicates: bool = False,
    names: _Names = ("x", "y", "z"),
) -> Picture: ...

def read_volume(
    path: _Path,
    dims: Optional[Tuple[int, int, int]] = None,
    type: Literal["f32", "float32", "u8", "uint8", "u16", "uint16"] = "f32",
    endian: Literal["little", "big"] = "little",
    array: Optional[str] = None,
    resample: Optional[Tuple[int, int, int]] = None,
    outside: Literal["empty", "solid"] = "empty",
    q: Optional[_Path] = None,
    block: Optional[int] = None,
) -> Tuple[npt.NDArray[np.float32], Dict[str, Any]]:
    """One array of a volume file as stored, shape (nz, ny, nx), and its lattice
    (name, dims, origin, spacing)."""

def read_plot3d(xyz: _Path, q: Optional[_Path] = None) -> List[Dict[str, Any]]:
    """The blocks of a PLOT3D grid (x, y, z, iblank of shape (nk, nj, ni)) and of its
    solution (q of shape (nq, nk, nj, ni), mach, alpha, reynolds, time)."""

def send(
    data: bytes,
    port: str,
    baud: int = 9600,
    flow: Literal["xonxoff", "rtscts", "none"] = "xonxoff",
    data_bits: int = 8,
    parity: Literal["none", "even", "odd"] = "none",
    stop_bits: int = 1,
    pace: bool = False,
    timeout: float = 30.0,
    strict: bool = False,
) -> Dict[str, float]:
    """Write a .tek stream to a serial port as `tunnelvis send` does; the delivery report."""

_Samples = Union[npt.NDArray[np.float32], npt.NDArray[np.uint8], npt.NDArray[np.uint16]]
_Vector = Tuple[float, float, float]

def volume(
    density: _Samples,
    obstacle: Optional[_Samples] = None,
    *,
    rotate: Optional[Union[Tuple[float, float], Tuple[float, float, float]]] = None,
    view_dir: Optional[_Vector] = None,
    light: Optional[_Vector] = None,
    phase: Optional[Literal["isotropic", "hg"]] = None,
    g: Optional[float] = None,
    method: Literal["auto", "exact", "nearest", "shear-warp"] = "auto",
    spacing: Optional[_Vector] = None,
    ray_spacing: float = 1.0,
    oversample: int = 1,
    normals: Optional[Literal["smooth", "facets"]] = None,
    window: Optional[Union[Tuple[float, float], Literal["auto"]]] = None,
    exposure: Optional[Literal["auto"]] = None,
    upsample: int = 1,
    palette: Optional[_Palette] = None,
    colorbar: bool = False,
    title: Optional[str] = None,
    zoom: int = 3,
    bits: Literal[8, 16] = 8,
    screen: bool = False,
    runlength: Literal["report", "rows", "auto"] = "report",
    color_coordinates: Literal["percent", "machine"] = "percent",
    placement: Literal["centre", "lower-left"] = "centre",
    view_axis: Optional[Literal["x", "y", "z", "-x", "-y", "-z"]] = None,
    orientation: Literal["rows", "xy"] = "rows",
    alpha: float = 0.005,
    approx: float = 1.0,
    density_scale: Optional[float] = None,
    intensity: float = 255.0,
    fractional_planes: bool = False,
    return_attenuation: bool = False,
    facets: Literal["t", "s"] = "t",
    sigma: float = 0.35,
    w1: float = 1.0,
    w2: Optional[float] = None,
    cutoff_degrees: float = 90.0,
    obstacle_light: Literal["transmitted", "source"] = "transmitted",
    sentinel: Optional[float] = None,
    clamp_negative: bool = False,
    solid_value: Optional[float] = None,
    obstacle_threshold: Optional[float] = None,
    pack: int = 1,
    progress: Union[None, bool, Callable[[int, int], Any]] = None,
) -> Picture:
    """The picture `tunnelvis volume` renders from the same samples (docs/python.md)."""

def animate(
    frames: Union[Iterable[_Samples], npt.NDArray[Any]],
    path: Optional[_Path] = None,
    *,
    kind: Optional[Literal["gif", "apng", "tek"]] = None,
    fps: int = 16,
    label: Optional[Literal["time", "frame"]] = None,
    progress: Union[bool, Callable[[int, Optional[int]], Any]] = False,
    **options: Any,
) -> Optional[bytes]:
    """The movie `tunnelvis animate` writes from the same frames; bytes without a path."""
