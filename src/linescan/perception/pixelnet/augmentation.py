"""How the pixel network's training frames are varied at every batch.

:class:`AugmentSpec` holds the ranges, from the camera model's own variations, widened: frames
mirrored left to right; some with a part stretched to the full width (:func:`zoom`: balls cut by
the border, nearer balls); ball and wall pixels scaled (a brighter or darker ball, darker walls);
a box smear as a turn makes during the exposure, a gain, a fresh fixed pattern (another
camera's), extra read noise, quantisation to grey levels and the sensor's clipping
(:func:`augment`). Cut-and-paste between the frames (:mod:`linescan.perception.pixelnet.splice`)
comes after the zoom and before the camera's variations. :data:`AUGMENTATIONS` names the three
recipes a recogniser's ``augment`` keyword picks; :func:`epoch_batches` deals an epoch's
augmented batches to the trainer.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from dataclasses import dataclass

import numpy as np

from linescan.labels import Label
from linescan.perception.pixelnet.splice import NO_SPLICE, SpliceSpec, splice

__all__ = [
    "AUGMENT",
    "AUGMENTATIONS",
    "MIRROR_ONLY",
    "SPLICE_AUGMENT",
    "AugmentSpec",
    "augment",
    "epoch_batches",
    "zoom",
]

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
        Balls painted out of frames and pasted into others
        (:mod:`linescan.perception.pixelnet.splice`), after the zoom and before the camera's
        variations.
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
#: between the frames (:class:`~linescan.perception.pixelnet.splice.SpliceSpec`'s defaults: no-ball
#: frames, balls at new widths and places, views of walls alone) instead of the zoom, drawn for a
#: whole epoch at once.
SPLICE_AUGMENT = AugmentSpec(wall_scale=(0.88, 1.4), splice=SpliceSpec(), whole_epoch=True)
#: ``augment`` keyword -> augmentation.
AUGMENTATIONS = {"camera": AUGMENT, "mirror": MIRROR_ONLY, "splice": SPLICE_AUGMENT}


def zoom(
    x: np.ndarray, y: np.ndarray, factor: np.ndarray, rng: np.random.Generator
) -> tuple[np.ndarray, np.ndarray]:
    """Stretch a random part ``P / factor`` wide of each frame to the full width.

    Grey levels are interpolated linearly, labels taken from the nearest source pixel.

    Parameters
    ----------
    x : numpy.ndarray of float32, shape (N, P)
        Grey levels.
    y : numpy.ndarray of int, shape (N, P)
        Their labels.
    factor : numpy.ndarray of float, shape (N,)
        How much each frame's part is stretched (1 keeps the frame).
    rng : numpy.random.Generator
        Draws where each part starts.

    Returns
    -------
    x : numpy.ndarray of float32, shape (N, P)
    y : numpy.ndarray of int, shape (N, P)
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
        x[zoomed], y[zoomed] = zoom(x[zoomed], y[zoomed], factor, rng)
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


def epoch_batches(
    x: np.ndarray,
    y: np.ndarray,
    order: np.ndarray,
    batch: int,
    rng: np.random.Generator,
    spec: AugmentSpec,
    inputs: Callable[[np.ndarray, np.ndarray], np.ndarray],
) -> Iterator[tuple[np.ndarray, np.ndarray]]:
    """One epoch's batches of augmented frames, as network inputs and labels.

    The frames ``order`` picks are augmented batch by batch or, with ``spec.whole_epoch``, all
    at once (a pasted ball's donor is then any frame of the epoch).

    Parameters
    ----------
    x : numpy.ndarray of float32, shape (N, P)
        The training frames' grey levels.
    y : numpy.ndarray of int8, shape (N, P)
        Their labels.
    order : numpy.ndarray of int, shape (M,)
        Rows of ``x`` in the order the epoch visits them (a row may recur).
    batch : int
        Frames per batch (the last may hold fewer).
    rng : numpy.random.Generator
        Source of every augmentation draw.
    spec : AugmentSpec
        The augmentation.
    inputs : callable
        ``inputs(frames, rows)``: the network inputs of augmented frames that came from rows
        ``rows`` of ``x`` (:func:`~linescan.perception.pixelnet.network.network_inputs`, with
        those rows' turn rates where the model reads one).

    Yields
    ------
    features : numpy.ndarray of float32, shape (B, P, F)
    labels : numpy.ndarray of int8, shape (B, P)
    """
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
