"""The record of one match, step by step: what the match view draws and what runners keep."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["MatchTrace"]


@dataclass(frozen=True, eq=False)
class MatchTrace:
    """One recorded match, step by step, in the field frame (for drawing).

    Attributes
    ----------
    time : numpy.ndarray of float, shape (T,)
        Simulated seconds of each step.
    robot_pose : numpy.ndarray of float, shape (T, K, 3)
        True ``(x, y, θ)`` of the K robots.
    ball_xy : numpy.ndarray of float, shape (T, 2)
        True ball centre.
    scanlines : numpy.ndarray of uint8, shape (T, K, n_pixels)
        What each robot's camera saw.
    labels : numpy.ndarray of int8, shape (T, K, n_pixels)
        The percept's label of each pixel.
    goals : numpy.ndarray of int, shape (T, 2)
        Goals scored so far by team 0 (attacking +x) and team 1.
    behaviour : numpy.ndarray of object (str), shape (T, K)
        Each robot's running behaviour.
    """

    time: np.ndarray
    robot_pose: np.ndarray
    ball_xy: np.ndarray
    scanlines: np.ndarray
    labels: np.ndarray
    goals: np.ndarray
    behaviour: np.ndarray

    def __len__(self) -> int:
        return int(self.time.shape[0])
