"""The pixel network's trainer (regime 2): the shipped model's hyper-parameters and its fit.

:func:`train_pixelnet` renders the frames of a training set
(:func:`~linescan.training.simulated.simulated_training_set`) and fits
:class:`~linescan.perception.pixelnet.PixelNetRecogniser` on them with :data:`SHIPPED_PARAMS`;
``linescan train`` calls it and writes the model the package ships.
"""

from __future__ import annotations

import numpy as np

from linescan.perception.pixelnet import PixelNetRecogniser
from linescan.training.sets import TRAINING, TrainingSpec
from linescan.training.simulated import simulated_training_set

__all__ = ["SHIPPED_PARAMS", "train_pixelnet"]

#: Hyper-parameters of the shipped model (regime 2).
SHIPPED_PARAMS: dict[str, object] = {
    "window": 5,
    "kernel": 3,
    "dilations": (1, 2, 4, 8, 16, 32),
    "channels": 24,
    "n_epochs": 12,
    "batch_size": 32,
    "learning_rate": 0.01,
    "copies": 1,
    "ball_weight": 1.0,
    "augment": "mirror",
    "seed": 0,
}


def train_pixelnet(
    seed: int = 0,
    n_frames: int | None = None,
    spec: TrainingSpec = TRAINING,
    params: dict[str, object] | None = None,
    quiet: bool = False,
) -> PixelNetRecogniser:
    """Fit the regime-2 pixel network: the shipped model for seed 0 and the defaults.

    Parameters
    ----------
    seed : int
        Seeds the training set (:func:`simulated_training_set`) and the fit.
    n_frames : int, optional
        Training frames (default ``spec.n_frames``).
    spec : TrainingSpec
        The training set (default the shipped model's).
    params : dict, optional
        Hyper-parameters overriding :data:`SHIPPED_PARAMS`.
    quiet : bool
        No progress bar.

    Returns
    -------
    PixelNetRecogniser
        Fitted; the same arguments give the same bytes.
    """
    # The hyper-parameters (and the sizes they give the network) are checked before any frame
    # is rendered.
    model = PixelNetRecogniser(**{**SHIPPED_PARAMS, "seed": seed, **(params or {})})
    frames = simulated_training_set(n_frames, seed, spec)
    x = frames.scanlines.astype(np.float64) / 255.0
    # A turn-input model learns from each frame's rate of turn (the simulator's, which the
    # encoders measure to within their slip).
    turn = frames.turn_rate if model.turn_input else None
    return model.fit_frames(x, frames.labels, quiet=quiet, turn_rate=turn)
