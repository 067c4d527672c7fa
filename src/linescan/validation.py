"""Checks for arrays handed in by users: one clear :class:`~linescan.errors.InputError` each."""

from __future__ import annotations

import numpy as np

from linescan.errors import InputError
from linescan.labels import N_PIXELS, Label

__all__ = ["as_count", "as_labels", "as_number", "as_scanlines", "as_seed", "as_uint8_scanlines"]

_N_LABELS = len(Label)


def _check_shape(arr: np.ndarray, name: str) -> np.ndarray:
    if arr.ndim == 1:
        arr = arr[np.newaxis, :]
    if arr.ndim != 2 or arr.shape[1] != N_PIXELS:
        raise InputError(
            f"{name} must have shape ({N_PIXELS},) or (N, {N_PIXELS}); got shape {arr.shape}"
        )
    return arr


def as_scanlines(scanlines: object, name: str = "scanlines") -> np.ndarray:
    """Validate scanlines and return them as normalised floats.

    Parameters
    ----------
    scanlines : array_like, shape (64,) or (N, 64)
        Grey levels, either integers 0..255 (uint8 or any integer dtype) or floats in [0, 1].
        One frame is a batch of one.
    name : str
        What to call the argument in an error message.

    Returns
    -------
    numpy.ndarray of float64, shape (N, 64)
        Pixels on [0, 1] (integer input divided by 255).

    Raises
    ------
    InputError
        On a wrong shape, a non-numeric or boolean dtype, NaN or infinity, or values out of range.
    """
    arr = np.asarray(scanlines)
    if arr.dtype == bool or not (
        np.issubdtype(arr.dtype, np.integer) or np.issubdtype(arr.dtype, np.floating)
    ):
        raise InputError(f"{name} must be uint8 0-255 or float 0-1; got dtype {arr.dtype}")
    arr = _check_shape(arr, name)
    if np.issubdtype(arr.dtype, np.integer):
        if arr.dtype != np.uint8 and arr.size and (arr.min() < 0 or arr.max() > 255):
            raise InputError(
                f"{name} as integers must lie in 0..255; got values {arr.min()}..{arr.max()}"
            )
        return np.divide(arr, 255.0, dtype=np.float64)
    arr = arr.astype(np.float64, copy=False)
    if not np.all(np.isfinite(arr)):
        bad = int(np.argwhere(~np.isfinite(arr))[0, 0])
        raise InputError(f"{name} contain NaN or infinity (first in frame {bad})")
    if arr.size and (arr.min() < 0.0 or arr.max() > 1.0):
        raise InputError(
            f"{name} as floats must lie in [0, 1]; got values {arr.min():.4g}..{arr.max():.4g}"
            " (integer grey levels should be passed as an integer array)"
        )
    return arr


def as_uint8_scanlines(scanlines: object, name: str = "scanlines") -> np.ndarray:
    """Validate scanlines and return them as grey levels, uint8 of shape (N, 64)."""
    arr = np.asarray(scanlines)
    if arr.dtype == np.uint8:
        return _check_shape(arr, name)
    return np.rint(as_scanlines(arr, name) * 255.0).astype(np.uint8)


def as_labels(labels: object, n_frames: int | None = None, name: str = "labels") -> np.ndarray:
    """Validate per-pixel label codes.

    Parameters
    ----------
    labels : array_like of int, shape (64,) or (N, 64)
        Codes of :class:`~linescan.labels.Label` (0..3).
    n_frames : int, optional
        The number of frames the labels must match.
    name : str
        What to call the argument in an error message.

    Returns
    -------
    numpy.ndarray of int8, shape (N, 64)

    Raises
    ------
    InputError
        On a wrong shape or dtype, a frame count that disagrees, or an unknown label code.
    """
    arr = np.asarray(labels)
    if arr.dtype == bool or not np.issubdtype(arr.dtype, np.integer):
        if (
            np.issubdtype(arr.dtype, np.floating)
            and np.all(np.isfinite(arr))
            and np.all(arr == np.round(arr))
        ):
            arr = arr.astype(np.int64)
        else:
            raise InputError(f"{name} must be integer label codes 0..3; got dtype {arr.dtype}")
    arr = _check_shape(arr, name)
    if n_frames is not None and arr.shape[0] != n_frames:
        raise InputError(f"{name} has {arr.shape[0]} frames but the scanlines have {n_frames}")
    bad = (arr < 0) | (arr >= _N_LABELS)
    if np.any(bad):
        row, col = np.argwhere(bad)[0]
        raise InputError(
            f"{name} hold unknown label code {arr[row, col]} (frame {row}, pixel {col});"
            " codes are WALL 0, BALL 1, GOAL 2, ROBOT 3"
        )
    return arr.astype(np.int8)


def as_number(
    value: object, name: str, *, minimum: float | None = None, strict: bool = False
) -> float:
    """Validate one finite real number (not a bool) and return it as a float.

    Parameters
    ----------
    value : object
        What was given.
    name : str
        What to call it in the message.
    minimum : float, optional
        The least value allowed (excluded with ``strict``).
    strict : bool
        Whether ``value`` must be strictly above ``minimum``.

    Raises
    ------
    InputError
        On a non-number, NaN, infinity, or a value below the minimum.
    """
    if isinstance(value, bool) or not isinstance(value, int | float | np.number):
        raise InputError(f"{name} must be a number; got {value!r}")
    number = float(value)
    if not np.isfinite(number):
        raise InputError(f"{name} must be finite; got {value!r}")
    if minimum is not None and (number <= minimum if strict else number < minimum):
        relation = ">" if strict else ">="
        raise InputError(f"{name} must be {relation} {minimum}; got {value!r}")
    return number


def as_seed(seed: object, name: str = "seed") -> int:
    """Validate a seed: an int ≥ 0 (a numpy integer too, not a bool).

    Raises
    ------
    InputError
        Naming ``name`` and the value.
    """
    if isinstance(seed, bool) or not isinstance(seed, int | np.integer) or seed < 0:
        raise InputError(f"{name} must be an integer ≥ 0; got {seed!r}")
    return int(seed)


def as_count(count: object, name: str, minimum: int = 0) -> int:
    """Validate a count of things: an int ≥ ``minimum`` (a numpy integer too, not a bool).

    Raises
    ------
    InputError
        Naming ``name`` and the value.
    """
    if isinstance(count, bool) or not isinstance(count, int | np.integer) or count < minimum:
        raise InputError(f"{name} must be an integer ≥ {minimum}; got {count!r}")
    return int(count)
