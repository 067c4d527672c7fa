"""A recogniser in a control loop: each observation's percept, told how fast the robot turns.

A recogniser that reads the turn rate (``turn_input``, such as ``pixelnet-motion``) needs each
frame's rate of turn, which a robot knows from its wheel encoders: the turn since the last
observation over the time since (the frame is exposed over the end of that step). A
:class:`Perceiver` keeps the last observation's counters and gives every recogniser what it
reads, in the control loop (:class:`~linescan.control.loop.ControlLoop`) or anywhere else.
For the others it is ``recogniser.predict(observation.scanline, camera=description)``.
"""

from __future__ import annotations

import numpy as np

from linescan.errors import InputError
from linescan.modeling.odometry import Odometry
from linescan.perception.base import Recogniser
from linescan.representations.percept import Percept
from linescan.representations.robot import Observation, RobotDescription

__all__ = ["Perceiver"]


class Perceiver:
    """Percepts of a control loop's observations (see the module's description).

    Parameters
    ----------
    recogniser : Recogniser
        Fitted.
    description : RobotDescription
        The robots: camera, pulse length and wheel base.

    Raises
    ------
    InputError
        On a recogniser that is not one.
    """

    def __init__(self, recogniser: Recogniser, description: RobotDescription) -> None:
        if not isinstance(recogniser, Recogniser):
            raise InputError(f"recogniser must be a Recogniser; got {type(recogniser).__name__}")
        self.recogniser = recogniser
        self.description = description
        self.reads_turn = bool(getattr(recogniser, "turn_input", False))
        # The wheel odometry's turn rate over the step, as the player's own odometry has it.
        self._odometry = Odometry(description)

    def reset(self) -> None:
        """Forget the last observation: the next one is taken at rest."""
        self._odometry.reset()

    def turn_rates(self, observation: Observation) -> np.ndarray:
        """Each robot's rate of turn since the last observation, rad/s, shape (B,).

        Zero at the first observation, after :meth:`reset`, when the number of robots changed or
        the clock did not move forward.
        """
        if self._odometry.pose.shape[0] not in (0, len(observation)):
            self._odometry.reset()
        return self._odometry.update(observation).turn_rate

    def __call__(self, observation: Observation) -> Percept:
        """The percept of ``observation.scanline`` (B frames)."""
        if not self.reads_turn:
            return self.recogniser.predict(observation.scanline, camera=self.description)
        rates = self.turn_rates(observation)
        return self.recogniser.predict_turning(observation.scanline, rates, camera=self.description)
