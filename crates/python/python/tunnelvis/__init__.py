"""tunnelvis from Python: numpy arrays in, grids and pictures out.

The same library functions the ``tunnelvis`` CLI calls, so grid values, PNG pixels and ``.tek``
bytes are the CLI's for the same input. Keyword arguments are named like the CLI's flags.
Reference: ``docs/python.md``.
"""

import numpy as _np

from . import _tunnelvis as _native
from ._tunnelvis import (
    Grid,
    Picture,
    TunnelvisError,
    __version__,
    read_grid,
    read_plot3d,
    read_taps,
    read_volume,
    refine,
    send,
)
from . import tek

__all__ = [
    "Grid",
    "Picture",
    "TunnelvisError",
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
]


def _float64(values, what):
    """A 1-D float64 array of ``values`` (a copy only when the dtype or layout needs one)."""
    array = _np.asarray(values, dtype=_np.float64)
    if array.ndim != 1:
        raise TunnelvisError(f"{what}: expected a 1-D array, got shape {array.shape}")
    return array


def _taps(x, y, z):
    return _float64(x, "x"), _float64(y, "y"), _float64(z, "z")


def _source(source):
    if isinstance(source, Grid):
        return source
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


def contour(source, *, planform=None, **options):
    return _native.contour(_source(source), planform=_planform(planform), **options)


def mesh(source, *, planform=None, **options):
    return _native.mesh(_source(source), planform=_planform(planform), **options)


grid.__doc__ = _native.grid.__doc__
contour.__doc__ = _native.contour.__doc__
mesh.__doc__ = _native.mesh.__doc__
