"""linescan: object recognition from a one-dimensional camera in robot football.

The package follows the flow of data: :mod:`linescan.world` (the simulated KheperaSot field and
the K213 camera) → :mod:`linescan.data` (labelled data sets and their files) →
:mod:`linescan.perception` (the recognisers) → :mod:`linescan.evaluation` (metrics and the
paper's Table 2).
"""

from linescan.errors import DataFileError, InputError, LinescanError, NotFittedError
from linescan.labels import LETTERS, DistanceClass, Label, Third

__version__ = "0.1.0"

__all__ = [
    "LETTERS",
    "DataFileError",
    "DistanceClass",
    "InputError",
    "Label",
    "LinescanError",
    "NotFittedError",
    "Third",
    "__version__",
]
