"""The goals as landmarks: a seen goal mouth re-anchors the odometry's heading.

Both goals look the same, so a goal in view is taken for the one whose expected bearing (from
the believed pose and the pitch's dimensions) lies within ``trust`` of what is seen; the
difference is a heading error. The mouth's edges are its posts, so the middle of the goal pixels
is compared with the middle of the two posts' bearings. A goal run that touches an image border
may be cut, and one that meets the ball or a robot may have a post hidden: neither is used.
"""

from __future__ import annotations

import numpy as np

from linescan.labels import Label, label_runs_extent
from linescan.modeling.odometry import wrap_angle
from linescan.optics import pixel_edges
from linescan.representations.percept import Percept
from linescan.representations.robot import PitchDescription, RobotDescription

__all__ = ["goal_heading_error", "label_span"]


def label_span(labels: np.ndarray, label: int) -> tuple[np.ndarray, np.ndarray]:
    """First and last pixel of ``label`` in each frame (any runs), -1 when absent; shapes (B,).

    Parameters
    ----------
    labels : numpy.ndarray of int, shape (B, n_pixels)
    label : int
    """
    extent = label_runs_extent(labels, label, mode="span")
    return extent[:, 0], extent[:, 1]


def _post_bearings(pose: np.ndarray, x: float, half_width: float) -> np.ndarray:
    """Middle of the bearings of the posts (x, ±half_width) from each pose, shape (B,)."""
    bearings = [
        wrap_angle(np.arctan2(y - pose[:, 1], x - pose[:, 0]) - pose[:, 2])
        for y in (half_width, -half_width)
    ]
    return wrap_angle(bearings[1] + 0.5 * wrap_angle(bearings[0] - bearings[1]))


def goal_heading_error(
    percept: Percept,
    pose: np.ndarray,
    description: RobotDescription,
    pitch: PitchDescription,
    trust: float,
) -> np.ndarray:
    """How much further left each seen goal is than the believed pose expects it.

    Parameters
    ----------
    percept : Percept
        The recogniser's answer for B frames (per-pixel labels; without them, no goal is used).
    pose : numpy.ndarray of float, shape (B, 3)
        Believed poses, attack frame.
    description : RobotDescription
        The camera.
    pitch : PitchDescription
        Where the goals are.
    trust : float
        Largest error (radians) taken as the same goal.

    Returns
    -------
    numpy.ndarray of float, shape (B,)
        Seen minus expected bearing of the goal's middle, radians: the true heading is about
        ``θ − error``. NaN where no goal is usable.
    """
    n = description.n_pixels
    if percept.labels is None:
        return np.full(len(percept), np.nan)
    labels = np.asarray(percept.labels)
    first, last = label_span(labels, Label.GOAL)
    rows = np.arange(labels.shape[0])
    # A post is seen only where the goal run meets a wall: the ball or a robot may hide it.
    beside = (labels[rows, np.clip(first - 1, 0, n - 1)] == Label.WALL) & (
        labels[rows, np.clip(last + 1, 0, n - 1)] == Label.WALL
    )
    usable = (first > 0) & (last < n - 1) & beside & np.all(np.isfinite(pose), axis=1)
    edges = pixel_edges(description)
    seen = 0.5 * (edges[np.clip(first, 0, n)] + edges[np.clip(last, 0, n - 1) + 1])
    best = np.full(len(percept), np.nan)
    for x in (0.5 * pitch.length, -0.5 * pitch.length):
        error = wrap_angle(seen - _post_bearings(pose, x, 0.5 * pitch.goal_width))
        with np.errstate(invalid="ignore"):
            closer = usable & (np.abs(error) < trust) & ~(np.abs(best) <= np.abs(error))
        best = np.where(closer, error, best)
    return best
