"""A drive log as the match view draws it: where the robot believed it was, and what it saw.

A real robot has no simulator's truth, so :func:`drive_trace` puts the pose the robot believed
(its odometry, re-anchored at each placement) where the match view puts the true pose, tints each
pixel by the percept's label, and leaves the ball out (it is never known, only seen).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from linescan.errors import InputError
from linescan.figures.match import write_match_video
from linescan.representations.trace import MatchTrace

__all__ = ["drive_trace", "write_drive_video"]


def drive_trace(arrays: dict[str, np.ndarray], meta: dict) -> MatchTrace:
    """The match trace of a drive log (:func:`linescan.data.drive_log.load_drive_log`).

    Parameters
    ----------
    arrays : dict of str to numpy.ndarray
        The log's arrays, N steps; it must hold ``labels`` (a recogniser that labels pixels).
    meta : dict
        The log's meta (its ``behaviours`` names the behaviour codes).

    Returns
    -------
    MatchTrace
        One robot: ``robot_pose`` (N, 1, 3) the believed pose, ``ball_xy`` NaN, no goals.
    """
    if "labels" not in arrays:
        raise InputError("the drive log has no labels (its recogniser labels no pixels) to draw")
    steps = len(arrays["time"])
    names = np.asarray(meta["behaviours"], dtype=object)
    return MatchTrace(
        time=arrays["time"],
        robot_pose=arrays["pose"][:, np.newaxis, :],
        ball_xy=np.full((steps, 2), np.nan),
        scanlines=arrays["scanlines"][:, np.newaxis, :],
        labels=arrays["labels"].astype(np.int8)[:, np.newaxis, :],
        goals=np.zeros((steps, 2), dtype=np.int64),
        behaviour=names[arrays["behaviour"]][:, np.newaxis],
    )


def write_drive_video(arrays: dict[str, np.ndarray], meta: dict, path: str | Path) -> int:
    """Draw a drive log with the match view to ``path`` (.gif, or .mp4); the pictures written."""
    return write_match_video(drive_trace(arrays, meta), path)
