"""The 4100-series protocol: decode a stream, list it, or show what a 4115B would display.

The same decoder, transcript and emulator as ``tunnelvis transcript`` and ``tunnelvis view``.
``data`` is the stream's bytes (``bytes``, ``bytearray`` or a ``Picture``'s ``tek_bytes()``).
Streams are read as the terminal reads them (the lenient grammar) unless ``strict=True``.
"""

from . import _tunnelvis as _native

__all__ = ["decode", "transcript", "view"]


def decode(data, strict=False):
    return _native.tek_decode(bytes(data), strict=strict)


def transcript(data, offsets=False, max_values=None, strict=False):
    return _native.tek_transcript(bytes(data), offsets=offsets, max_values=max_values, strict=strict)


def view(data, strict=False, dialog=None):
    return _native.tek_view(bytes(data), strict=strict, dialog=dialog)


decode.__doc__ = _native.tek_decode.__doc__
transcript.__doc__ = _native.tek_transcript.__doc__
view.__doc__ = _native.tek_view.__doc__
