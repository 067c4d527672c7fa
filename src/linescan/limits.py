"""The bounds on what linescan accepts from a user, in one place.

Every size a user can ask for (frames, seeds, file sizes, digits, nesting) is checked against
:data:`LIMITS` before anything is allocated, so that a typo or a hostile file ends in one clear
:class:`~linescan.errors.InputError` or :class:`~linescan.errors.DataFileError` instead of a
``MemoryError`` traceback. The values and the reasons for them are in ``docs/data.md``
("Limits"); a variant is a :func:`dataclasses.replace` away.

:func:`as_integer` is the one check of an integer against bounds (a count, a seed, a camera's
pixels), beneath :mod:`linescan.validation` and :mod:`linescan.cameras` alike.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from linescan.errors import InputError

__all__ = ["LIMITS", "Limits", "as_integer", "is_integer", "short_repr"]


@dataclass(frozen=True)
class Limits:
    """Largest inputs accepted.

    Attributes
    ----------
    max_frames : int
        Frames in one set, generated or read (a 64-pixel frame with its labels and truth is
        about 0.2 kB, so 2,000,000 frames are about 0.4 GB).
    max_seeds : int
        Seeds in one benchmark run (each is a paper-train and a paper-test set and every fit).
    max_seed : int
        Largest seed (numpy takes any integer; 2**63 - 1 keeps seeds in an int64 of a file).
    max_file_bytes : int
        Largest CSV or JSON text file read (2,000,000 CSV lines of 64 grey levels are about
        0.5 GB).
    max_array_bytes : int
        Largest array an ``.npz`` member may claim in its header (bytes, before decompression).
    max_integer_digits : int
        Digits of one integer in a CSV field or a JSON file; no value linescan reads needs more
        than 20 (a seed), and Python's own guard would otherwise answer with a traceback.
    max_json_depth : int
        Nesting of arrays and objects in a JSON file (a model file needs 4).
    max_state_magnitude : float
        Largest absolute value of a number in a recogniser's saved state (weights, thresholds);
        larger ones overflow the forward passes to infinity.
    grey_snap : float
        A float pixel within this many grey steps (1/255) of a step is taken as that step, so
        that float32 levels or ``level * (1/255)`` label as the uint8 levels do (thresholds sit
        exactly on grey steps; float rounding would otherwise put a pixel on either side).
    """

    max_frames: int = 2_000_000
    max_seeds: int = 1_000
    max_seed: int = 2**63 - 1
    max_file_bytes: int = 1 << 30
    max_array_bytes: int = 1 << 30
    max_integer_digits: int = 20
    max_json_depth: int = 32
    max_state_magnitude: float = 1e6
    grey_snap: float = 1e-3


#: The limits every check uses.
LIMITS = Limits()


def short_repr(value: object) -> str:
    """``repr(value)``, cut short for a message: a hostile integer may have thousands of digits."""
    text = repr(value) if not isinstance(value, int) or abs(value) < 10**30 else "a huge integer"
    return text if len(text) <= 40 else text[:37] + "..."


def is_integer(value: object) -> bool:
    """Whether ``value`` is an integer as a count or a seed must be: an int or a numpy integer,
    never a bool."""
    return not isinstance(value, bool) and isinstance(value, int | np.integer)


def as_integer(value: object, name: str, low: int, high: int) -> int:
    """An integer argument in ``low..high`` (an int or a numpy integer, not a bool), as an int.

    Parameters
    ----------
    value : object
        What was given.
    name : str
        What to call it in the message.
    low, high : int
        The least and the largest value allowed.

    Raises
    ------
    InputError
        ``"{name} must be an integer in {low}..{high}; got {value}"``.
    """
    if not is_integer(value) or not low <= value <= high:
        raise InputError(f"{name} must be an integer in {low}..{high}; got {short_repr(value)}")
    return int(value)
