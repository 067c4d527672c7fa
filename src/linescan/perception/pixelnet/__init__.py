"""A learned pixel recogniser: a small 1-D convolutional network labels every pixel.

Each pixel's class (WALL, BALL, GOAL, ROBOT) is read from its neighbourhood by a stack of 1-D
convolutions: a first layer of width ``window`` and then ``kernel``-wide layers with the given
``dilations`` (dilation doubles the reach of each layer at the same cost), ReLU between them and
a 1 × 1 layer to the four class scores. A window MLP is the special case ``kernel=1``.

What makes it hold when the world changes:

- **Per-frame normalisation.** Beside each grey level and the frame's mean (a goal is dark
  whatever the light), the network sees the frame divided by its own mean and the frame
  standardised by its mean and spread, which an exposure gain or a brighter illumination that
  scales the whole frame leaves unchanged.
- **Augmentation from the camera model** at every training batch (:class:`AugmentSpec`,
  ``augment="camera"``, for a fit on a few frames): the labelled frames are left-right mirrored;
  some have a part stretched to the full width (balls cut by the border, nearer balls); their ball
  and wall pixels are scaled (a brighter or darker ball, darker walls); they are smeared by a box
  as a turn smears them during the exposure, multiplied by a gain and by a fresh fixed pattern
  (another camera's), given extra read noise, quantised to grey levels and clipped as the sensor
  does. A fit on rendered frames whose worlds already vary mirrors only (``augment="mirror"``).
- **Cut-and-paste between the frames** (``augment="splice"``, the default, for the paper's 110
  frames; :mod:`linescan.perception.pixelnet.splice`): balls painted out (no-ball frames), pasted
  at other widths and places (far, near, cut by the border, before a goal mouth), views of walls
  alone, before the camera's variations.

From the labels to the :class:`~linescan.representations.Percept`, the one-ball clean-up keeps
the run of BALL pixels with the largest summed ball probability and gives the other BALL pixels
their next most likely class.

One job a module, in the order the data flows:

- :mod:`~linescan.perception.pixelnet.network`: the layers, the per-pixel inputs, the forward
  pass and its gradients (float32 numpy matrix products over an im2col view).
- :mod:`~linescan.perception.pixelnet.splice` and
  :mod:`~linescan.perception.pixelnet.augmentation`: how each training batch is varied.
- :mod:`~linescan.perception.pixelnet.cleanup`: scores to labels, the one-ball clean-up as a
  loop kernel compiled by numba where it is installed (:mod:`linescan.jit`), and its numpy
  oracle :func:`one_ball`.
- :mod:`~linescan.perception.pixelnet.recogniser`: :class:`PixelNetRecogniser`, minibatch Adam
  (:class:`~linescan.perception.optim.Adam`) on the pixels' cross-entropy, and prediction on
  chunks of :data:`SCORE_CHUNK` frames (so that each layer's matrices stay in cache).
- :mod:`~linescan.perception.pixelnet.shipped`: the model files in
  :mod:`linescan.perception.pixelnet.models` and the recognisers that read them
  (``pixelnet-sim``, ``pixelnet-motion``).
"""

from linescan.perception.pixelnet.augmentation import (
    AUGMENT,
    AUGMENTATIONS,
    MIRROR_ONLY,
    SPLICE_AUGMENT,
    AugmentSpec,
    augment,
)
from linescan.perception.pixelnet.cleanup import one_ball
from linescan.perception.pixelnet.network import (
    N_CLASSES,
    N_FEATURES,
    TURN_INPUT_SCALE,
    Layer,
    frame_features,
    layer_shapes,
    log_softmax,
    multiply_adds,
    network_forward,
    network_gradients,
    network_inputs,
)
from linescan.perception.pixelnet.recogniser import LABEL_SET, SCORE_CHUNK, PixelNetRecogniser
from linescan.perception.pixelnet.shipped import (
    MOTION_MODEL,
    SHIPPED_MODEL,
    ShippedMotionPixelNet,
    ShippedPixelNet,
    load_shipped,
)
from linescan.perception.pixelnet.splice import NO_SPLICE, SpliceSpec

__all__ = [
    "AUGMENT",
    "AUGMENTATIONS",
    "LABEL_SET",
    "MIRROR_ONLY",
    "MOTION_MODEL",
    "NO_SPLICE",
    "N_CLASSES",
    "N_FEATURES",
    "SCORE_CHUNK",
    "SHIPPED_MODEL",
    "SPLICE_AUGMENT",
    "TURN_INPUT_SCALE",
    "AugmentSpec",
    "Layer",
    "PixelNetRecogniser",
    "ShippedMotionPixelNet",
    "ShippedPixelNet",
    "SpliceSpec",
    "augment",
    "frame_features",
    "layer_shapes",
    "load_shipped",
    "log_softmax",
    "multiply_adds",
    "network_forward",
    "network_gradients",
    "network_inputs",
    "one_ball",
]
