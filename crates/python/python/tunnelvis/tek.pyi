"""Type stubs of `tunnelvis.tek`."""

from typing import Any, Dict, List, Optional, Union

from . import Picture

_Bytes = Union[bytes, bytearray, memoryview]

def decode(data: _Bytes, strict: bool = False) -> List[Dict[str, Any]]:
    """The commands: offset, length, letters, name, text, bytes (lenient warnings as
    name "WARNING")."""

def transcript(
    data: _Bytes, offsets: bool = False, max_values: Optional[int] = None, strict: bool = False
) -> str:
    """`tunnelvis transcript`'s listing."""

def view(data: _Bytes, strict: bool = False, dialog: Optional[bool] = None) -> Picture:
    """The 4115B's screen after the stream (`tunnelvis view`'s PNG)."""
