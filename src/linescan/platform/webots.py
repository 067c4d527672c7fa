"""The Webots-free half of a Webots controller for the ``khepera_k213`` world.

Webots' ``Camera.getImage()`` gives a camera's ``width × height`` image as BGRA bytes, four
per pixel (the K213's is 64 × 1; a line camera of another pixel count is as wide as it has
pixels); :func:`scanline_from_webots_image` turns them into the grey levels a recogniser reads,
the way Webots' own ``Camera.imageGetGray`` does (the integer mean of red, green and blue), for a
whole image at once. :func:`describe_percept` is the line the example controller prints each step.
"""

from __future__ import annotations

import numpy as np

from linescan.cameras import K213
from linescan.errors import InputError
from linescan.labels import labels_to_letters
from linescan.representations.percept import Percept

__all__ = ["BYTES_PER_PIXEL", "describe_percept", "scanline_from_webots_image", "webots_image"]

#: Webots camera images are BGRA: blue, green, red, alpha.
BYTES_PER_PIXEL = 4


def scanline_from_webots_image(
    image: bytes, width: int = K213.n_pixels, height: int = 1
) -> np.ndarray:
    """Grey levels of a Webots camera image, row 0.

    Parameters
    ----------
    image : bytes
        ``Camera.getImage()``: ``width · height · 4`` bytes, BGRA, row by row.
    width, height : int
        The camera's ``getWidth()`` and ``getHeight()``: its pixels and rows (default: the
        K213's 64 × 1).

    Returns
    -------
    numpy.ndarray of uint8, shape (1, width)
        ``(R + G + B) // 3`` per pixel, as ``Camera.imageGetGray`` computes it.

    Raises
    ------
    InputError
        When the byte count is not ``width · height · 4``.
    """
    expected = width * height * BYTES_PER_PIXEL
    if not isinstance(image, bytes | bytearray | memoryview) or len(image) != expected:
        size = len(image) if isinstance(image, bytes | bytearray | memoryview) else type(image)
        raise InputError(f"a {width}x{height} Webots image has {expected} bytes (BGRA); got {size}")
    pixels = np.frombuffer(image, dtype=np.uint8).reshape(height, width, BYTES_PER_PIXEL)
    rgb_sum = pixels[0, :, :3].sum(axis=1, dtype=np.int32)
    return (rgb_sum // 3).astype(np.uint8)[np.newaxis, :]


def webots_image(scanlines: np.ndarray) -> bytes:
    """The BGRA bytes Webots would give for a grey scanline of any camera, shape (n_pixels,)
    (for tests and replays)."""
    grey = np.asarray(scanlines, dtype=np.uint8).reshape(-1)
    pixels = np.stack([grey, grey, grey, np.full_like(grey, 255)], axis=1)
    return pixels.tobytes()


def describe_percept(percept: Percept, frame: int = 0) -> str:
    """One line for frame ``frame`` of ``percept``: Figure 4's letters, the ball and the goal."""
    parts = []
    if percept.labels is not None:
        parts.append(labels_to_letters(percept.labels[frame : frame + 1])[0])
    if percept.ball_seen[frame]:
        parts.append(f"ball at pixel {percept.ball_centre[frame]:.1f}")
    else:
        parts.append("no ball")
    if percept.goal_seen is not None:
        if percept.goal_seen[frame]:
            first, last = percept.goal_extent[frame].tolist()
            parts.append(f"goal {first}-{last}")
        else:
            parts.append("no goal")
    return "  ".join(parts)
