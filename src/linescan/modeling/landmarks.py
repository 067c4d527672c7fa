"""The goals as landmarks: a seen goal mouth re-anchors the odometry's heading and position.

Both goals look the same, so a goal in view is taken for the one whose expected bearing (from
the believed pose and the pitch's dimensions) lies within ``trust`` of what is seen; the
difference is a heading error. The mouth's edges are its posts, so the middle of the goal pixels
is compared with the middle of the two posts' bearings. A goal run that touches an image border
may be cut, and one that meets the ball or a robot may have a post hidden: neither is used.
With the heading so anchored, the two posts' bearings are two rays from the robot to known
points, and where they meet is its position (:func:`goal_position_fix`).
"""

from __future__ import annotations

import numpy as np

from linescan.labels import Label, label_runs_extent
from linescan.modeling.odometry import wrap_angle
from linescan.optics import pixel_edges
from linescan.representations.percept import Percept
from linescan.representations.robot import PitchDescription, RobotDescription

__all__ = ["goal_heading_error", "goal_position_fix", "label_span"]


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
    usable, left, right = _whole_goal(percept, pose, description)
    seen = 0.5 * (left + right)
    best = np.full(len(percept), np.nan)
    for x in (0.5 * pitch.length, -0.5 * pitch.length):
        error = wrap_angle(seen - _post_bearings(pose, x, 0.5 * pitch.goal_width))
        with np.errstate(invalid="ignore"):
            closer = usable & (np.abs(error) < trust) & ~(np.abs(best) <= np.abs(error))
        best = np.where(closer, error, best)
    return best


def _whole_goal(
    percept: Percept, pose: np.ndarray, description: RobotDescription
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Frames showing a goal mouth whole (both posts meet wall pixels), and the bearings of its
    left and right edges, radians (B,)."""
    n = description.n_pixels
    if percept.labels is None:
        nothing = np.full(len(percept), np.nan)
        return np.zeros(len(percept), dtype=bool), nothing, nothing
    labels = np.asarray(percept.labels)
    first, last = label_span(labels, Label.GOAL)
    rows = np.arange(labels.shape[0])
    # A post is seen only where the goal run meets a wall: the ball or a robot may hide it.
    beside = (labels[rows, np.clip(first - 1, 0, n - 1)] == Label.WALL) & (
        labels[rows, np.clip(last + 1, 0, n - 1)] == Label.WALL
    )
    usable = (first > 0) & (last < n - 1) & beside & np.all(np.isfinite(pose), axis=1)
    edges = pixel_edges(description)
    return usable, edges[np.clip(first, 0, n)], edges[np.clip(last, 0, n - 1) + 1]


def goal_position_fix(
    percept: Percept,
    pose: np.ndarray,
    description: RobotDescription,
    pitch: PitchDescription,
    trust: float,
) -> np.ndarray:
    """Where each robot is, from a goal mouth seen whole and the believed heading.

    The goal taken is the one :func:`goal_heading_error` takes (its middle within ``trust`` of
    where the pose expects it). Its left and right edges are its posts, seen along the rays
    ``θ + a_l`` and ``θ + a_r``; the position is where both rays, drawn back from the known
    posts, meet: ``P = post_l − d_l·u_l`` with ``d_l·u_l − d_r·u_r = post_l − post_r``.

    Returns
    -------
    numpy.ndarray of float, shape (B, 2)
        Positions, attack frame; NaN where no goal is usable (or the rays are near parallel).
    """
    usable, left, right = _whole_goal(percept, pose, description)
    error = goal_heading_error(percept, pose, description, pitch, trust)
    usable &= np.isfinite(error)
    fix = np.full((len(percept), 2), np.nan)
    if not usable.any():
        return fix
    theta = pose[:, 2]
    u_l = np.column_stack([np.cos(theta + left), np.sin(theta + left)])
    u_r = np.column_stack([np.cos(theta + right), np.sin(theta + right)])
    # Which goal: the one whose expected middle matches (its posts' y swap with the side).
    expected = _post_bearings(pose, 0.5 * pitch.length, 0.5 * pitch.goal_width)
    attacked = np.abs(wrap_angle(0.5 * (left + right) - expected)) <= np.abs(error) + 1e-9
    x = np.where(attacked, 0.5 * pitch.length, -0.5 * pitch.length)
    half = np.where(attacked, 0.5 * pitch.goal_width, -0.5 * pitch.goal_width)
    post_l = np.column_stack([x, half])
    post_r = np.column_stack([x, -half])
    gap = post_l - post_r
    det = -u_l[:, 0] * u_r[:, 1] + u_l[:, 1] * u_r[:, 0]
    with np.errstate(divide="ignore", invalid="ignore"):
        d_l = (-gap[:, 0] * u_r[:, 1] + gap[:, 1] * u_r[:, 0]) / det
        position = post_l - d_l[:, np.newaxis] * u_l
    good = usable & (np.abs(det) > 1e-3) & (d_l > 0)
    fix[good] = position[good]
    return fix
