"""How the robot plays: avoid > dribble > approach > search, chosen by an arbiter.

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

__all__ = [
    "BEHAVIOURS",
    "DEFAULT_BEHAVIOUR",
    "Approach",
    "Arbiter",
    "Avoid",
    "Behaviour",
    "BehaviourConfig",
    "Chaser",
    "Dribble",
    "Player",
    "Search",
    "Situation",
    "assess",
    "wheel_speeds",
]
