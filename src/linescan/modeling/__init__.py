"""What the robot believes: its odometry pose and where the ball is, in its attack frame.

Modeling reads only the robot interface (:mod:`linescan.representations.robot`) and the recogniser's
:class:`~linescan.representations.percept.Percept`, never the simulator: the real robot has no world
model.
"""

from linescan.modeling.ball import BallBelief, BallMemory, ball_in_view, filling_the_view
from linescan.modeling.landmarks import goal_heading_error, label_span
from linescan.modeling.odometry import (
    Odometry,
    PoseBelief,
    integrate_arcs,
    wheel_turn,
    wrap_angle,
)

__all__ = [
    "BallBelief",
    "BallMemory",
    "Odometry",
    "PoseBelief",
    "ball_in_view",
    "filling_the_view",
    "goal_heading_error",
    "integrate_arcs",
    "label_span",
    "wheel_turn",
    "wrap_angle",
]
