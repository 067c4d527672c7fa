"""The pixel network itself: its layers, its inputs, its forward pass and its gradients.

A stack of 1-D convolutions labels every pixel of a frame: a first layer of width ``window``
over the per-pixel inputs (:func:`frame_features`, and with a turn rate one more column:
:func:`network_inputs`), then ``kernel``-wide layers with the given dilations, ReLU between them
and a 1 × 1 layer to the :data:`N_CLASSES` class scores (:func:`layer_shapes`, :class:`Layer`).
Every weight and bias lives in one flat float32 vector, layer after layer
(:func:`n_parameters`, :func:`initial_parameters`). :func:`network_forward` and
:func:`network_gradients` are float32 numpy matrix products over an im2col view; nothing here
knows about files, training batches or percepts.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import NamedTuple

import numpy as np

from linescan.labels import Label

__all__ = [
    "N_CLASSES",
    "N_FEATURES",
    "TURN_INPUT_SCALE",
    "Layer",
    "frame_features",
    "initial_parameters",
    "layer_shapes",
    "log_softmax",
    "multiply_adds",
    "n_parameters",
    "network_forward",
    "network_gradients",
    "network_inputs",
]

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


def n_parameters(layers: Sequence[Layer]) -> int:
    """Length of the flat parameter vector: every layer's weights and biases."""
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


def initial_parameters(layers: Sequence[Layer], rng: np.random.Generator) -> np.ndarray:
    """He-normal weights (ReLU layers), zero biases.

    Parameters
    ----------
    layers : sequence of Layer
        :func:`layer_shapes`.
    rng : numpy.random.Generator
        Source of the weights, drawn layer after layer.

    Returns
    -------
    numpy.ndarray of float32, shape (n_parameters,)
    """
    flat = np.zeros(n_parameters(layers), dtype=np.float32)
    for layer, (weights, _) in zip(layers, _unpack(flat, layers), strict=True):
        fan_in = layer.width * (1 if layer.depthwise else layer.c_in)
        weights[...] = rng.standard_normal(weights.shape) * np.sqrt(2.0 / fan_in)
    return flat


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
