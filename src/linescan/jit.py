"""The one place that imports numba, and the one place a kernel's backend is chosen.

Each computation of the hot path (the edge and peak rule, the region statistics, the fuzzy rules,
the neuro-fuzzy forward pass) is written once, as a loop kernel decorated with :func:`jit`.
Where numba is installed the kernel is compiled; where it is not, :func:`jit` returns the plain
Python function, which gives the same results, only slower. :func:`kernel` picks which of the
two runs from a recogniser's ``backend`` hyper-parameter. Vectorised numpy versions of the same
computations live in the tests, as independent oracles.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from linescan.errors import InputError

try:
    import numba
except ImportError:  # pragma: no cover - exercised only where numba is missing
    numba = None

__all__ = ["BACKENDS", "HAVE_NUMBA", "jit", "kernel", "resolve_backend"]

#: Whether the compiled kernels are available.
HAVE_NUMBA = numba is not None

#: Values of the ``backend`` keyword: ``"auto"`` (compiled where numba is installed),
#: ``"numba"`` (compiled, or an error without numba), ``"python"`` (the same kernel,
#: interpreted; slow, for debugging and for checking the compiled one).
BACKENDS = ("auto", "numba", "python")


def jit(function: Callable[..., Any] | None = None, *, inline: bool = False) -> Callable[..., Any]:
    """Compile ``function`` with ``numba.njit(cache=True, nogil=True)``; unchanged without numba.

    ``@jit(inline=True)`` marks a small helper that kernels call once a pixel or a region: numba
    then inlines it into them before optimising (about 2.5× faster for the fuzzy rules than a
    call), so that a rule can be written once and still run at the speed of straight-line code.
    """
    if function is None:
        return lambda f: jit(f, inline=inline)
    if numba is None:  # pragma: no cover
        return function
    return numba.njit(cache=True, nogil=True, inline="always" if inline else "never")(function)


def resolve_backend(backend: str) -> str:
    """The backend that will run: ``"auto"`` is ``"numba"`` where installed, else ``"python"``.

    Raises
    ------
    InputError
        On an unknown backend, or ``"numba"`` where numba is not installed.
    """
    if not isinstance(backend, str) or backend not in BACKENDS:
        raise InputError(f"backend must be one of {BACKENDS}; got {backend!r}")
    if backend == "auto":
        return "numba" if HAVE_NUMBA else "python"
    if backend == "numba" and not HAVE_NUMBA:
        raise InputError("backend 'numba' needs the numba package, which is not installed")
    return backend


def kernel(function: Callable[..., Any], backend: str) -> Callable[..., Any]:
    """``function`` (a :func:`jit` kernel) compiled or interpreted, as ``backend`` says."""
    if resolve_backend(backend) == "numba":
        return function
    # A numba dispatcher keeps the Python function it compiles as ``py_func``.
    return getattr(function, "py_func", function)
