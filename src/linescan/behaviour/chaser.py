"""The naive chaser: drive at the ball, spin on the spot when it is not in view.

The baseline the behaviours are measured against in a tournament (``docs/tournament.md``). It
has no ball model, no odometry, no arbiter and no idea which goal is which: each frame it reads
the ball's bearing from the percept (:func:`~linescan.modeling.ball.ball_in_view`) and turns
towards it while driving forward at the cruise speed; with no ball in view it turns on the spot
at the search rate, towards the side it last saw the ball on (left before any sighting). It
steers with the behaviours' own numbers (:class:`~linescan.behaviour.config.BehaviourConfig`:
``cruise_speed``, ``turn_gain``, ``max_turn_rate``, ``search_turn_rate``, ``ball_diameter``,
``ball_min_width``), so that it differs from them in what it decides, not in how fast it drives.

It has the player's interface (``reset()``, ``step(observation, percept)``, batched over B
robots), so a control loop drives it as it drives a :class:`~linescan.behaviour.player.Player`.
"""

from __future__ import annotations

import numpy as np

from linescan.behaviour.behaviours import wheel_speeds
from linescan.behaviour.config import DEFAULT_BEHAVIOUR, BehaviourConfig, pixels_spanning
from linescan.errors import InputError
from linescan.modeling.ball import ball_in_view
from linescan.representations.percept import Percept
from linescan.representations.robot import MotionRequest, Observation, RobotDescription

__all__ = ["Chaser"]


class Chaser:
    """The naive chaser of B robots (see the module's description).

    Parameters
    ----------
    description : RobotDescription
        The robots' nominal numbers (camera, wheel base, top speed).
    config : BehaviourConfig
        The numbers it steers with.

    Attributes
    ----------
    chasing : numpy.ndarray of bool, shape (B,)
        Which robots saw the ball at the last step (and drove at it); the others spun.
    sense : numpy.ndarray of float, shape (B,)
        The sense each robot spins in while the ball is out of view: +1 left (counter-clockwise),
        −1 right; the side of its last sighting.
    """

    def __init__(
        self, description: RobotDescription, config: BehaviourConfig = DEFAULT_BEHAVIOUR
    ) -> None:
        if not isinstance(config, BehaviourConfig):
            raise InputError(f"config must be a BehaviourConfig; got {type(config).__name__}")
        self.description = description
        self.config = config
        self._min_pixels = pixels_spanning(
            config.ball_min_width, description.n_pixels, description.fov
        )
        self.reset()

    def reset(self) -> None:
        """Forget the side of the last sighting: the next observation starts a new match."""
        self.chasing = np.zeros(0, dtype=bool)
        self.sense = np.zeros(0)

    def step(self, observation: Observation, percept: Percept) -> MotionRequest:
        """Drive at the ball where it is seen, spin where it is not.

        Parameters
        ----------
        observation : Observation
            The B robots' sensors (only their number is read).
        percept : Percept
            The recogniser's answer for ``observation.scanline`` (B frames).

        Returns
        -------
        MotionRequest
            Wheel speeds of shape (B, 2).
        """
        n = len(observation)
        if len(percept) != n:
            raise InputError(f"the percept has {len(percept)} frames for {n} robots")
        if self.sense.shape != (n,):
            self.sense = np.ones(n)
        cfg, description = self.config, self.description
        seen, bearing, _ = ball_in_view(
            percept,
            description,
            0.5 * cfg.ball_diameter,
            np.full(n, np.nan),
            min_pixels=self._min_pixels,
        )
        bearing = np.nan_to_num(bearing)
        self.sense = np.where(seen, np.where(bearing < 0.0, -1.0, 1.0), self.sense)
        turn = np.clip(cfg.turn_gain * bearing, -cfg.max_turn_rate, cfg.max_turn_rate)
        forward = np.full(n, cfg.cruise_speed * description.max_wheel_speed)
        chase = wheel_speeds(forward, turn, description)
        spin = wheel_speeds(np.zeros(n), self.sense * cfg.search_turn_rate, description)
        self.chasing = seen
        return MotionRequest(np.where(seen[:, np.newaxis], chase, spin))
