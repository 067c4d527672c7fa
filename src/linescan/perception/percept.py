"""What a recogniser provides: the :class:`Percept` of a batch of frames."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from linescan._jit import HAVE_NUMBA, jit
from linescan.labels import Label, image_third

__all__ = ["Percept", "label_runs_extent"]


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


def _centre(extent: np.ndarray) -> np.ndarray:
    centre = extent.sum(axis=1) / 2.0
    return np.where(extent[:, 0] < 0, np.nan, centre)


@dataclass(frozen=True, eq=False)
class Percept:
    """A recogniser's answer for a batch of N frames.

    Attributes
    ----------
    ball_seen : numpy.ndarray of bool, shape (N,)
        Whether the ball is in view.
    ball_centre : numpy.ndarray of float, shape (N,)
        Centre pixel of the ball, ``(first + last) / 2`` of its extent; NaN when not seen.
    ball_extent : numpy.ndarray of int, shape (N, 2) or None
        First and last ball pixel, ``(-1, -1)`` when not seen; None for methods that give only a
        centre (the neural network).
    goal_seen : numpy.ndarray of bool, shape (N,) or None
        Whether the goal is in view; None for methods that do not say.
    goal_extent : numpy.ndarray of int, shape (N, 2) or None
        First and last goal pixel, ``(-1, -1)`` when not seen.
    labels : numpy.ndarray of int8, shape (N, 64) or None
        Per-pixel labels, for methods that label pixels.
    distance_class : numpy.ndarray of int8, shape (N,) or None
        :class:`~linescan.labels.DistanceClass` of the ball, for methods that estimate it.
    """

    ball_seen: np.ndarray
    ball_centre: np.ndarray
    ball_extent: np.ndarray | None = None
    goal_seen: np.ndarray | None = None
    goal_extent: np.ndarray | None = None
    labels: np.ndarray | None = None
    distance_class: np.ndarray | None = None

    def __len__(self) -> int:
        return int(self.ball_seen.shape[0])

    @property
    def ball_third(self) -> np.ndarray:
        """Image third of the ball (:class:`~linescan.labels.Third` codes), shape (N,)."""
        return image_third(self.ball_centre)

    @classmethod
    def from_labels(cls, labels: np.ndarray, distance_class: np.ndarray | None = None) -> Percept:
        """Build the percept of per-pixel labels.

        The ball and the goal are each the widest contiguous run of their label (a recogniser
        that leaves two ball regions is judged by the wider one).

        Parameters
        ----------
        labels : numpy.ndarray of int, shape (N, 64)
            Per-pixel label codes.
        distance_class : numpy.ndarray of int8, shape (N,), optional
            A distance class estimate to carry along.
        """
        labels = np.asarray(labels, dtype=np.int8)
        ball_extent = label_runs_extent(labels, Label.BALL)
        goal_extent = label_runs_extent(labels, Label.GOAL)
        return cls(
            ball_seen=ball_extent[:, 0] >= 0,
            ball_centre=_centre(ball_extent),
            ball_extent=ball_extent,
            goal_seen=goal_extent[:, 0] >= 0,
            goal_extent=goal_extent,
            labels=labels,
            distance_class=distance_class,
        )
