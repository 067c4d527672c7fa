"""The pixel network models the package ships, and the recognisers that read them.

The model files live in :mod:`linescan.perception.pixelnet.models` (JSON, loaded without running
code): :data:`SHIPPED_MODEL` (``pixelnet-sim``, ``linescan train``) and :data:`MOTION_MODEL`
(``pixelnet-motion``, ``linescan train --set playing --turn-input``). :func:`load_shipped` reads
one as a :class:`~linescan.perception.pixelnet.recogniser.PixelNetRecogniser`;
:class:`ShippedPixelNet` and :class:`ShippedMotionPixelNet` are the registered methods that take
no hyper-parameters and learn nothing.
"""

from __future__ import annotations

import functools
import json
from importlib import resources
from importlib.resources.abc import Traversable
from typing import ClassVar, cast

from linescan.errors import DataFileError
from linescan.perception.pixelnet.recogniser import PixelNetRecogniser

__all__ = [
    "MODELS_PACKAGE",
    "MOTION_MODEL",
    "SHIPPED_MODEL",
    "ShippedMotionPixelNet",
    "ShippedPixelNet",
    "load_shipped",
    "shipped_data",
]

#: The package that holds the shipped model files.
MODELS_PACKAGE = "linescan.perception.pixelnet.models"
#: File of the regime-2 model inside :data:`MODELS_PACKAGE` (``linescan train``).
SHIPPED_MODEL = "pixelnet-sim.json"
#: File of the model for a moving robot that knows its turn rate (``linescan train --set playing
#: --turn-input``).
MOTION_MODEL = "pixelnet-motion.json"


def _model_file(file: str) -> Traversable:
    """Where a shipped model file lies inside :data:`MODELS_PACKAGE`."""
    return resources.files(MODELS_PACKAGE) / file


@functools.cache
def shipped_data(file: str = SHIPPED_MODEL) -> dict:
    """The contents of a shipped model file, read once (the same dict on every call: copy it
    before changing it).

    Parameters
    ----------
    file : str
        :data:`SHIPPED_MODEL` (the default) or :data:`MOTION_MODEL`.

    Raises
    ------
    DataFileError
        When the file is missing or is not JSON.
    """
    source = _model_file(file)
    try:
        return json.loads(source.read_text())
    except (OSError, json.JSONDecodeError, UnicodeDecodeError) as exc:
        raise DataFileError(str(source), f"the shipped model cannot be read ({exc})") from None


def load_shipped(file: str = SHIPPED_MODEL) -> PixelNetRecogniser:
    """A model the package ships, trained on simulated frames (``linescan train``).

    Parameters
    ----------
    file : str
        :data:`SHIPPED_MODEL` (``pixelnet-sim``, the default) or :data:`MOTION_MODEL`
        (``pixelnet-motion``).

    Raises
    ------
    DataFileError
        When the file is missing or malformed.
    """
    source = str(_model_file(file))
    return cast(PixelNetRecogniser, PixelNetRecogniser.from_dict(shipped_data(file), source=source))


class ShippedPixelNet(PixelNetRecogniser):
    """The pixel network as shipped: trained on simulated frames, ready to predict.

    It takes no hyper-parameters: the architecture and weights are those of the shipped file
    (:data:`SHIPPED_MODEL`); ``fit`` learns nothing (it only validates its input), so that the
    benchmark scores the shipped model beside the methods fitted on ``paper-train``.
    """

    name: ClassVar[str] = "pixelnet-sim"
    learns: ClassVar[bool] = False
    #: The model file inside :mod:`linescan.perception.pixelnet.models`.
    shipped_file: ClassVar[str] = SHIPPED_MODEL

    def __init__(self) -> None:
        shipped = load_shipped(self.shipped_file)
        vars(self).update(vars(shipped))
        self.parameters_ = shipped.parameters_.copy()

    def check_params(self) -> None:
        """The shipped architecture's hyper-parameters (as :class:`PixelNetRecogniser`)."""
        PixelNetRecogniser.check_params(self)


class ShippedMotionPixelNet(ShippedPixelNet):
    """The shipped pixel network for a moving robot that knows how fast it turns.

    Trained with ``turn_input`` (|ω| as one more input,
    :data:`~linescan.perception.pixelnet.network.TURN_INPUT_SCALE`) on the ``playing`` set
    (:data:`linescan.training.PLAYING_TRAINING`: half of the chunks consecutive frames of robots
    playing and sweeping at up to the robot's fastest turn): give it each frame's rate of turn
    (:meth:`~PixelNetRecogniser.predict_turning`, or the tracking recogniser, which takes it from
    the encoders). :meth:`~linescan.perception.base.Recogniser.predict` takes the robot as
    standing still.
    """

    name: ClassVar[str] = "pixelnet-motion"
    shipped_file: ClassVar[str] = MOTION_MODEL
