"""The vocabulary shared by every stage: object classes, distance classes, image thirds.

The numbers are those of ``docs/world.md`` ("distance words", "image thirds"), kept in one
frozen dataclass so that no stage carries them as literals.
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import IntEnum

import numpy as np

from linescan.cameras import K213
from linescan.jit import HAVE_NUMBA, jit

__all__ = [
    "LETTERS",
    "N_PIXELS",
    "POSITION_WORDS",
    "DistanceClass",
    "Label",
    "PositionWords",
    "Third",
    "distance_class",
    "image_third",
    "label_runs_extent",
    "labels_to_letters",
]

#: Pixels in one K213 scanline (:data:`linescan.cameras.K213`); a scanline of another camera has
#: that camera's ``n_pixels``, which every stage reads from the camera, not from here.
N_PIXELS = K213.n_pixels


class Label(IntEnum):
    """Class of the surface a pixel sees (codes as stored in data files)."""

    WALL = 0
    BALL = 1
    GOAL = 2
    ROBOT = 3


#: One letter per label code, as the paper's Figure 4 prints them ('o' wall, '*' ball, '+' goal)
#: and 'r' for a robot.
LETTERS = "o*+r"


class DistanceClass(IntEnum):
    """Distance class of the ball (the paper's near / middle / far); UNKNOWN when not given."""

    UNKNOWN = -1
    NEAR = 0
    MIDDLE = 1
    FAR = 2


class Third(IntEnum):
    """Third of the image the ball's centre lies in; NONE when the ball is not seen."""

    NONE = -1
    LEFT = 0
    CENTRE = 1
    RIGHT = 2


@dataclass(frozen=True)
class PositionWords:
    """Boundaries of the paper's words for positions.

    Attributes
    ----------
    near_below : float
        A ball closer than this (metres, camera to ball centre) is near.
    far_from : float
        A ball at least this far is far; between the two it is middle.
    n_pixels : int
        Image width; the thirds split it at ``n_pixels / 3`` and ``2 * n_pixels / 3``.
    """

    near_below: float = 0.15
    far_from: float = 0.40
    n_pixels: int = N_PIXELS

    @property
    def third_edges(self) -> tuple[float, float]:
        """Centre-pixel values where left turns to centre and centre to right."""
        return (self.n_pixels / 3.0, 2.0 * self.n_pixels / 3.0)


POSITION_WORDS = PositionWords()


def distance_class(
    distance: np.ndarray | float, words: PositionWords = POSITION_WORDS
) -> np.ndarray:
    """Distance class of each ball distance.

    Parameters
    ----------
    distance : array_like of float, any shape
        Camera-to-ball-centre distances in metres; NaN where the ball is not seen.
    words : PositionWords
        The class boundaries.

    Returns
    -------
    numpy.ndarray of int8, same shape
        :class:`DistanceClass` codes; ``UNKNOWN`` (-1) where ``distance`` is NaN.
    """
    d = np.asarray(distance, dtype=float)
    out = np.where(d < words.near_below, DistanceClass.NEAR, DistanceClass.MIDDLE)
    out = np.where(d >= words.far_from, DistanceClass.FAR, out)
    return np.where(np.isnan(d), DistanceClass.UNKNOWN, out).astype(np.int8)


def image_third(centre: np.ndarray | float, words: PositionWords = POSITION_WORDS) -> np.ndarray:
    """Image third of each ball centre pixel ``c = (first + last) / 2``.

    Parameters
    ----------
    centre : array_like of float, any shape
        Centre pixel of the ball's visible extent; NaN where the ball is not seen.
    words : PositionWords
        The image width that sets the thirds.

    Returns
    -------
    numpy.ndarray of int8, same shape
        :class:`Third` codes; ``NONE`` (-1) where ``centre`` is NaN.
    """
    c = np.asarray(centre, dtype=float)
    left_edge, right_edge = words.third_edges
    out = np.where(c < left_edge, Third.LEFT, Third.CENTRE)
    out = np.where(c >= right_edge, Third.RIGHT, out)
    return np.where(np.isnan(c), Third.NONE, out).astype(np.int8)


def labels_to_letters(labels: np.ndarray) -> list[str]:
    """Render label rows as strings of Figure 4's letters.

    Parameters
    ----------
    labels : array_like of int, shape (64,) or (N, 64)
        Label codes 0..3.

    Returns
    -------
    list of str
        One string of 64 letters per frame.
    """
    arr = np.atleast_2d(np.asarray(labels))
    table = np.array(list(LETTERS))
    return ["".join(row) for row in table[arr]]


def label_runs_extent(labels: np.ndarray, label: int, mode: str = "widest") -> np.ndarray:
    """Pixel extent of one class in each frame.

    Parameters
    ----------
    labels : numpy.ndarray of int, shape (N, 64)
        Per-pixel label codes.
    label : int
        The class whose extent to find.
    mode : {"widest", "span"}
        ``"widest"``: first and last pixel of the widest contiguous run of ``label`` (the first of
        equally wide runs), which is how a recogniser's labels say where *the* ball is.
        ``"span"``: first and last pixel labelled ``label`` anywhere, which is how the ground
        truth of a rendered frame gives its extent.

    Returns
    -------
    numpy.ndarray of int64, shape (N, 2)
        ``(first, last)`` per frame; ``(-1, -1)`` where no pixel has ``label``.
    """
    labels = np.asarray(labels)
    if mode == "widest":
        if HAVE_NUMBA:
            return _widest_run_kernel(np.ascontiguousarray(labels), int(label))
        return _widest_run_numpy(labels == label)
    if mode != "span":
        raise ValueError(f"mode must be 'widest' or 'span', not {mode!r}")
    mask = labels == label
    extent = np.full((mask.shape[0], 2), -1, dtype=np.int64)
    seen = mask.any(axis=1)
    width = mask.shape[1]
    extent[seen, 0] = np.argmax(mask[seen], axis=1)
    extent[seen, 1] = width - 1 - np.argmax(mask[seen, ::-1], axis=1)
    return extent


@jit
def _widest_run_kernel(labels, label):  # pragma: no cover - compiled
    n, width = labels.shape
    extent = np.full((n, 2), -1, dtype=np.int64)
    for f in range(n):
        row = labels[f]
        best = 0
        i = 0
        while i < width:
            if row[i] != label:
                i += 1
                continue
            j = i
            while j + 1 < width and row[j + 1] == label:
                j += 1
            if j - i + 1 > best:  # strictly wider: the first of equally wide runs stays
                best = j - i + 1
                extent[f, 0] = i
                extent[f, 1] = j
            i = j + 1
    return extent


def _widest_run_numpy(mask: np.ndarray) -> np.ndarray:
    n = mask.shape[0]
    extent = np.full((n, 2), -1, dtype=np.int64)
    padded = np.pad(mask, ((0, 0), (1, 1))).astype(np.int8)
    step = np.diff(padded, axis=1)
    start_rows, starts = np.nonzero(step == 1)
    _, stops = np.nonzero(step == -1)  # one past the run's end; same row-major order as starts
    if starts.size == 0:
        return extent
    lengths = stops - starts
    order = np.lexsort((starts, -lengths, start_rows))
    rows_sorted = start_rows[order]
    first_of_row = np.r_[True, rows_sorted[1:] != rows_sorted[:-1]]
    pick = order[first_of_row]
    extent[start_rows[pick], 0] = starts[pick]
    extent[start_rows[pick], 1] = stops[pick] - 1
    return extent
