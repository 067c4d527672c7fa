"""The one place that imports numba: compiled kernels where it is installed, numpy otherwise.

numba is a declared dependency, but every kernel has a numpy twin with the same results, so that
the package still works (slower) on a platform without a numba wheel.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

try:
    import numba
except ImportError:  # pragma: no cover - exercised only where numba is missing
    numba = None

__all__ = ["HAVE_NUMBA", "jit"]

#: Whether the compiled kernels are available.
HAVE_NUMBA = numba is not None


def jit(function: Callable[..., Any]) -> Callable[..., Any]:
    """Compile ``function`` with ``numba.njit(cache=True, nogil=True)``; unchanged without numba.

    Callers use a compiled kernel only when :data:`HAVE_NUMBA` is true.
    """
    if numba is None:  # pragma: no cover
        return function
    return numba.njit(cache=True, nogil=True)(function)
