"""Membership functions of the fuzzy expert systems (the paper's Figure 9, whose drawing is lost).

Small, stateless functions: a value (scalar or any array shape) and shape parameters in, degrees
of membership on [0, 1] out, broadcasting like numpy. The three terms SMALL, MEDIUM and BIG of a
variable on ``[0, Max]`` form a Ruspini partition (they sum to 1 everywhere):

- SMALL: 1 at 0, falling linearly to 0 at ``Max / 2`` (a left shoulder: 1 below 0);
- MEDIUM: a triangle rising from 0 at 0 to 1 at ``Max / 2`` and back to 0 at ``Max``;
- BIG: 0 up to ``Max / 2``, rising linearly to 1 at ``Max`` (a right shoulder: 1 beyond Max).

Logic operators are those of the paper's Takagi-Sugeno systems: AND = min, OR = max,
NOT = 1 - x.
"""

from __future__ import annotations

import functools
import itertools
import math

import numpy as np

from linescan.errors import InputError

__all__ = [
    "fuzzy_and",
    "fuzzy_not",
    "fuzzy_or",
    "left_shoulder",
    "right_shoulder",
    "small_medium_big",
    "triangle",
]


def _check_order(*points: float) -> None:
    values = [float(p) for p in points]
    if not all(math.isfinite(v) for v in values):
        raise InputError(f"membership breakpoints must be finite; got {values}")
    if any(b <= a for a, b in itertools.pairwise(values)):
        raise InputError(f"membership breakpoints must increase strictly; got {values}")


def _unit(value: np.ndarray) -> np.ndarray:
    """Clip to [0, 1] (``np.clip`` is several times slower on the small arrays of one frame)."""
    return np.minimum(np.maximum(value, 0.0), 1.0)


def left_shoulder(x: np.ndarray | float, a: float, b: float) -> np.ndarray:
    """Falling ramp: 1 for ``x <= a``, 0 for ``x >= b``, linear between.

    Parameters
    ----------
    x : array_like of float, any shape
        Values of the variable.
    a, b : float
        Breakpoints, ``a < b``.

    Returns
    -------
    numpy.ndarray of float, shape of ``x``
        Degrees of membership on [0, 1].
    """
    _check_order(a, b)
    return _unit((b - np.asarray(x, dtype=float)) / (b - a))


def right_shoulder(x: np.ndarray | float, a: float, b: float) -> np.ndarray:
    """Rising ramp: 0 for ``x <= a``, 1 for ``x >= b``, linear between.

    Parameters
    ----------
    x : array_like of float, any shape
        Values of the variable.
    a, b : float
        Breakpoints, ``a < b``.

    Returns
    -------
    numpy.ndarray of float, shape of ``x``
        Degrees of membership on [0, 1].
    """
    _check_order(a, b)
    return _unit((np.asarray(x, dtype=float) - a) / (b - a))


def triangle(x: np.ndarray | float, a: float, b: float, c: float) -> np.ndarray:
    """Triangle: 0 outside ``(a, c)``, 1 at ``b``, linear between.

    Parameters
    ----------
    x : array_like of float, any shape
        Values of the variable.
    a, b, c : float
        Feet and peak, ``a < b < c``.

    Returns
    -------
    numpy.ndarray of float, shape of ``x``
        Degrees of membership on [0, 1].
    """
    _check_order(a, b, c)
    x = np.asarray(x, dtype=float)
    rising = (x - a) / (b - a)
    falling = (c - x) / (c - b)
    return _unit(np.minimum(rising, falling))


def small_medium_big(
    x: np.ndarray | float, max_value: float
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The three terms of a variable on ``[0, max_value]`` (see the module docstring).

    Parameters
    ----------
    x : array_like of float, any shape
        Values of the variable (a region's mean or standard deviation).
    max_value : float
        The paper's ``Max`` (or ``M``) of the variable, > 0.

    Returns
    -------
    small, medium, big : numpy.ndarray of float, each the shape of ``x``
        Degrees of membership; they sum to 1 at every ``x``.
    """
    if not (math.isfinite(max_value) and max_value > 0):
        raise InputError(f"max_value must be a positive number; got {max_value!r}")
    half = 0.5 * max_value
    return (
        left_shoulder(x, 0.0, half),
        triangle(x, 0.0, half, max_value),
        right_shoulder(x, half, max_value),
    )


def fuzzy_and(*degrees: np.ndarray) -> np.ndarray:
    """Fuzzy AND of degrees of membership: the minimum (broadcast)."""
    return functools.reduce(np.minimum, degrees)


def fuzzy_or(*degrees: np.ndarray) -> np.ndarray:
    """Fuzzy OR of degrees of membership: the maximum (broadcast)."""
    return functools.reduce(np.maximum, degrees)


def fuzzy_not(degree: np.ndarray) -> np.ndarray:
    """Fuzzy NOT of a degree of membership: ``1 - x``."""
    return 1.0 - np.asarray(degree, dtype=float)
