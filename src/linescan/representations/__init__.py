"""The records every layer shares: what a robot observes and is asked to do, what it is
(:mod:`~linescan.representations.robot`), what a recogniser provides
(:mod:`~linescan.representations.percept`) and the record of a match
(:mod:`~linescan.representations.trace`).

They sit under every stage, so that perception, modeling, behaviour and the control loop read the
same plain, named records whether the robot is simulated or real.
"""

from linescan.representations.percept import Percept
from linescan.representations.robot import (
    MotionRequest,
    Observation,
    PitchDescription,
    Platform,
    RobotDescription,
)
from linescan.representations.trace import MatchTrace

__all__ = [
    "MatchTrace",
    "MotionRequest",
    "Observation",
    "Percept",
    "PitchDescription",
    "Platform",
    "RobotDescription",
]
