"""The control loop and what runs in it: the robot's own data in, wheel speeds out.

:class:`~linescan.control.loop.ControlLoop` is the one loop every runner uses;
:class:`~linescan.control.perceiver.Perceiver` gives it each observation's percept;
:func:`~linescan.control.drive.drive` runs it on one robot (a real Khepera) and logs every step.
"""

from linescan.control.drive import drive
from linescan.control.loop import ControlLoop, LoopHooks, LoopStep
from linescan.control.perceiver import Perceiver

__all__ = ["ControlLoop", "LoopHooks", "LoopStep", "Perceiver", "drive"]
