"""Training the pixel network on simulated frames (regime 2), seeded and reproducible.

The trainers, apart from the models they fit (:mod:`linescan.perception`):

* :mod:`~linescan.training.sets` — what a training set is made of (:class:`TrainingSpec`,
  :class:`WorldVariation`) and the named sets of ``linescan train --set``;
* :mod:`~linescan.training.simulated` — the frames of a set, rendered in worlds that differ from
  the default (illumination, reflectances, noise, exposure control, camera), with an opponent
  in view in a share of the still frames (:func:`simulated_training_set`);
* :mod:`~linescan.training.pixelnet` — the fit of
  :class:`~linescan.perception.pixelnet.PixelNetRecogniser` on them (:func:`train_pixelnet`,
  :data:`SHIPPED_PARAMS`); ``linescan train`` calls it and writes the model the package ships.

This layer sits above perception, the world and the data sets (it needs all three).
"""

from linescan.training.pixelnet import SHIPPED_PARAMS, train_pixelnet
from linescan.training.sets import (
    DEFAULT_WORLD_TRAINING,
    FAST_TURNS,
    MOTION_TRAINING,
    NEAR_BALLS,
    PLAYING_TRAINING,
    PRIOR_TRAINING,
    TRAINING,
    TRAINING_SETS,
    TrainingSpec,
    WorldVariation,
)
from linescan.training.simulated import opponents_in_view, random_world, simulated_training_set

__all__ = [
    "DEFAULT_WORLD_TRAINING",
    "FAST_TURNS",
    "MOTION_TRAINING",
    "NEAR_BALLS",
    "PLAYING_TRAINING",
    "PRIOR_TRAINING",
    "SHIPPED_PARAMS",
    "TRAINING",
    "TRAINING_SETS",
    "TrainingSpec",
    "WorldVariation",
    "opponents_in_view",
    "random_world",
    "simulated_training_set",
    "train_pixelnet",
]
