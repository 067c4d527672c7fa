"""How the robot plays: mouth > back-out > wall > avoid > dribble > defend > approach > search,
chosen by an arbiter.

Behaviour reads only the robot interface (:mod:`linescan.representations.robot`), the recogniser's
:class:`~linescan.representations.percept.Percept` and the beliefs of :mod:`linescan.modeling`; it
never imports the simulator. See ``docs/behaviour.md``.
"""

from linescan.behaviour.arbiter import Arbiter
from linescan.behaviour.behaviours import Approach, Avoid, Behaviour, Dribble, Search, wheel_speeds
from linescan.behaviour.chaser import Chaser
from linescan.behaviour.config import DEFAULT_BEHAVIOUR, BehaviourConfig
from linescan.behaviour.player import BEHAVIOURS, Player
from linescan.behaviour.situation import Situation, assess
from linescan.behaviour.wallplay import BackOut, Defend, Mouth, WallPush

__all__ = [
    "BEHAVIOURS",
    "DEFAULT_BEHAVIOUR",
    "Approach",
    "Arbiter",
    "Avoid",
    "BackOut",
    "Behaviour",
    "BehaviourConfig",
    "Chaser",
    "Defend",
    "Dribble",
    "Mouth",
    "Player",
    "Search",
    "Situation",
    "WallPush",
    "assess",
    "wheel_speeds",
]
