"""The record layout of the ball filter's kernel: its state, counters, outputs and parameters.

The compiled kernel (:mod:`linescan.modeling.ball_track.kernel`) reads and writes plain float and
int arrays: the state and the counters a row per robot, the answer a row per output (a column
per robot); each column, or row, has a name. Every name is written once, in the lists
below, and :func:`columns` makes of each list a named tuple of column indices (numba reads a
global tuple as a constant, so ``state[i, Slot.bearing]`` compiles to a fixed offset, and numpy
takes its plain ints at full speed):

* :data:`Slot` — a robot's float state: the two two-state filters (bearing and distance with
  their rates and covariances), the times and encoder counters of the last frame, and the
  *candidate* (the last measurement a confirmed track refused, moved by odometry since: a second
  refused measurement consistent with it restarts the track on both);
* :data:`Count` — its counters (status, hits, refusals in a row, misses, side, candidate flag);
* :data:`Out` — the rows of one frame's answer, read into a
  :class:`~linescan.modeling.ball_track.tracker.BallTrack`;
* :data:`Param` — the parameter vector: every field of
  :class:`~linescan.modeling.ball_track.config.BallTrackConfig` by its own name, then the numbers
  taken from the robot (:data:`ROBOT_NUMBERS`); :func:`parameter_vector` fills it.
"""

from __future__ import annotations

import math
from collections import namedtuple
from collections.abc import Callable
from dataclasses import fields

import numpy as np

from linescan.modeling.ball_track.config import BallTrackConfig
from linescan.representations.robot import RobotDescription

__all__ = [
    "FILTERS",
    "N_TRACK_SLOTS",
    "ROBOT_NUMBERS",
    "Count",
    "Out",
    "Param",
    "Slot",
    "columns",
    "parameter_vector",
]


def columns(name: str, names: tuple[str, ...]) -> tuple[int, ...]:
    """A named tuple of the indices ``0, 1, …`` of ``names``: ``columns("C", ("a", "b")).b == 1``.

    Parameters
    ----------
    name : str
        The tuple type's name.
    names : tuple of str
        The columns' names, in their order (identifiers, none starting with an underscore).

    Returns
    -------
    tuple of int
        A :func:`~collections.namedtuple` instance: each name's attribute is its index.
    """
    return namedtuple(name, names)(*range(len(names)))


#: The slots of a track's own filter, cleared when the track is reset: bearing and distance,
#: their rates, the covariance of each with its rate, and when it was last measured.
_TRACK_SLOTS = (
    "bearing",
    "bearing_rate",
    "distance",
    "distance_rate",
    "var_bearing",
    "cov_bearing_rate",
    "var_bearing_rate",
    "var_distance",
    "cov_distance_rate",
    "var_distance_rate",
    "seen_at",
)
#: The slots that outlive a reset: when the ball left the view, the last frame's time and
#: encoder counters, the candidate's bearing, distance, their variances and time.
_BOOK_SLOTS = (
    "left_at",
    "time",
    "encoder_left",
    "encoder_right",
    "candidate_bearing",
    "candidate_distance",
    "candidate_var_bearing",
    "candidate_var_distance",
    "candidate_at",
)
#: Column of each float state of a robot's track.
Slot = columns("Slot", _TRACK_SLOTS + _BOOK_SLOTS)
#: The first slots, a track's own filter (a reset clears them).
N_TRACK_SLOTS = len(_TRACK_SLOTS)
#: The slots of each two-state filter, the bearing's then the distance's: the quantity, its rate,
#: and their covariance ``(P_xx, P_xr, P_rr)``.
FILTERS = tuple(
    tuple(
        getattr(Slot, name.format(quantity))
        for name in ("{}", "{}_rate", "var_{}", "cov_{}_rate", "var_{}_rate")
    )
    for quantity in ("bearing", "distance")
)
#: Column of each counter of a robot's track.
Count = columns("Count", ("status", "hits", "refused", "misses", "side", "candidate"))
#: Row of each number of one frame's answer (``in_view``, ``measured``, ``reset`` are flags,
#: neighbours so that one comparison reads the three).
Out = columns(
    "Out",
    (
        "bearing",
        "bearing_rate",
        "distance",
        "centre",
        "first",
        "last",
        "confidence",
        "since_left",
        "since_seen",
        "in_view",
        "measured",
        "reset",
        "bearing_sd",
    ),
)

#: The kernel's parameters taken from the robot (and the ball's radius), by name: how each is
#: computed from the robot's description and the filter's config.
ROBOT_NUMBERS: dict[str, Callable[[RobotDescription, BallTrackConfig], float]] = {
    "ball_radius": lambda robot, config: 0.5 * config.ball_diameter,
    "pulse_length": lambda robot, config: robot.pulse_length,
    "wheel_base": lambda robot, config: robot.wheel_base,
    "half_fov": lambda robot, config: 0.5 * robot.fov,
    "plane_scale": lambda robot, config: math.tan(0.5 * robot.fov) / (0.5 * robot.n_pixels),
    "n_pixels": lambda robot, config: robot.n_pixels,
    "body_radius": lambda robot, config: robot.body_radius,
}
_CONFIG_NAMES = tuple(item.name for item in fields(BallTrackConfig))
#: Index of each parameter in the vector: the config's fields, then :data:`ROBOT_NUMBERS`.
Param = columns("Param", _CONFIG_NAMES + tuple(ROBOT_NUMBERS))


def parameter_vector(description: RobotDescription, config: BallTrackConfig) -> np.ndarray:
    """The kernel's parameters of a robot and a config, in the order of :data:`Param`.

    Parameters
    ----------
    description : RobotDescription
        Pulse length, wheel base, camera and body of the robot.
    config : BallTrackConfig
        The filter's numbers.

    Returns
    -------
    numpy.ndarray of float64, shape (len(Param),)
    """
    values = [getattr(config, name) for name in _CONFIG_NAMES]
    values += [number(description, config) for number in ROBOT_NUMBERS.values()]
    return np.array(values, dtype=np.float64)
