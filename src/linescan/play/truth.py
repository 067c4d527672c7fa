"""The simulator's truth as a percept: what a player acts on when it is fed the true labels.

Only the loops that play in the simulator can do this (the real robot has no world model); it is
the upper bound every recogniser is measured against, and what the episodes generator plays on.
"""

from __future__ import annotations

import numpy as np

from linescan.control.loop import Perceive
from linescan.platform.simulated import SimulatedPlatform
from linescan.representations.percept import Percept
from linescan.representations.robot import Observation

__all__ = ["truth_perceiver"]


def truth_perceiver(platform: SimulatedPlatform, robots: np.ndarray | None = None) -> Perceive:
    """A percept function that ignores the scanline and returns the platform's true labels of the
    robots' current frames (:meth:`Percept.from_labels`).

    Parameters
    ----------
    platform : SimulatedPlatform
        Whose truth is read.
    robots : numpy.ndarray of int, optional
        The robots whose frames the observations hold, in their order (one team's, in a
        tournament); default all of them.
    """

    def perceive(observation: Observation) -> Percept:
        labels = platform.truth.labels
        return Percept.from_labels(labels if robots is None else labels[robots])

    return perceive
