"""tunnelvis from Python: numpy arrays in, grids and pictures out.

The same library functions the ``tunnelvis`` CLI calls, so grid values, PNG pixels and ``.tek``
bytes are the CLI's for the same input. Keyword arguments are named like the CLI's flags.
Reference: ``docs/python.md``.
"""

import os as _os
import sys as _sys

import numpy as _np

from . import _tunnelvis as _native
from ._tunnelvis import (
    Grid,
    Picture,
    TunnelvisError,
    __version__,
    read_grid,
    read_plot3d,
    read_volume,
    refine,
    send,
)
from . import tek

__all__ = [
    "Grid",
    "Picture",
    "TunnelvisError",
    "animate",
    "contour",
    "grid",
    "mesh",
    "read_grid",
    "read_plot3d",
    "read_taps",
    "read_volume",
    "refine",
    "send",
    "tek",
    "volume",
]


def _float64(values, what):
    """A 1-D float64 array of ``values`` (a copy only when the dtype or layout needs one)."""
    array = _np.asarray(values, dtype=_np.float64)
    if array.ndim != 1:
        raise TunnelvisError(f"{what}: expected a 1-D array, got shape {array.shape}")
    return array


def _taps(x, y, z):
    return _float64(x, "x"), _float64(y, "y"), _float64(z, "z")


def read_taps(path, x="x", y="y", z="z", filter=(), as_frame=False):
    """The taps of a CSV/TSV/whitespace or Tecplot ASCII file, as ``tunnelvis grid`` reads them.

    Columns ``x``, ``y`` and ``z`` by name, rows in file order after the CLI's filters
    (``"surface=upper"``, ``"zone<=4"``, …; all must hold). Returns three float64 arrays
    ``(x, y, z)``; with ``as_frame=True`` a pandas DataFrame with those three columns (named
    as in the file; ImportError without pandas), with ``as_frame="auto"`` a DataFrame when
    pandas is installed and the arrays otherwise. ``contour()`` and ``mesh()`` take either.
    """
    arrays = _native.read_taps(path, x=x, y=y, z=z, filter=list(filter))
    if as_frame is False:
        return arrays
    if as_frame not in (True, "auto"):
        raise TunnelvisError(f'as_frame={as_frame!r}: expected False, True or "auto"')
    try:
        import pandas
    except ImportError:
        if as_frame == "auto":
            return arrays
        raise ImportError(
            "read_taps(as_frame=True) needs pandas (pip install pandas); "
            "as_frame=False returns numpy arrays"
        ) from None
    return pandas.DataFrame(dict(zip((x, y, z), arrays)))


def _is_frame(source):
    return hasattr(source, "columns") and hasattr(source, "to_numpy")


def _source(source):
    if isinstance(source, Grid):
        return source
    if _is_frame(source):
        if len(source.columns) != 3:
            raise TunnelvisError(
                f"a taps DataFrame has three columns x, y, z; this one has {list(source.columns)}"
            )
        return _taps(*(source[c].to_numpy() for c in source.columns))
    try:
        x, y, z = source
    except (TypeError, ValueError):
        raise TypeError(
            "expected a tunnelvis.Grid or taps (x, y, z) as three 1-D arrays"
        ) from None
    return _taps(x, y, z)


def _planform(planform):
    if planform is None:
        return None
    x_planform, y_span, local_chord = planform
    return (
        _float64(x_planform, "x_planform"),
        _float64(y_span, "y_span"),
        _float64(local_chord, "local_chord"),
    )


def grid(x, y, z, **options):
    return _native.grid(*_taps(x, y, z), **options)


def _frame_names(source, options):
    """A taps DataFrame's column names as the ``names`` of its picture (unless given)."""
    if _is_frame(source) and "names" not in options and len(source.columns) == 3:
        options = dict(options, names=tuple(str(c) for c in source.columns))
    return options


def contour(source, *, planform=None, **options):
    options = _frame_names(source, options)
    return _native.contour(_source(source), planform=_planform(planform), **options)


def mesh(source, *, planform=None, **options):
    options = _frame_names(source, options)
    return _native.mesh(_source(source), planform=_planform(planform), **options)


_SAMPLE_TYPES = {"float32": "f32", "uint8": "u8", "uint16": "u16"}


def _lattice(array, what):
    """A 3-D array as the native code reads it, without a copy when it is contiguous.

    Returns its memory as a flat uint8 view, its lattice (nx, ny, nz) with i fastest in memory,
    its sample type and its byte order. A C-ordered array of shape (nz, ny, nx) is a[k, j, i];
    a Fortran-ordered array of shape (nx, ny, nz) is a[i, j, k]: the same bytes. Any other
    layout is copied into C order first (shape (nz, ny, nx)).
    """
    a = _np.asarray(array)
    if a.ndim != 3:
        raise TunnelvisError(f"{what}: expected a 3-D array, got shape {a.shape}")
    sample = _SAMPLE_TYPES.get(a.dtype.name)
    if sample is None:
        raise TypeError(
            f"{what}: expected float32, uint8 or uint16 samples, got {a.dtype} "
            "(convert with .astype(numpy.float32))"
        )
    if a.flags.c_contiguous:
        nz, ny, nx = a.shape
    elif a.flags.f_contiguous:
        nx, ny, nz = a.shape
    else:
        a = _np.ascontiguousarray(a)
        nz, ny, nx = a.shape
    order = a.dtype.byteorder
    big = order == ">" or (order == "=" and _sys.byteorder == "big")
    flat = a.ravel(order="K").view(_np.uint8)
    return flat, (nx, ny, nz), sample, "big" if big else "little"


def volume(density, obstacle=None, **options):
    return _native.volume(
        _lattice(density, "density"),
        None if obstacle is None else _lattice(obstacle, "obstacle"),
        **options,
    )


def _borrowed_address(density):
    """The address of the memory volume(density) renders from (tests: no copy is made)."""
    return _native._borrowed_address(_lattice(density, "density"))


_MOVIE_NAMES = {"gif": "movie.gif", "apng": "movie.png", "tek": "movie.tek"}


def _write_atomic(path, data):
    """Write ``data`` to ``path`` through a temporary file beside it and a rename, as the CLI
    writes its outputs: a failed write leaves no partial file and keeps an existing one."""
    path = _os.fspath(path)
    folder = _os.path.dirname(path) or "."
    tmp = _os.path.join(folder, f".{_os.path.basename(path)}.{_os.getpid()}.{id(data):x}.tmp")
    # created as open(2) creates files (0666 less the umask), as the CLI's are
    fd = _os.open(tmp, _os.O_WRONLY | _os.O_CREAT | _os.O_EXCL, 0o666)
    try:
        with _os.fdopen(fd, "wb") as f:
            f.write(data)
            f.flush()
            _os.fsync(f.fileno())
        _os.replace(tmp, path)
    except BaseException:
        try:
            _os.unlink(tmp)
        except OSError:
            pass
        raise


def animate(frames, path=None, *, kind=None, fps=16, label=None, progress=False, **options):
    """A movie of volume pictures, as ``tunnelvis animate`` writes it (report Ch. 5.3).

    ``frames``: an iterable of 3-D arrays (each taken as ``volume()`` takes its array, without
    a copy when contiguous), or a 4-D array whose first axis is time. Every frame is rendered
    by ``volume(frame, **options)`` with the same keywords (``rotate``, ``light``, ``zoom``,
    ``density_scale``, …) and encoded as the CLI encodes it, so the movie equals
    ``tunnelvis animate`` of raw files holding the same frames, byte for byte.

    ``path``: the movie file, by extension — ``.gif`` (256 grey levels, loops forever; the
    delays of frame n are round(100·(n+1)/fps) − round(100·n/fps) centiseconds), ``.png`` (an
    APNG) or ``.tek`` (each frame's 4115 stream beginning with PAGE); written atomically, and
    ``None`` is returned. Without ``path`` the movie's bytes are returned, of ``kind`` ``"gif"``
    (default), ``"apng"`` or ``"tek"``.

    ``fps``: frames per second (the report's 16). ``label``: ``"frame"`` (``frame N/TOTAL``) or
    ``"time"`` (``t = N/FPS s``) in each frame's corner: burnt into a GIF/APNG frame, a panel
    and graphic text on a ``.tek`` page, as the CLI's (a generator is listed first for
    ``"frame"``, to know its total). ``progress``: ``True`` prints ``frame N`` lines
    on ``sys.stderr``; a callable is called with ``(frames_done, total)`` (``total`` is
    ``None`` for an iterable without a length).

    ``palette``, ``colorbar`` and ``title`` colour and annotate every frame as the CLI's do. As
    in the CLI, ``window="auto"`` and ``exposure="auto"`` (values chosen per picture) are
    refused.
    """
    if fps < 1:
        raise TunnelvisError("--fps must be at least 1")
    if path is not None and kind is not None:
        raise TunnelvisError("give the movie's path or its kind, not both")
    if path is not None:
        name = _os.fspath(path)
    else:
        name = _MOVIE_NAMES.get(kind or "gif")
        if name is None:
            raise TunnelvisError(f'kind={kind!r}: expected "gif", "apng" or "tek"')
    tek_movie = str(name).lower().endswith(".tek")
    if label not in (None, "time", "frame"):
        raise TunnelvisError(f'label={label!r}: expected "time", "frame" or None')
    if options.get("window") == "auto" or options.get("exposure") is not None:
        raise TunnelvisError(
            "--window auto and --exposure auto choose their values per picture, so the frames of "
            "a movie would each differ: run `tunnelvis volume` on one frame with them and give "
            "the values it prints (--window LO:HI --density-scale S) to animate"
        )
    if options.get("screen"):
        raise TunnelvisError(
            "--screen applies to .png output (a .tek stream always paints the whole screen)"
            if tek_movie
            else "--screen applies to frame PNGs (frames/%04d.png), not to a GIF or APNG movie"
        )
    if label == "frame" and not hasattr(frames, "__len__"):
        frames = list(frames)
    total = len(frames) if hasattr(frames, "__len__") else None
    parts = []
    for n, frame in enumerate(frames):
        picture = volume(frame, **options)
        caption = None
        if label == "frame":
            caption = f"frame {n + 1}/{total}"
        elif label == "time":
            caption = f"t = {n / fps:.2f} s"
        parts.append(_native._movie_part(picture, n, fps, name, caption))
        if callable(progress):
            progress(n + 1, total)
        elif progress:
            print(f"frame {n + 1}/{total if total is not None else '?'}", file=_sys.stderr, flush=True)
    if not parts:
        raise TunnelvisError("no frames: give an iterable of 3-D arrays (or a 4-D array)")
    movie = _native._movie_join(name, parts)
    if path is None:
        return movie
    _write_atomic(path, movie)
    return None


volume.__doc__ = _native.volume.__doc__
grid.__doc__ = _native.grid.__doc__
contour.__doc__ = _native.contour.__doc__
mesh.__doc__ = _native.mesh.__doc__
