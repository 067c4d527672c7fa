"""linescan.perception: the recognisers and what they provide (the :class:`Percept`)."""

from linescan.labels import label_runs_extent
from linescan.perception.base import Recogniser
from linescan.perception.percept import Percept
from linescan.perception.registry import (
    PAPER_METHODS,
    RECOGNISERS,
    load_recogniser,
    make_recogniser,
)

__all__ = [
    "PAPER_METHODS",
    "RECOGNISERS",
    "Percept",
    "Recogniser",
    "label_runs_extent",
    "load_recogniser",
    "make_recogniser",
]
