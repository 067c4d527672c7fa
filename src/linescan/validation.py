"""Checks for arrays handed in by users: one clear :class:`~linescan.errors.InputError` each."""

from __future__ import annotations

import os
from collections.abc import Iterable
from dataclasses import MISSING, dataclass, field, fields
from pathlib import Path
from typing import Any

import numpy as np

from linescan.cameras import LineCameraSpec, as_camera
from linescan.errors import InputError
from linescan.labels import Label
from linescan.limits import LIMITS, as_integer, is_integer, short_repr

__all__ = [
    "NON_NEGATIVE",
    "POSITIVE",
    "Check",
    "Count",
    "Instance",
    "Interval",
    "Number",
    "OneOf",
    "Seed",
    "as_array",
    "as_count",
    "as_duration",
    "as_generator",
    "as_labels",
    "as_number",
    "as_scanlines",
    "as_seed",
    "as_uint8_scanlines",
    "check_fields",
    "check_output",
    "checked",
    "first_unknown_label",
    "round_to_grey_levels",
]

_N_LABELS = len(Label)


def as_array(value: object, name: str, dtype: object = None) -> np.ndarray:
    """``numpy.asarray(value)``, with ragged or non-numeric nesting as an :class:`InputError`.

    Parameters
    ----------
    value : array_like
        What was given.
    name : str
        What to call it in the message.
    dtype : numpy dtype, optional
        Passed on to :func:`numpy.asarray`.

    Raises
    ------
    InputError
        When numpy cannot make one rectangular array of it (rows of different lengths, or
        values it cannot convert to ``dtype``).
    """
    try:
        return np.asarray(value, dtype=dtype)
    except (ValueError, TypeError, OverflowError) as exc:
        reason = str(exc).split(";")[0].split(". ")[0]
        raise InputError(f"{name} is not a rectangular array of numbers ({reason})") from None


def _check_shape(arr: np.ndarray, name: str, camera: LineCameraSpec) -> np.ndarray:
    if arr.ndim == 1:
        arr = arr[np.newaxis, :]
    n = camera.n_pixels
    if arr.ndim != 2 or arr.shape[1] != n:
        raise InputError(
            f"{name} must have shape ({n},) or (N, {n}) for camera {camera.describe()};"
            f" got shape {arr.shape}"
        )
    return arr


def as_scanlines(
    scanlines: object, name: str = "scanlines", camera: LineCameraSpec | None = None
) -> np.ndarray:
    """Validate scanlines and return them as normalised floats.

    Parameters
    ----------
    scanlines : array_like, shape (n_pixels,) or (N, n_pixels)
        Grey levels, either integers 0..max_level (uint8 or any integer dtype) or floats in
        [0, 1]. One frame is a batch of one.
    name : str
        What to call the argument in an error message.
    camera : LineCameraSpec, optional
        The camera that took them (:func:`linescan.cameras.as_camera`; default the K213: 64
        pixels, levels 0..255).

    Returns
    -------
    numpy.ndarray of float64, shape (N, n_pixels)
        Pixels on [0, 1] (integer input divided by ``camera.max_level``). Floats are read as
        the nearest grey level (:func:`round_to_grey_levels`): ``k / max_level`` exactly, the
        value the integer level ``k`` gives, so that the labels do not depend on how the grey
        levels were written down (float16, float32, or ``level * (1 / 255)``).

    Raises
    ------
    InputError
        On a wrong shape, a non-numeric or boolean dtype, NaN or infinity, or values out of range.
    """
    camera = as_camera(camera)
    top = camera.max_level
    arr = as_array(scanlines, name)
    if arr.dtype == bool or not (
        np.issubdtype(arr.dtype, np.integer) or np.issubdtype(arr.dtype, np.floating)
    ):
        raise InputError(f"{name} must be integers 0-{top} or floats 0-1; got dtype {arr.dtype}")
    arr = _check_shape(arr, name, camera)
    if np.issubdtype(arr.dtype, np.integer):
        if (arr.dtype != np.uint8 or top < 255) and arr.size and (arr.min() < 0 or arr.max() > top):
            raise InputError(
                f"{name} as integers must lie in 0..{top}; got values {arr.min()}..{arr.max()}"
            )
        return np.divide(arr, float(top), dtype=np.float64)
    arr = arr.astype(np.float64, copy=False)
    if not np.all(np.isfinite(arr)):
        bad = int(np.argwhere(~np.isfinite(arr))[0, 0])
        raise InputError(f"{name} contain NaN or infinity (first in frame {bad})")
    if arr.size and (arr.min() < 0.0 or arr.max() > 1.0):
        raise InputError(
            f"{name} as floats must lie in [0, 1]; got values {arr.min():.4g}..{arr.max():.4g}"
            " (integer grey levels should be passed as an integer array)"
        )
    return round_to_grey_levels(arr, top)


def round_to_grey_levels(pixels: np.ndarray, max_level: int) -> np.ndarray:
    """Float pixels on [0, 1] put on the nearest grey level ``k / max_level``.

    A camera gives integer levels, and the paper's thresholds sit exactly on them (0.4 is
    102/255), so a float that is a level but for its rounding (float16 or float32 of
    ``level / 255``, or ``level * (1 / 255)``) would land on either side of a threshold.
    Each pixel becomes ``rint(pixel · max_level) / max_level`` (a value halfway between two
    levels goes to the even one), which is what the integer level gives, bit for bit.

    Parameters
    ----------
    pixels : numpy.ndarray of float64
        Finite values on [0, 1], any shape.
    max_level : int
        The camera's top grey level (255 on the K213).

    Returns
    -------
    numpy.ndarray of float64
        The same shape.
    """
    return np.divide(np.rint(pixels * max_level), float(max_level))


def as_uint8_scanlines(
    scanlines: object, name: str = "scanlines", camera: LineCameraSpec | None = None
) -> np.ndarray:
    """Validate scanlines and return them as grey levels, uint8 of shape (N, n_pixels).

    ``camera`` is as for :func:`as_scanlines` (default the K213).
    """
    camera = as_camera(camera)
    arr = as_array(scanlines, name)
    if arr.dtype == np.uint8 and camera.max_level == 255:
        return _check_shape(arr, name, camera)
    return np.rint(as_scanlines(arr, name, camera) * camera.max_level).astype(np.uint8)


def as_labels(
    labels: object,
    n_frames: int | None = None,
    name: str = "labels",
    camera: LineCameraSpec | None = None,
) -> np.ndarray:
    """Validate per-pixel label codes.

    Parameters
    ----------
    labels : array_like of int, shape (n_pixels,) or (N, n_pixels)
        Codes of :class:`~linescan.labels.Label` (0..3).
    n_frames : int, optional
        The number of frames the labels must match.
    name : str
        What to call the argument in an error message.
    camera : LineCameraSpec, optional
        The camera whose pixels they label (default the K213: 64 pixels).

    Returns
    -------
    numpy.ndarray of int8, shape (N, n_pixels)

    Raises
    ------
    InputError
        On a wrong shape or dtype, a frame count that disagrees, or an unknown label code.
    """
    arr = as_array(labels, name)
    if arr.dtype == bool or not np.issubdtype(arr.dtype, np.integer):
        if (
            np.issubdtype(arr.dtype, np.floating)
            and np.all(np.isfinite(arr))
            and np.all(arr == np.round(arr))
        ):
            arr = arr.astype(np.int64)
        else:
            raise InputError(f"{name} must be integer label codes 0..3; got dtype {arr.dtype}")
    arr = _check_shape(arr, name, as_camera(camera))
    if n_frames is not None and arr.shape[0] != n_frames:
        raise InputError(f"{name} has {arr.shape[0]} frames but the scanlines have {n_frames}")
    unknown = first_unknown_label(arr)
    if unknown is not None:
        row, col = unknown
        raise InputError(
            f"{name} hold unknown label code {arr[row, col]} (frame {row}, pixel {col});"
            " codes are WALL 0, BALL 1, GOAL 2, ROBOT 3"
        )
    return arr.astype(np.int8)


def first_unknown_label(labels: np.ndarray) -> tuple[int, int] | None:
    """(frame, pixel) of the first code that is no :class:`~linescan.labels.Label`, or None.

    Parameters
    ----------
    labels : numpy.ndarray of int, shape (N, n_pixels)
    """
    bad = (labels < 0) | (labels >= _N_LABELS)
    if not bad.any():
        return None
    row, col = np.argwhere(bad)[0]
    return int(row), int(col)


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


def as_duration(value: object, name: str, maximum: float | None = None) -> float:
    """Validate a duration: a finite number of seconds in ``(0, maximum]``, as a float.

    Parameters
    ----------
    value : object
        What was given.
    name : str
        What to call it in the message (the option, ``--duration``).
    maximum : float, optional
        The longest allowed (default ``LIMITS.max_duration``, an hour).

    Raises
    ------
    InputError
        On a non-number, NaN, infinity, a duration of 0 or less, or one above ``maximum``,
        naming ``name`` and the bound.
    """
    maximum = LIMITS.max_duration if maximum is None else maximum
    seconds = as_number(value, name, minimum=0.0, strict=True)
    if seconds > maximum:
        raise InputError(
            f"{name} must be at most {maximum:g} seconds (linescan.limits.LIMITS);"
            f" got {short_repr(value)}"
        )
    return seconds


def as_seed(seed: object, name: str = "seed") -> int:
    """Validate a seed: an int in 0..``LIMITS.max_seed`` (a numpy integer too, not a bool).

    Raises
    ------
    InputError
        Naming ``name`` and the value.
    """
    return as_integer(seed, name, 0, LIMITS.max_seed)


def as_generator(rng: object, name: str = "rng") -> tuple[np.random.Generator, int | None]:
    """The one meaning of a random-number argument: a Generator, a seed, or None for seed 0.

    None is seed 0 (not fresh entropy) so that a bare call is reproducible.

    Returns
    -------
    (numpy.random.Generator, int or None)
        The generator and the seed it was made from (None when a Generator was given).

    Raises
    ------
    InputError
        On anything else, naming ``name``.
    """
    if isinstance(rng, np.random.Generator):
        return rng, None
    seed = as_seed(0 if rng is None else rng, f"{name} (a numpy Generator, a seed or None)")
    return np.random.default_rng(seed), seed


def as_count(
    count: object,
    name: str,
    minimum: int = 0,
    maximum: int | None = None,
    *,
    limit: str | None = None,
) -> int:
    """Validate a count of things: an int in ``minimum..maximum`` (a numpy integer, not a bool).

    Parameters
    ----------
    count : object
        What was given.
    name : str
        What to call it in the message.
    minimum : int
        The least count allowed.
    maximum : int, optional
        The largest; by default the field ``limit`` of :data:`~linescan.limits.LIMITS`.
    limit : str, optional
        The field of ``LIMITS`` that is the largest count when ``maximum`` is not given, named
        in the message (default ``max_batch_frames``, the bound on anything allocated per item
        in one batch).

    Raises
    ------
    InputError
        Naming ``name`` and the value: ``"{name} must be at most {maximum}
        (linescan.limits.LIMITS.{limit}); got {count}"`` for one too large.
    """
    where = "linescan.limits.LIMITS"
    if maximum is None:
        limit = limit or "max_batch_frames"
        maximum = getattr(LIMITS, limit)
    if limit is not None:
        where += f".{limit}"
    if not is_integer(count) or count < minimum:
        raise InputError(f"{name} must be an integer ≥ {minimum}; got {short_repr(count)}")
    if count > maximum:
        raise InputError(f"{name} must be at most {maximum} ({where}); got {short_repr(count)}")
    return int(count)


def _same_file(a: Path, b: Path) -> bool:
    if a.resolve() == b.resolve():
        return True
    try:
        return os.path.samefile(a, b)
    except OSError:
        return False


def check_output(
    path: str | Path,
    option: str,
    suffixes: Iterable[str],
    inputs: Iterable[str | Path | None] = (),
) -> Path:
    """Check, before any work is done, that ``path`` can take what a command writes.

    Parameters
    ----------
    path : str or pathlib.Path
        The output file as the user named it.
    option : str
        The option that named it (``--out``), for the message.
    suffixes : iterable of str
        The extensions of what is written (``.npz``), lower case.
    inputs : iterable of path or None
        The command's input files (and outputs already checked); ``path`` must be none of them.

    Returns
    -------
    pathlib.Path

    Raises
    ------
    InputError
        On a wrong extension, an existing directory, a missing folder, or a path that is one of
        ``inputs`` (by resolved name or as the same file through a link).
    """
    path = Path(path)
    suffixes = tuple(suffixes)
    if path.suffix.lower() not in suffixes:
        raise InputError(f"{option} must end in {' or '.join(suffixes)}; got {path}")
    if path.is_dir():
        raise InputError(f"{option} {path} is a directory, not a file")
    if not path.parent.is_dir():
        raise InputError(f"cannot write {option} {path}: folder {path.parent} does not exist")
    for source in inputs:
        if source is not None and _same_file(path, Path(source)):
            raise InputError(f"{option} {path} is one of the command's inputs; it would be lost")
    return path


# --- Declared checks: what each field of a config may be, beside the field -----------------------


class Check:
    """What one field may be, declared beside the field; :func:`check_fields` runs them.

    A config dataclass declares each field's check where it declares the field (the way
    scikit-learn's ``_parameter_constraints`` sits beside an estimator's parameters)::

        cruise_speed: float = checked(0.6, Number(0, 1, meaning="a share of the top speed"))

    and its ``__post_init__`` calls ``check_fields(self)``: one validator and one wording for
    every config, instead of a chain of ``raise`` statements in each.
    """

    def __call__(self, value: object, name: str) -> None:
        """Raise :class:`InputError` naming ``name`` when ``value`` is not allowed."""
        raise NotImplementedError


@dataclass(frozen=True)
class Number(Check):
    """A finite real number (not a bool) in ``[low, high]``; ``above`` excludes ``low``."""

    low: float | None = None
    high: float | None = None
    above: bool = False
    meaning: str = ""

    def __call__(self, value: object, name: str) -> None:
        number = as_number(value, name, minimum=self.low, strict=self.above)
        if self.high is not None and number > self.high:
            why = f" ({self.meaning})" if self.meaning else ""
            raise InputError(f"{name} must be <= {self.high}{why}; got {value!r}")


#: The checks most numbers of a config declare: finite and >= 0, and finite and > 0.
NON_NEGATIVE = Number(0.0)
POSITIVE = Number(0.0, above=True)


@dataclass(frozen=True)
class Count(Check):
    """An integer (not a bool) in ``minimum..maximum`` (:func:`as_count`)."""

    minimum: int = 0
    maximum: int | None = None

    def __call__(self, value: object, name: str) -> None:
        as_count(value, name, minimum=self.minimum, maximum=self.maximum)


@dataclass(frozen=True)
class Seed(Check):
    """A seed (:func:`as_seed`)."""

    def __call__(self, value: object, name: str) -> None:
        as_seed(value, name)


@dataclass(frozen=True)
class OneOf(Check):
    """One of a few values (names on the command line)."""

    options: tuple[object, ...]

    def __call__(self, value: object, name: str) -> None:
        if value not in self.options:
            known = ", ".join(str(option) for option in self.options)
            raise InputError(f"{name} must be one of {known}; got {short_repr(value)}")


@dataclass(frozen=True)
class Instance(Check):
    """An instance of a class."""

    kind: type

    def __call__(self, value: object, name: str) -> None:
        if not isinstance(value, self.kind):
            raise InputError(f"{name} must be a {self.kind.__name__}; got {type(value).__name__}")


@dataclass(frozen=True)
class Interval(Check):
    """A pair ``(low, high)`` of finite numbers with ``low <= high``, each in ``[low, high]`` of
    the check (``ordered=False`` lets the pair be any two such numbers).

    ``above`` excludes the check's ``low`` (each number must be > it, as :class:`Number`'s), and
    ``strict`` asks for ``low < high``.
    """

    low: float | None = 0.0
    high: float | None = None
    ordered: bool = True
    above: bool = False
    strict: bool = False

    def __call__(self, value: object, name: str) -> None:
        if not isinstance(value, tuple | list) or len(value) != 2:
            raise InputError(f"{name} must be a pair of numbers; got {short_repr(value)}")
        low, high = (as_number(v, name, minimum=self.low, strict=self.above) for v in value)
        if self.high is not None and max(low, high) > self.high:
            raise InputError(f"{name} must lie in [{self.low}, {self.high}]; got {value!r}")
        if self.strict and not low < high:
            raise InputError(f"{name} must be (low, high) with low < high; got {value!r}")
        if self.ordered and low > high:
            raise InputError(f"{name} must be (low, high) with low <= high; got {value!r}")


def checked(default: object = MISSING, check: Check | None = None, **kwargs: object) -> Any:
    """A dataclass field with its check: ``dataclasses.field(default=..., metadata={"check":
    check})``; other keywords (``default_factory``) go to :func:`dataclasses.field`."""
    return field(default=default, metadata={"check": check}, **kwargs)


def check_fields(config: object) -> None:
    """Run the checks a config dataclass declares beside its fields (:func:`checked`).

    Each message names the field as ``ClassName.field``.

    Raises
    ------
    InputError
        At the first field, in declaration order, that fails its check.
    """
    owner = type(config).__name__
    for item in fields(config):
        check = item.metadata.get("check")
        if check is not None:
            check(getattr(config, item.name), f"{owner}.{item.name}")
