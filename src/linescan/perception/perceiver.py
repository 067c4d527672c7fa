"""A recogniser in a control loop: each observation's percept, told how fast the robot turns.

A recogniser that reads the turn rate (``turn_input``, such as ``pixelnet-motion``) needs each
frame's rate of turn, which a robot knows from its wheel encoders: the turn since the last
observation over the time since (the frame is exposed over the end of that step). A
:class:`Perceiver` keeps the last observation's counters and gives every recogniser what it
reads::

    perceive = Perceiver(recogniser, platform.description)
    observation = platform.observe()
    while running:
        percept = perceive(observation)
        request = player.step(observation, percept)
        observation = platform.step(request)

For the others it is ``recogniser.predict(observation.scanline, camera=description)``.
"""

from __future__ import annotations

import numpy as np

from linescan.errors import InputError
from linescan.perception.base import Recogniser
from linescan.perception.percept import Percept
from linescan.platform.base import Observation, RobotDescription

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
        self._time: float | None = None
        self._encoders: np.ndarray | None = None

    def reset(self) -> None:
        """Forget the last observation: the next one is taken at rest."""
        self._time = self._encoders = None

    def turn_rates(self, observation: Observation) -> np.ndarray:
        """Each robot's rate of turn since the last observation, rad/s, shape (B,).

        Zero at the first observation, after :meth:`reset`, when the number of robots changed or
        the clock did not move forward.
        """
        encoders = np.asarray(observation.encoders, dtype=np.float64)
        rates = np.zeros(encoders.shape[0])
        before, then = self._encoders, self._time
        self._encoders, self._time = encoders.copy(), float(observation.time)
        if before is None or then is None or before.shape != encoders.shape:
            return rates
        elapsed = float(observation.time) - then
        if not elapsed > 0:
            return rates
        travel = (encoders - before) * self.description.pulse_length
        rates = (travel[:, 1] - travel[:, 0]) / self.description.wheel_base / elapsed
        return np.where(np.isfinite(rates), rates, 0.0)

    def __call__(self, observation: Observation) -> Percept:
        """The percept of ``observation.scanline`` (B frames)."""
        rates = self.turn_rates(observation)
        if self.reads_turn:
            return self.recogniser.predict_turning(
                observation.scanline, rates, camera=self.description
            )
        return self.recogniser.predict(observation.scanline, camera=self.description)
