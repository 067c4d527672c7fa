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
  frames; :mod:`linescan.perception.splice`): balls painted out (no-ball frames), pasted at
  other widths and places (far, near, cut by the border, before a goal mouth), views of walls
  alone, before the camera's variations.

From the labels to the :class:`~linescan.representations.Percept`, the one-ball clean-up keeps
the run of BALL pixels with the largest summed ball probability and gives the other BALL pixels
their next most likely class.

Training is minibatch Adam (:class:`~linescan.perception.optim.Adam`) on the pixels'
cross-entropy, with float32 numpy matrix products over an im2col view (:func:`network_forward`,
:func:`network_gradients`). Prediction runs the same forward pass on chunks of
:data:`SCORE_CHUNK` frames (so that each layer's matrices stay in cache), then the arg-max and
the one-ball clean-up in one loop kernel, compiled by numba where it is installed
(:mod:`linescan.jit`); the numpy :func:`one_ball` is its oracle in the tests.
"""

from __future__ import annotations

import functools
import json
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from importlib import resources
from typing import ClassVar, NamedTuple, cast

import numpy as np
from threadpoolctl import threadpool_limits

from linescan.cameras import LineCameraSpec
from linescan.errors import DataFileError, InputError, NotFittedError
from linescan.jit import jit, kernel, resolve_backend
from linescan.labels import Label
from linescan.perception.base import CAMERA_RESAMPLE, Recogniser, StateField, check_number
from linescan.perception.distance import attach_ball_distance
from linescan.perception.optim import Adam
from linescan.perception.splice import NO_SPLICE, SpliceSpec, splice
from linescan.progress import Progress
from linescan.representations.percept import Percept
from linescan.validation import as_array, as_count, as_scanlines, as_seed

__all__ = [
    "AUGMENT",
    "AUGMENTATIONS",
    "LABEL_SET",
    "MIRROR_ONLY",
    "MOTION_MODEL",
    "N_CLASSES",
    "N_FEATURES",
    "SCORE_CHUNK",
    "SHIPPED_MODEL",
    "SPLICE_AUGMENT",
    "AugmentSpec",
    "Layer",
    "PixelNetRecogniser",
    "ShippedMotionPixelNet",
    "ShippedPixelNet",
    "augment",
    "frame_features",
    "layer_shapes",
    "load_shipped",
    "multiply_adds",
    "network_forward",
    "network_gradients",
    "network_inputs",
    "one_ball",
]

#: The classes the network scores, in label-code order; saved with a model so that a model for
#: another label set is refused.
LABEL_SET = ",".join(label.name for label in Label)
#: Number of class scores.
N_CLASSES = len(Label)
#: Input features per pixel: the grey level itself and the frame's mean (a goal is dark whatever
#: the normalisation makes of it), the frame divided by its mean minus 1 and the frame standardised
#: (both blind to a gain on the whole frame), and a constant 1 that the zero padding turns into an
#: "inside the image" mark.
N_FEATURES = 5
#: A model with ``turn_input`` takes the robot's rate of turn during the exposure as one more
#: input on every pixel, |ω| over this rate (rad/s): the Khepera's fastest turn on the spot,
#: 2 · 0.30 m/s / 0.052 m, so that the input spans [0, 1] on the robot.
TURN_INPUT_SCALE = 11.5
#: Floor of a frame's mean and spread in the normalisation (grey levels on [0, 1]); a black or
#: flat frame stays finite.
_NORM_FLOOR = 1e-3
#: Bound on every learned weight accepted from a file (trained weights stay far below it).
MAX_WEIGHT = 1e3

#: Most pixels a model file may say its model was trained for (a sanity bound on the file).
MAX_MODEL_PIXELS = 65_536
#: The learning rate falls linearly from ``learning_rate`` to this fraction of it by the last step.
FINAL_RATE_FRACTION = 0.1
#: One grey level on [0, 1].
_GREY_STEP = 1.0 / 255.0


@dataclass(frozen=True)
class AugmentSpec:
    """How a training batch is varied (the camera model's own variations, widened).

    Ranges are ``(low, high)``, drawn uniformly per frame (the gain log-uniformly).

    Attributes
    ----------
    mirror : float
        Probability that a frame is mirrored left to right (the field is symmetric).
    zoom : float
        Share of frames replaced by a stretch of a part of them to the full width, as a narrower
        lens would see it: balls cut by the border, nearer balls, and frames of walls alone.
    zoom_factor : tuple of float
        How much that part is stretched.
    ball_scale, wall_scale : tuple of float
        Factor on the BALL (WALL) pixels' grey levels: a brighter or darker ball, lighter or
        darker walls.
    blur : float
        Share of frames smeared by a box as during a turn.
    blur_width : tuple of float
        Width of that box in pixels (4 rad/s for 20 ms smears about 8 pixels).
    gain : tuple of float
        Exposure gain on the whole frame (log-uniform).
    fixed_pattern_std : tuple of float
        Standard deviation of a fresh per-pixel gain ``1 + std · N(0, 1)`` (another camera).
    read_noise_std : tuple of float
        Extra additive Gaussian noise, full scale (the camera's own is 4/255).
    splice : SpliceSpec
        Balls painted out of frames and pasted into others (:mod:`linescan.perception.splice`),
        after the zoom and before the camera's variations.
    whole_epoch : bool
        Vary an epoch's copies of the frames in one call rather than batch by batch: a pasted
        ball's donor is then any frame of the epoch, and a fit on few frames pays the
        augmentation's fixed cost per call once an epoch (a fifth of a regime-1 fit's time).
    """

    mirror: float = 0.5
    zoom: float = 0.0
    zoom_factor: tuple[float, float] = (1.0, 3.0)
    ball_scale: tuple[float, float] = (0.85, 1.15)
    wall_scale: tuple[float, float] = (0.88, 1.02)
    blur: float = 0.4
    blur_width: tuple[float, float] = (1.0, 10.0)
    gain: tuple[float, float] = (0.75, 1.33)
    fixed_pattern_std: tuple[float, float] = (0.0, 0.04)
    read_noise_std: tuple[float, float] = (0.0, 10.0 / 255.0)
    splice: SpliceSpec = NO_SPLICE
    whole_epoch: bool = False


#: The augmentation of a fit on a few frames (``augment="camera"``).
AUGMENT = AugmentSpec(zoom=0.3)
#: Mirroring alone (``augment="mirror"``), for rendered sets whose worlds already vary.
MIRROR_ONLY = AugmentSpec(
    ball_scale=(1.0, 1.0),
    wall_scale=(1.0, 1.0),
    blur=0.0,
    gain=(1.0, 1.0),
    fixed_pattern_std=(0.0, 0.0),
    read_noise_std=(0.0, 0.0),
)
#: The augmentation of a fit on paper-train's 110 frames (``augment="splice"``, regime 1): the
#: camera's variations with walls up to 40 % brighter (a wall seen from near), and cut-and-paste
#: between the frames (:class:`~linescan.perception.splice.SpliceSpec`'s defaults: no-ball
#: frames, balls at new widths and places, views of walls alone) instead of the zoom, drawn for a
#: whole epoch at once.
SPLICE_AUGMENT = AugmentSpec(wall_scale=(0.88, 1.4), splice=SpliceSpec(), whole_epoch=True)
#: ``augment`` keyword -> augmentation.
AUGMENTATIONS = {"camera": AUGMENT, "mirror": MIRROR_ONLY, "splice": SPLICE_AUGMENT}


# -- the network ---------------------------------------------------------------------------------
class Layer(NamedTuple):
    """One convolution of the network.

    Attributes
    ----------
    width : int
        Taps (odd, centred on the pixel).
    dilation : int
        Pixels between taps.
    c_in, c_out : int
        Channels in and out.
    depthwise : bool
        Each channel convolved alone (``c_in == c_out``; weights (width, C), no ReLU after it: a
        1 × 1 layer mixes the channels next, the two making a depthwise-separable convolution).
        Otherwise every output channel sums over every input channel (weights
        (width·C_in, C_out)) and a ReLU follows, except after the last layer.
    """

    width: int
    dilation: int
    c_in: int
    c_out: int
    depthwise: bool = False

    @property
    def n_weights(self) -> int:
        """Weights of the layer (biases not counted)."""
        return self.width * self.c_in * (1 if self.depthwise else self.c_out)


def layer_shapes(
    window: int,
    kernel: int,
    dilations: Sequence[int],
    channels: int,
    separable: bool = False,
    extra_inputs: int = 0,
) -> list[Layer]:
    """The layers of a network.

    The first layer is ``window`` wide over :data:`N_FEATURES` + ``extra_inputs`` inputs, one
    per entry of ``dilations`` follows (``kernel`` wide; with ``separable`` a depthwise layer and
    a 1 × 1 layer each), and a 1 × 1 layer gives the :data:`N_CLASSES` scores.
    """
    layers = [Layer(window, 1, N_FEATURES + extra_inputs, channels)]
    for d in dilations:
        if separable:
            layers += [
                Layer(kernel, int(d), channels, channels, True),
                Layer(1, 1, channels, channels),
            ]
        else:
            layers.append(Layer(kernel, int(d), channels, channels))
    layers.append(Layer(1, 1, channels, N_CLASSES))
    return layers


def multiply_adds(layers: Sequence[Layer]) -> int:
    """Multiply-adds of the network per pixel (one per weight)."""
    return sum(layer.n_weights for layer in layers)


def _n_parameters(layers: Sequence[Layer]) -> int:
    return sum(layer.n_weights + layer.c_out for layer in layers)


def _unpack(flat: np.ndarray, layers: Sequence[Layer]) -> list[tuple[np.ndarray, np.ndarray]]:
    """Views of the flat parameter vector: ``(weights, bias (C_out,))`` per layer, the weights
    (width·C_in, C_out), or (width, C) for a depthwise layer."""
    out, at = [], 0
    for layer in layers:
        shape = (layer.width, layer.c_in) if layer.depthwise else (-1, layer.c_out)
        weights = flat[at : at + layer.n_weights].reshape(shape)
        at += layer.n_weights
        out.append((weights, flat[at : at + layer.c_out]))
        at += layer.c_out
    return out


def frame_features(scanlines: np.ndarray) -> np.ndarray:
    """The network's input: each pixel's grey level, and the frame normalised by its own statistics.

    Parameters
    ----------
    scanlines : numpy.ndarray of float, shape (N, P)
        Grey levels on [0, 1].

    Returns
    -------
    numpy.ndarray of float32, shape (N, P, 5)
        ``x``, the frame's mean, ``x / mean − 1``, ``(x − mean) / std`` and 1.
    """
    x = np.asarray(scanlines, dtype=np.float32)
    mean = np.maximum(x.mean(axis=1, keepdims=True), _NORM_FLOOR)
    spread = np.maximum(x.std(axis=1, keepdims=True), _NORM_FLOOR)
    out = np.empty((*x.shape, N_FEATURES), dtype=np.float32)
    out[:, :, 0] = x
    out[:, :, 1] = mean
    np.divide(x, mean, out=out[:, :, 2])
    out[:, :, 2] -= 1.0
    np.subtract(x, mean, out=out[:, :, 3])
    out[:, :, 3] /= spread
    out[:, :, 4] = 1.0
    return out


def _columns(x: np.ndarray, width: int, dilation: int) -> np.ndarray:
    """im2col: (N, P, C) -> (N·P, width·C), zero beyond the image (taps centred on the pixel)."""
    n, p, c = x.shape
    if width == 1:
        return x.reshape(n * p, c)
    pad = dilation * (width - 1) // 2
    padded = np.zeros((n, p + 2 * pad, c), dtype=x.dtype)
    padded[:, pad : pad + p] = x
    cols = np.empty((n, p, width, c), dtype=x.dtype)
    for tap in range(width):
        cols[:, :, tap] = padded[:, tap * dilation : tap * dilation + p]
    return cols.reshape(n * p, width * c)


def _uncolumns(
    grad_cols: np.ndarray, shape: tuple[int, int, int], width: int, dilation: int
) -> np.ndarray:
    """The adjoint of :func:`_columns`: (N·P, width·C) -> (N, P, C), overlapping taps summed."""
    n, p, c = shape
    if width == 1:
        return grad_cols.reshape(n, p, c)
    pad = dilation * (width - 1) // 2
    taps = grad_cols.reshape(n, p, width, c)
    padded = np.zeros((n, p + 2 * pad, c), dtype=grad_cols.dtype)
    for tap in range(width):
        padded[:, tap * dilation : tap * dilation + p] += taps[:, :, tap]
    return padded[:, pad : pad + p]


def _activated(layers: Sequence[Layer], index: int) -> bool:
    """Whether a ReLU follows layer ``index`` (not the last layer, not a depthwise one)."""
    return index < len(layers) - 1 and not layers[index].depthwise


def network_forward(
    features: np.ndarray,
    flat: np.ndarray,
    layers: Sequence[Layer],
    keep: bool = False,
) -> tuple[np.ndarray, list[tuple[np.ndarray, np.ndarray]]]:
    """Class scores of every pixel.

    Parameters
    ----------
    features : numpy.ndarray of float32, shape (N, P, 5)
        :func:`frame_features` of the frames.
    flat : numpy.ndarray of float32, shape (n_parameters,)
        Every weight and bias, layer after layer (weights row-major, as :class:`Layer` says).
    layers : sequence of Layer
        :func:`layer_shapes`.
    keep : bool
        Keep each layer's columns and pre-activation for :func:`network_gradients`.

    Returns
    -------
    scores : numpy.ndarray of float32, shape (N, P, 4)
        Unnormalised class log-probabilities.
    cache : list of (columns, pre-activation)
        Empty unless ``keep``.
    """
    n, p, _ = features.shape
    x = features
    cache = []
    for index, (layer, (weights, bias)) in enumerate(
        zip(layers, _unpack(flat, layers), strict=True)
    ):
        cols = _columns(x, layer.width, layer.dilation)
        if layer.depthwise:
            # (N·P, width, C) taps times each channel's own weights, summed over the taps.
            pre = np.einsum("rtc,tc->rc", cols.reshape(n * p, layer.width, -1), weights)
        else:
            pre = cols @ weights
        pre += bias
        if keep:
            cache.append((cols, pre))
        x = (np.maximum(pre, 0.0) if _activated(layers, index) else pre).reshape(n, p, layer.c_out)
    return x, cache


def network_gradients(
    features: np.ndarray,
    labels: np.ndarray,
    flat: np.ndarray,
    layers: Sequence[Layer],
    class_weight: np.ndarray | None = None,
) -> tuple[float, np.ndarray]:
    """Mean pixel cross-entropy and its gradient with respect to every parameter.

    Parameters
    ----------
    features : numpy.ndarray of float32, shape (N, P, 5)
    labels : numpy.ndarray of int, shape (N, P)
        True label codes.
    flat : numpy.ndarray of float32, shape (n_parameters,)
    layers : sequence of Layer
    class_weight : numpy.ndarray of float, shape (4,), optional
        Weight of a pixel of each class in the loss (default all 1).

    Returns
    -------
    loss : float
        ``Σ w_y · (−log softmax(scores)_y) / Σ w_y`` over the pixels.
    grad : numpy.ndarray of float32, shape (n_parameters,)
    """
    n, p, _ = features.shape
    scores, cache = network_forward(features, flat, layers, keep=True)
    log_prob = log_softmax(scores.reshape(n * p, N_CLASSES))
    target = labels.reshape(-1).astype(np.intp)
    weight = (
        np.ones(n * p, dtype=np.float32)
        if class_weight is None
        else np.asarray(class_weight, dtype=np.float32)[target]
    )
    total = float(weight.sum())
    rows = np.arange(n * p)
    loss = float(-(weight * log_prob[rows, target]).sum() / total)
    # d loss / d logits = w (softmax − onehot) / Σw
    delta = np.exp(log_prob)
    delta[rows, target] -= 1.0
    delta *= (weight / total)[:, None]
    grad = np.empty_like(flat)
    params = _unpack(flat, layers)
    grads = _unpack(grad, layers)
    for index in range(len(layers) - 1, -1, -1):
        layer = layers[index]
        cols, _ = cache[index]
        weights, _ = params[index]
        g_weights, g_bias = grads[index]
        g_bias[...] = delta.sum(axis=0)
        if layer.depthwise:
            taps = cols.reshape(n * p, layer.width, layer.c_in)
            g_weights[...] = np.einsum("rtc,rc->tc", taps, delta)
        else:
            np.dot(cols.T, delta, out=g_weights)
        if index == 0:
            break
        if layer.depthwise:
            grad_cols = (delta[:, None, :] * weights[None]).reshape(n * p, -1)
        else:
            grad_cols = delta @ weights.T
        grad_x = _uncolumns(grad_cols, (n, p, layer.c_in), layer.width, layer.dilation)
        delta = grad_x.reshape(n * p, layer.c_in)
        if _activated(layers, index - 1):
            delta = delta * (cache[index - 1][1] > 0.0)
    return loss, grad


def log_softmax(scores: np.ndarray) -> np.ndarray:
    """Log-probabilities of class scores along the last axis (any leading shape)."""
    shifted = scores - scores.max(axis=-1, keepdims=True)
    return shifted - np.log(np.exp(shifted).sum(axis=-1, keepdims=True))


def one_ball(scores: np.ndarray) -> np.ndarray:
    """Labels from class scores, with at most one run of BALL pixels a frame.

    The run kept is the one whose ball probabilities sum highest; every other BALL pixel takes
    its next most likely class.

    Parameters
    ----------
    scores : numpy.ndarray of float, shape (N, P, 4)
        Class scores (log-probabilities up to a constant per pixel).

    Returns
    -------
    numpy.ndarray of int8, shape (N, P)
    """
    n, p, _ = scores.shape
    labels = scores.argmax(axis=2).astype(np.int8)
    ball = labels == Label.BALL
    # A run starts where a BALL pixel follows a non-BALL one or opens a frame.
    starts = ball.copy()
    starts[:, 1:] &= ~ball[:, :-1]
    if starts.sum(axis=1).max(initial=0) <= 1:
        return labels  # no frame has two runs: nothing to choose (the common case)
    shifted = scores - scores.max(axis=2, keepdims=True)
    prob = np.exp(shifted)
    ball_prob = prob[:, :, Label.BALL] / prob.sum(axis=2)
    run_id = np.cumsum(starts.reshape(-1)).reshape(n, p) - 1
    flat_ids = run_id[ball]
    mass = np.bincount(flat_ids, weights=ball_prob[ball])
    run_frame = np.nonzero(starts)[0]
    # The best run of each frame: sort runs by (frame, mass) and take each frame's last.
    order = np.lexsort((mass, run_frame))
    last_of_frame = np.r_[run_frame[order][1:] != run_frame[order][:-1], True]
    keep = np.zeros(mass.shape[0], dtype=bool)
    keep[order[last_of_frame]] = True
    drop = ball.copy()
    drop[ball] = ~keep[flat_ids]
    if drop.any():
        runner_up = scores.copy()
        runner_up[:, :, Label.BALL] = -np.inf
        labels[drop] = runner_up.argmax(axis=2).astype(np.int8)[drop]
    return labels


# -- prediction: chunks and the one-ball kernel ---------------------------------------------------
#: Frames per numpy pass in prediction: each layer's im2col matrix of 64 frames (4,096 rows of up
#: to 72 floats) stays in the core's cache, where one pass over a large batch spends its time
#: moving memory (measured in docs/pixelnet.md: 64 frames a pass ran 2 to 4 times as fast as one
#: pass over 100,000).
SCORE_CHUNK = 64


@jit
def _one_ball_kernel(scores, labels):  # pragma: no cover - compiled
    """:func:`one_ball` frame by frame: arg-max labels, one run of BALL pixels kept."""
    n, p, n_classes = scores.shape
    ball = 1  # Label.BALL
    for frame in range(n):
        best_mass, best_start, best_end = -1.0, -1, -1
        start, mass = -1, 0.0
        for q in range(p + 1):
            top = 0
            if q < p:
                for c in range(1, n_classes):
                    if scores[frame, q, c] > scores[frame, q, top]:
                        top = c
                labels[frame, q] = top
            if q < p and top == ball:
                if start < 0:
                    start, mass = q, 0.0
                total = 0.0
                for c in range(n_classes):
                    total += np.exp(scores[frame, q, c] - scores[frame, q, ball])
                mass += 1.0 / total
            elif start >= 0:
                # Ties go to the later run, as in the numpy version's stable sort.
                if mass >= best_mass:
                    best_mass, best_start, best_end = mass, start, q
                start = -1
        for q in range(p):
            if labels[frame, q] == ball and not best_start <= q < best_end:
                top = -1
                for c in range(n_classes):
                    if c != ball and (top < 0 or scores[frame, q, c] > scores[frame, q, top]):
                        top = c
                labels[frame, q] = top


# -- augmentation --------------------------------------------------------------------------------
def _zoom(
    x: np.ndarray, y: np.ndarray, factor: np.ndarray, rng: np.random.Generator
) -> tuple[np.ndarray, np.ndarray]:
    """Stretch a random part ``P / factor`` wide of each frame to the full width.

    Grey levels are interpolated linearly, labels taken from the nearest source pixel.
    """
    n, p = x.shape
    width = p / factor
    first = rng.uniform(0.0, 1.0, size=n) * (p - width)
    # Source position of each output pixel centre, in pixel units of the input.
    source = first[:, None] + (np.arange(p) + 0.5)[None, :] * (width / p)[:, None] - 0.5
    source = np.clip(source, 0.0, p - 1.0)
    left = np.floor(source).astype(np.intp)
    right = np.minimum(left + 1, p - 1)
    t = (source - left).astype(np.float32)
    xl = np.take_along_axis(x, left, axis=1)
    xr = np.take_along_axis(x, right, axis=1)
    nearest = np.clip(np.rint(source).astype(np.intp), 0, p - 1)
    return xl + t * (xr - xl), np.take_along_axis(y, nearest, axis=1)


def _box_blur(x: np.ndarray, width: np.ndarray) -> np.ndarray:
    """Smear each frame by a box of ``width`` pixels (fractional ends weighted), edges held."""
    p = x.shape[1]
    reach = int(np.ceil(width.max() / 2.0)) + 1
    padded = np.concatenate(
        [np.repeat(x[:, :1], reach, axis=1), x, np.repeat(x[:, -1:], reach, axis=1)], axis=1
    )
    offsets = np.arange(-reach, reach + 1, dtype=np.float32)
    half = (width / 2.0)[:, None]
    # Weight of each offset: the box [-w/2, w/2] overlapping the pixel [o - 1/2, o + 1/2].
    kernel = np.clip(np.minimum(offsets + 0.5, half) - np.maximum(offsets - 0.5, -half), 0.0, 1.0)
    kernel /= kernel.sum(axis=1, keepdims=True)
    out = np.zeros_like(x)
    for k, offset in enumerate(range(-reach, reach + 1)):
        out += kernel[:, k : k + 1] * padded[:, reach + offset : reach + offset + p]
    return out


def augment(
    scanlines: np.ndarray,
    labels: np.ndarray,
    rng: np.random.Generator,
    spec: AugmentSpec = AUGMENT,
) -> tuple[np.ndarray, np.ndarray]:
    """A varied copy of labelled frames, as another camera in another light would see them.

    Parameters
    ----------
    scanlines : numpy.ndarray of float, shape (N, P)
        Grey levels on [0, 1].
    labels : numpy.ndarray of int, shape (N, P)
    rng : numpy.random.Generator
        Source of every draw.
    spec : AugmentSpec
        The ranges.

    Returns
    -------
    scanlines : numpy.ndarray of float32, shape (N, P)
        On [0, 1], quantised to grey levels.
    labels : numpy.ndarray of int8, shape (N, P)
    """
    n, p = scanlines.shape
    x = np.asarray(scanlines, dtype=np.float32).copy()
    y = np.asarray(labels, dtype=np.int8).copy()
    mirror = rng.random(n) < spec.mirror
    x[mirror] = x[mirror, ::-1]
    y[mirror] = y[mirror, ::-1]
    # Drawn only where zooming is asked for, so that a spec without it keeps the same stream.
    zoomed = rng.random(n) < spec.zoom if spec.zoom > 0 else np.zeros(n, dtype=bool)
    if zoomed.any():
        factor = rng.uniform(*spec.zoom_factor, size=int(zoomed.sum()))
        x[zoomed], y[zoomed] = _zoom(x[zoomed], y[zoomed], factor, rng)
    if spec.splice.active:
        x, y = splice(x, y, rng, spec.splice)
    scale = np.ones((n, p), dtype=np.float32)
    ball_scale = rng.uniform(*spec.ball_scale, size=(n, 1)).astype(np.float32)
    wall_scale = rng.uniform(*spec.wall_scale, size=(n, 1)).astype(np.float32)
    scale = np.where(y == Label.BALL, ball_scale, scale)
    scale = np.where(y == Label.WALL, wall_scale, scale)
    x *= scale
    blurred = rng.random(n) < spec.blur
    if blurred.any():
        width = rng.uniform(*spec.blur_width, size=int(blurred.sum())).astype(np.float32)
        x[blurred] = _box_blur(x[blurred], width)
    gain = np.exp(rng.uniform(*np.log(spec.gain), size=(n, 1))).astype(np.float32)
    pattern_std = rng.uniform(*spec.fixed_pattern_std, size=(n, 1))
    pattern = 1.0 + pattern_std * rng.standard_normal((n, p))
    noise = rng.uniform(*spec.read_noise_std, size=(n, 1)) * rng.standard_normal((n, p))
    x = x * gain * pattern.astype(np.float32) + noise.astype(np.float32)
    x = np.clip(np.round(x / _GREY_STEP) * _GREY_STEP, 0.0, 1.0).astype(np.float32)
    return x, y


def _epoch_batches(
    x: np.ndarray,
    y: np.ndarray,
    order: np.ndarray,
    batch: int,
    rng: np.random.Generator,
    spec: AugmentSpec,
    inputs: Callable[[np.ndarray, np.ndarray], np.ndarray],
) -> Iterator[tuple[np.ndarray, np.ndarray]]:
    """One epoch's batches: network inputs (B, P, F) and labels (B, P) of the frames ``order``
    picks, augmented batch by batch or, with ``spec.whole_epoch``, all at once; ``inputs``
    makes the inputs of augmented frames and the rows they came from."""
    if spec.whole_epoch:
        epoch_x, epoch_y = augment(x[order], y[order], rng, spec)
        features = inputs(epoch_x, order)
        for start in range(0, order.size, batch):
            yield features[start : start + batch], epoch_y[start : start + batch]
        return
    for start in range(0, order.size, batch):
        rows = order[start : start + batch]
        xb, yb = augment(x[rows], y[rows], rng, spec)
        yield inputs(xb, rows), yb


def network_inputs(scanlines: np.ndarray, turn_rate: np.ndarray | None = None) -> np.ndarray:
    """The network's inputs: :func:`frame_features`, and with a turn rate one more column.

    Parameters
    ----------
    scanlines : numpy.ndarray of float, shape (N, P)
        Grey levels on [0, 1].
    turn_rate : numpy.ndarray of float, shape (N,), optional
        The rate of turn during each frame's exposure, rad/s; the column is
        |ω| / :data:`TURN_INPUT_SCALE` on every pixel (zero padding marks the border as ever).

    Returns
    -------
    numpy.ndarray of float32, shape (N, P, N_FEATURES) or (N, P, N_FEATURES + 1)
    """
    features = frame_features(scanlines)
    if turn_rate is None:
        return features
    column = (np.abs(np.asarray(turn_rate, dtype=np.float64)) / TURN_INPUT_SCALE).astype(np.float32)
    turn = np.broadcast_to(column[:, np.newaxis, np.newaxis], (*features.shape[:2], 1))
    return np.concatenate([features, turn], axis=2)


# -- the recogniser ------------------------------------------------------------------------------
class PixelNetRecogniser(Recogniser):
    """Per-pixel labels from a small dilated 1-D convolutional network.

    Parameters
    ----------
    window : int
        Width of the first layer (odd).
    kernel : int
        Width of the hidden layers (odd; 1 makes a window MLP).
    dilations : sequence of int
        Dilation of each hidden layer.
    channels : int
        Channels of every hidden layer.
    separable : bool
        Each dilated layer depthwise-separable: a ``kernel``-wide convolution of each channel
        alone, then a 1 × 1 layer mixing the channels (``kernel + channels`` multiply-adds a
        channel instead of ``kernel · channels``).
    n_epochs : int
        Passes over the (augmented) training frames.
    batch_size : int
        Frames per Adam step.
    learning_rate : float
        Adam's step size at the start; it decays linearly to :data:`FINAL_RATE_FRACTION` of it
        by the last step.
    copies : int
        Augmented copies of each training frame per epoch (a small training set is seen
        ``copies`` times each epoch, each time varied anew).
    ball_weight : float
        Weight of a BALL pixel in the loss (the other classes weigh 1). Below 1 a ball is dearer
        to report: fewer false balls on views without one, more balls missed.
    augment : {"splice", "camera", "mirror"}
        How each batch is varied (:data:`AUGMENTATIONS`): cut-and-paste between the frames and
        the camera model's variations (:data:`SPLICE_AUGMENT`), the camera model's variations
        with a zoom (:data:`AUGMENT`), or mirroring alone.
    seed : int
        Seeds the initial weights, the batch order and the augmentation.
    backend : {"auto", "numba", "python"}
        Whether the one-ball kernel of prediction runs compiled or interpreted
        (:data:`~linescan.jit.BACKENDS`); the network itself is numpy either way.
    mirror_average : bool
        Score every frame twice, as seen and mirrored left to right (the field is symmetric), and
        add the two passes' log-probabilities pixel by pixel: twice the multiply-adds, in the
        same numpy passes (a single frame goes through as a batch of two).
    turn_input : bool
        The network also takes the robot's rate of turn during the exposure (the encoders give
        it), which sets the motion blur (:func:`network_inputs`). Such a model is fitted with
        each frame's turn rate (``fit_frames(..., turn_rate=)``, ``linescan train
        --turn-input``; the camera and splice augmentations make blur of their own, so it takes
        ``augment="mirror"``), and reads frames through :meth:`predict_turning`; plain
        :meth:`predict` takes the robot to stand still.

    Attributes
    ----------
    parameters_ : numpy.ndarray of float32, shape (n_parameters,)
        Every weight and bias (see :func:`network_forward`).
    n_pixels_ : int
        Pixels per frame the network was trained on.
    label_set_ : str
        The class names it scores, comma-separated (:data:`LABEL_SET`).
    training_loss_ : float
        Mean cross-entropy of the last epoch's batches.
    """

    name: ClassVar[str] = "pixelnet"
    learns: ClassVar[bool] = True
    #: Trained at one camera's angular pitch, it reads another's frames resampled onto it.
    camera_rule: ClassVar[str] = CAMERA_RESAMPLE

    def __init__(
        self,
        *,
        window: int = 5,
        kernel: int = 3,
        dilations: Sequence[int] = (1, 2, 4, 8),
        channels: int = 12,
        separable: bool = False,
        n_epochs: int = 400,
        batch_size: int = 32,
        learning_rate: float = 0.01,
        copies: int = 2,
        ball_weight: float = 1.0,
        augment: str = "splice",
        seed: int = 0,
        backend: str = "auto",
        mirror_average: bool = False,
        turn_input: bool = False,
    ) -> None:
        self.window = window
        self.kernel = kernel
        # A JSON file gives a list: kept as a tuple so that a loaded model equals the saved one.
        self.dilations = tuple(dilations) if isinstance(dilations, list) else dilations
        self.channels = channels
        self.separable = separable
        self.n_epochs = n_epochs
        self.batch_size = batch_size
        self.learning_rate = learning_rate
        self.copies = copies
        self.ball_weight = ball_weight
        self.augment = augment
        self.seed = seed
        self.backend = backend
        self.mirror_average = mirror_average
        self.turn_input = turn_input

    # -- hyper-parameters -------------------------------------------------------------------
    def check_params(self) -> None:
        """Widths odd and ≥ 1, counts ≥ 1, dilations ≥ 1, rates and weights > 0."""
        for name in ("window", "kernel"):
            width = as_count(getattr(self, name), f"{self.name}: {name}", minimum=1)
            if width % 2 == 0:
                raise InputError(f"{self.name}: {name} must be odd (centred taps); got {width}")
        if isinstance(self.dilations, (str, bytes)) or not isinstance(self.dilations, Sequence):
            raise InputError(
                f"{self.name}: dilations must be a sequence of ints; got {self.dilations!r}"
            )
        for d in self.dilations:
            as_count(d, f"{self.name}: dilation", minimum=1)
        for name in ("separable", "mirror_average", "turn_input"):
            if not isinstance(getattr(self, name), bool):
                raise InputError(
                    f"{self.name}: {name} must be true or false; got {getattr(self, name)!r}"
                )
        for name in ("channels", "n_epochs", "batch_size", "copies"):
            as_count(getattr(self, name), f"{self.name}: {name}", minimum=1)
        check_number(self.name, "learning_rate", self.learning_rate, minimum=0.0, strict=True)
        check_number(self.name, "ball_weight", self.ball_weight, minimum=0.0, strict=True)
        if self.augment not in AUGMENTATIONS:
            raise InputError(
                f"{self.name}: augment must be one of {sorted(AUGMENTATIONS)}; got {self.augment!r}"
            )
        if self.turn_input and self.augment != "mirror":
            raise InputError(
                f"{self.name}: turn_input takes augment='mirror' (the {self.augment!r}"
                " augmentation blurs frames without a turn rate to match); got"
                f" {self.augment!r}"
            )
        as_seed(self.seed, f"{self.name}: seed")
        resolve_backend(self.backend)

    @property
    def layers(self) -> list[Layer]:
        """The network's layers (:func:`layer_shapes`)."""
        return layer_shapes(
            int(self.window),
            int(self.kernel),
            self.dilations,
            int(self.channels),
            self.separable,
            extra_inputs=int(bool(self.turn_input)),
        )

    #: The learned state a model file may hold: the flat weight vector (its length set by the
    #: architecture), the pixel count and label set it was trained for, and the last loss.
    state_fields: ClassVar[dict[str, StateField]] = {
        "parameters_": StateField(shape=("n_parameters",), low=-MAX_WEIGHT, high=MAX_WEIGHT),
        "n_pixels_": StateField(kind="int", low=1, high=MAX_MODEL_PIXELS),
        "label_set_": StateField(kind="str"),
        "training_loss_": StateField(low=0.0),
    }

    def state_sizes(self) -> dict[str, int]:
        """The weight vector's length for this architecture."""
        return {"n_parameters": _n_parameters(self.layers)}

    def check_state(self) -> None:
        """Declared keys; pixel count and label set those of this library; weights finite."""
        super().check_state()
        if self.n_pixels_ != self.camera.n_pixels or isinstance(self.n_pixels_, bool):
            raise InputError(
                f"{self.name}: the model was trained for {self.n_pixels_!r} pixels, not the"
                f" {self.camera.n_pixels} of its camera {self.camera.describe()}"
            )
        if self.label_set_ != LABEL_SET:
            raise InputError(
                f"{self.name}: the model scores labels {self.label_set_!r}, not {LABEL_SET!r}"
            )
        flat = self.parameters_
        shape = (_n_parameters(self.layers),)
        if not isinstance(flat, np.ndarray) or flat.shape != shape:
            got = getattr(flat, "shape", type(flat).__name__)
            raise InputError(f"{self.name}: parameters_ must have shape {shape}; got {got}")
        if not np.issubdtype(flat.dtype, np.floating) or not np.all(np.isfinite(flat)):
            raise InputError(f"{self.name}: parameters_ must hold finite floats")
        if np.abs(flat).max() > MAX_WEIGHT:
            raise InputError(f"{self.name}: parameters_ exceed ±{MAX_WEIGHT:g}")
        self.parameters_ = flat.astype(np.float32)
        self.training_loss_ = check_number(self.name, "training_loss_", self.training_loss_)

    # -- learning ---------------------------------------------------------------------------
    def _initial_parameters(self, rng: np.random.Generator) -> np.ndarray:
        """He-normal weights (ReLU layers), zero biases."""
        layers = self.layers
        flat = np.zeros(_n_parameters(layers), dtype=np.float32)
        for layer, (weights, _) in zip(layers, _unpack(flat, layers), strict=True):
            fan_in = layer.width * (1 if layer.depthwise else layer.c_in)
            weights[...] = rng.standard_normal(weights.shape) * np.sqrt(2.0 / fan_in)
        return flat

    def _turn_rates(self, turn_rate: object, n: int) -> np.ndarray | None:
        """A turn_input model's per-frame turn rates (shape (n,), finite); None without one."""
        if not self.turn_input:
            if turn_rate is not None:
                raise InputError(f"{self.name}: turn_rate given to a model without turn_input")
            return None
        if turn_rate is None:
            raise InputError(f"{self.name}: a turn_input model needs each frame's turn_rate")
        rates = as_array(turn_rate, "turn_rate", dtype=np.float64)
        if rates.shape != (n,):
            raise InputError(f"turn_rate must have shape ({n},) for {n} frames; got {rates.shape}")
        if not np.all(np.isfinite(rates)):
            bad = int(np.flatnonzero(~np.isfinite(rates))[0])
            raise InputError(f"turn_rate is NaN or infinite (first in frame {bad})")
        return rates

    @staticmethod
    def _inputs(x: np.ndarray, turn: np.ndarray | None, rows: np.ndarray | slice) -> np.ndarray:
        """Network inputs of frames ``x``, which are rows ``rows`` of the turn rates ``turn``."""
        return network_inputs(x, None if turn is None else turn[rows])

    def _fit(self, scanlines: np.ndarray, labels: np.ndarray) -> None:
        # A step multiplies matrices of a few thousand rows: a second BLAS thread only waits on
        # the first (a fit ran 8 times slower with two on the shared 2-core machine).
        if self.turn_input:
            raise InputError(
                f"{self.name}: a turn_input model needs each frame's turn rate to fit; use"
                " fit_frames(scanlines, labels, turn_rate=...) or linescan train --turn-input"
            )
        with threadpool_limits(limits=1, user_api="blas"):
            self.fit_frames(scanlines, labels, quiet=True)

    def fit_frames(
        self,
        scanlines: np.ndarray,
        labels: np.ndarray,
        quiet: bool = True,
        turn_rate: np.ndarray | None = None,
    ) -> PixelNetRecogniser:
        """Fit on validated frames, with a progress bar unless ``quiet``.

        Parameters
        ----------
        scanlines : numpy.ndarray of float, shape (N, 64)
            Grey levels on [0, 1].
        labels : numpy.ndarray of int, shape (N, 64)
        quiet : bool
        turn_rate : numpy.ndarray of float, shape (N,), optional
            Each frame's rate of turn during its exposure, rad/s: needed with ``turn_input``,
            refused without it.

        Returns
        -------
        PixelNetRecogniser
            ``self``.
        """
        self.check_params()
        n = scanlines.shape[0]
        if n == 0:
            raise InputError(f"{self.name}: fit needs at least one frame")
        turn = self._turn_rates(turn_rate, n)
        rng = np.random.default_rng(int(self.seed))
        layers = self.layers
        flat = self._initial_parameters(rng)
        class_weight = np.ones(N_CLASSES)
        class_weight[Label.BALL] = float(self.ball_weight)
        per_epoch = n * int(self.copies)
        batch = int(self.batch_size)
        steps_per_epoch = max(1, -(-per_epoch // batch))
        total_steps = steps_per_epoch * int(self.n_epochs)
        optimiser = Adam([flat], float(self.learning_rate))
        spec = AUGMENTATIONS[self.augment]
        x = np.asarray(scanlines, dtype=np.float32)
        y = np.asarray(labels, dtype=np.int8)
        losses: list[float] = []
        with Progress(quiet=quiet) as bar:
            task = bar.add_task(f"{self.name}: fit", total_steps)
            for _ in range(int(self.n_epochs)):
                order = rng.permutation(per_epoch) % n
                losses = []
                for features, yb in _epoch_batches(
                    x, y, order, batch, rng, spec, lambda xb, rows: self._inputs(xb, turn, rows)
                ):
                    loss, grad = network_gradients(features, yb, flat, layers, class_weight)
                    # Linear decay: large steps early, a settled end.
                    done = optimiser.steps / total_steps
                    rate = float(self.learning_rate) * (1.0 - (1.0 - FINAL_RATE_FRACTION) * done)
                    optimiser.step([grad], rate)
                    losses.append(loss)
                    bar.advance(task)
        self.parameters_ = flat
        self.n_pixels_ = int(scanlines.shape[1])
        self.label_set_ = LABEL_SET
        self.training_loss_ = float(np.mean(losses))
        return self

    # -- prediction -------------------------------------------------------------------------
    def scores(self, scanlines: np.ndarray, turn_rate: np.ndarray | None = None) -> np.ndarray:
        """Class scores of every pixel, shape (N, 64, 4), of validated float scanlines.

        The frames go through :func:`network_forward` :data:`SCORE_CHUNK` at a time; with
        ``mirror_average``, half as many frames a pass, each beside its mirror image, and the
        scores are the sum of the two passes' log-probabilities. A ``turn_input`` model reads
        ``turn_rate`` (shape (N,), rad/s; standing still when None).
        """
        if scanlines.shape[1] != self.n_pixels_:
            raise InputError(
                f"{self.name}: the model takes {self.n_pixels_} pixels; got {scanlines.shape[1]}"
            )
        turn = None
        if self.turn_input:
            turn = np.zeros(scanlines.shape[0]) if turn_rate is None else turn_rate
        scores = np.empty((*scanlines.shape, N_CLASSES), dtype=np.float32)
        layers = self.layers
        mirrored = bool(self.mirror_average)
        step = SCORE_CHUNK // 2 if mirrored else SCORE_CHUNK
        for start in range(0, scanlines.shape[0], step):
            part = scanlines[start : start + step]
            rows = slice(start, start + step)
            if not mirrored:
                scores[rows], _ = network_forward(
                    self._inputs(part, turn, rows), self.parameters_, layers
                )
                continue
            m = part.shape[0]
            both_turn = None if turn is None else np.concatenate([turn[rows], turn[rows]])
            both, _ = network_forward(
                network_inputs(np.concatenate([part, part[:, ::-1]]), both_turn),
                self.parameters_,
                layers,
            )
            scores[rows] = log_softmax(both[:m]) + log_softmax(both[m:, ::-1])
        return scores

    def predict_turning(
        self, scanlines: object, turn_rate: object, camera: object = None
    ) -> Percept:
        """:meth:`predict` of frames taken while the robot turns.

        Parameters
        ----------
        scanlines : array_like, shape (N, n_pixels)
        turn_rate : array_like of float, shape (N,)
            Each frame's rate of turn during its exposure, rad/s (the encoders' Δθ over the
            control period); only a ``turn_input`` model reads it, the others ignore it.
        camera : LineCameraSpec or str, optional
            The camera that took them (default the fitted one); another camera's frames are
            resampled as :meth:`predict` does, each window with its frame's turn rate.

        Returns
        -------
        Percept
        """

        def label(frames: np.ndarray, rows: np.ndarray, seen_by: LineCameraSpec) -> Percept:
            turn = None
            if self.turn_input and turn_rate is not None:
                # Every scanline has its rows, in order: the last row counts them.
                n_frames = int(rows[-1]) + 1 if rows.size else 0
                turn = self._turn_rates(turn_rate, n_frames)[rows]
            return self._percept_of(self.scores(frames, turn), seen_by)

        return self._recognise(scanlines, camera, label)

    def predict_with_ball_probability(
        self, scanlines: object, turn_rate: object = None
    ) -> tuple[Percept, np.ndarray]:
        """:meth:`predict` (of the fitted camera) and each pixel's probability of being ball,
        from one forward pass: the optional evidence hook of
        :class:`~linescan.perception.tracking.TrackingRecogniser`. A ``turn_input`` model reads
        ``turn_rate`` (shape (N,), rad/s; standing still when None); the others ignore it.

        Returns
        -------
        tuple of Percept and numpy.ndarray of float, shape (N, 64)
            The percept and the softmax of :meth:`scores` in the ball's column.
        """
        if not self.is_fitted():
            raise NotFittedError(f"{self.name} must be fitted before predict")
        self.check_params()
        x = as_scanlines(scanlines, camera=self.camera)
        turn = None
        if self.turn_input and turn_rate is not None:
            turn = self._turn_rates(turn_rate, x.shape[0])
        scores = self.scores(x, turn)
        percept = attach_ball_distance(
            self._percept_of(scores, self.camera), self.ball_distance.for_camera(self.camera)
        )
        wide = scores.astype(np.float64)
        # p_ball = 1 / sum_c exp(score_c - score_ball), without overflow for a confident pixel.
        return percept, 1.0 / np.exp(wide - wide[..., Label.BALL : Label.BALL + 1]).sum(axis=-1)

    def _predict(self, scanlines: np.ndarray, camera: LineCameraSpec | None = None) -> Percept:
        return self._percept_of(self.scores(scanlines), camera)

    def _percept_of(self, scores: np.ndarray, camera: LineCameraSpec | None) -> Percept:
        labels = np.empty(scores.shape[:2], dtype=np.int8)
        kernel(_one_ball_kernel, self.backend)(scores, labels)
        return Percept.from_labels(labels, camera=camera or self.camera)


# -- the shipped models --------------------------------------------------------------------------
#: File of the regime-2 model inside :mod:`linescan.perception.models` (``linescan train``).
SHIPPED_MODEL = "pixelnet-sim.json"
#: File of the model for a moving robot that knows its turn rate (``linescan train --set playing
#: --turn-input``).
MOTION_MODEL = "pixelnet-motion.json"


@functools.cache
def _shipped_data(file: str = SHIPPED_MODEL) -> dict:
    source = resources.files("linescan.perception.models") / file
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
    source = str(resources.files("linescan.perception.models") / file)
    return cast(
        PixelNetRecogniser, PixelNetRecogniser.from_dict(_shipped_data(file), source=source)
    )


class ShippedPixelNet(PixelNetRecogniser):
    """The pixel network as shipped: trained on simulated frames, ready to predict.

    It takes no hyper-parameters: the architecture and weights are those of the shipped file
    (:data:`SHIPPED_MODEL`); ``fit`` learns nothing (it only validates its input), so that the
    benchmark scores the shipped model beside the methods fitted on ``paper-train``.
    """

    name: ClassVar[str] = "pixelnet-sim"
    learns: ClassVar[bool] = False
    #: The model file inside :mod:`linescan.perception.models`.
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

    Trained with ``turn_input`` (|ω| as one more input, :data:`TURN_INPUT_SCALE`) on the
    ``playing`` set (:data:`linescan.training.PLAYING_TRAINING`: half of the chunks consecutive
    frames of robots playing and sweeping at up to the robot's fastest turn): give it each frame's
    rate of turn (:meth:`~PixelNetRecogniser.predict_turning`, or the tracking recogniser, which
    takes it from the encoders). :meth:`~linescan.perception.base.Recogniser.predict` takes the
    robot as standing still.
    """

    name: ClassVar[str] = "pixelnet-motion"
    shipped_file: ClassVar[str] = MOTION_MODEL
