"""linescan.perception: the recognisers and what they provide (the :class:`Percept`)."""

from linescan.labels import label_runs_extent
from linescan.perception.base import Recogniser
from linescan.perception.distance import (
    DEFAULT_BALL_DISTANCE,
    BallDistance,
    BallDistanceSpec,
    attach_ball_distance,
    estimate_ball_distance,
)
from linescan.perception.registry import (
    PAPER_METHODS,
    RECOGNISERS,
    load_recogniser,
    make_recogniser,
)
from linescan.representations.percept import Percept

__all__ = [
    "DEFAULT_BALL_DISTANCE",
    "PAPER_METHODS",
    "RECOGNISERS",
    "BallDistance",
    "BallDistanceSpec",
    "Percept",
    "Recogniser",
    "attach_ball_distance",
    "estimate_ball_distance",
    "label_runs_extent",
    "load_recogniser",
    "make_recogniser",
]
