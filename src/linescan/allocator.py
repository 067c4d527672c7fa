"""The C heap of a process that plays many control steps: kept, not handed back each step.

A control step of a batch of matches makes and frees a few megabytes of numpy temporaries (the
rays, the pixel network's columns, the physics' arrays). With glibc's defaults, freeing them
shrinks the heap back to the system and the next step grows it again, so every step pays for
fresh pages: about a tenth of a match's time went to the kernel (``benchmarks/allocator.py``
measures it). :func:`keep_heap` asks glibc to keep a pad of free heap instead. The commands that
play (the CLI and the worker processes of :func:`linescan.play.match.map_in_workers`) call it; a
library that only imports linescan leaves its host's allocator alone. Elsewhere than glibc (macOS,
Windows, musl) it does nothing.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import sys

__all__ = ["HEAP_PAD", "keep_heap"]

#: Bytes of free heap glibc keeps at the top of the heap (``M_TOP_PAD``): more than one control
#: step of the largest default batch makes and frees.
HEAP_PAD = 64 * 1024 * 1024
#: glibc's ``mallopt`` parameter number of the top pad (malloc.h).
_M_TOP_PAD = -2


def keep_heap(pad: int = HEAP_PAD) -> bool:
    """Ask the C allocator to keep ``pad`` bytes of free heap rather than return them.

    Parameters
    ----------
    pad : int
        Bytes (``mallopt(M_TOP_PAD, pad)``).

    Returns
    -------
    bool
        Whether the allocator took it (False off glibc).
    """
    if not sys.platform.startswith("linux"):
        return False
    name = ctypes.util.find_library("c")
    if name is None:
        return False
    try:
        libc = ctypes.CDLL(name)
        mallopt = libc.mallopt
    except (OSError, AttributeError):  # not glibc (musl has no mallopt)
        return False
    mallopt.argtypes = [ctypes.c_int, ctypes.c_int]
    mallopt.restype = ctypes.c_int
    return bool(mallopt(_M_TOP_PAD, int(pad)))
