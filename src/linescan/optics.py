"""The pinhole geometry of a line camera: where each pixel looks.

Shared by every stage (the simulator renders with it, perception and behaviour read bearings
with it), so it knows nothing of the world: a camera is a
:class:`~linescan.cameras.LineCameraSpec`, or anything that reads its ``n_pixels`` and ``fov``
(the world's :class:`~linescan.world.config.CameraSpec` and the
:class:`~linescan.representations.robot.RobotDescription` a controller gets both carry one).

Pixel ``i`` of ``n`` looks at ``φ_i = atan((((n - 1) / 2 - i) / (n / 2)) · tan(fov / 2))`` left of
the heading (counter-clockwise positive), so pixel 0 is the left end of the image and the angles
are not evenly spaced: pixels are a little narrower towards the image borders.
"""

from __future__ import annotations

from functools import lru_cache
from typing import Protocol

import numpy as np

__all__ = ["LineCamera", "angle_to_pixel", "pixel_angles", "pixel_edges"]


class LineCamera(Protocol):
    """What the pinhole map needs of a camera (a frozen, hashable dataclass)."""

    @property
    def n_pixels(self) -> int:
        """Pixels of the scanline."""

    @property
    def fov(self) -> float:
        """Horizontal field of view, radians."""


def _plane_scale(camera: LineCamera) -> float:
    # Image-plane width of one pixel, in units of the focal length.
    return float(np.tan(camera.fov / 2.0)) / (camera.n_pixels / 2.0)


def pixel_angles(camera: LineCamera, guard: int = 0) -> np.ndarray:
    """Viewing angle of each pixel's centre ray, relative to the heading.

    Parameters
    ----------
    camera : LineCamera
        The camera (``n_pixels``, ``fov``).
    guard : int
        Extra pixels continued beyond each image border at the same pinhole spacing (used by the
        motion blur to see what the turn brings into view); 0 for the image itself.

    Returns
    -------
    numpy.ndarray of float, shape (n_pixels + 2·guard,)
        Angles in radians, decreasing from left (positive) to right (negative); entry ``k`` is
        pixel ``k - guard``.
    """
    return _pixel_angles(camera.n_pixels, camera.fov, int(guard)).copy()


@lru_cache(maxsize=64)
def _pixel_angles(n_pixels: int, fov: float, guard: int) -> np.ndarray:
    centre = (n_pixels - 1) / 2.0
    index = np.arange(-guard, n_pixels + guard, dtype=float)
    angles = np.arctan((centre - index) * (float(np.tan(fov / 2.0)) / (n_pixels / 2.0)))
    angles.flags.writeable = False
    return angles


def pixel_edges(camera: LineCamera, guard: int = 0) -> np.ndarray:
    """Angles of the boundaries between pixels (pinhole cells).

    Returns
    -------
    numpy.ndarray of float, shape (n_pixels + 2·guard + 1,)
        Entry ``k`` is the left edge of pixel ``k - guard`` (and the right edge of the one before);
        decreasing.
    """
    half = camera.n_pixels / 2.0
    index = np.arange(-guard, camera.n_pixels + guard + 1, dtype=float)
    return np.arctan((half - index) * _plane_scale(camera))


def angle_to_pixel(angle: np.ndarray | float, camera: LineCamera) -> np.ndarray:
    """Continuous pixel coordinate of a viewing angle (the inverse of the pinhole map).

    Parameters
    ----------
    angle : array_like of float, any shape
        Angles left of the heading, |angle| < π/2.
    camera : LineCamera
        The camera (``n_pixels``, ``fov``).

    Returns
    -------
    numpy.ndarray of float, same shape
        ``p`` such that pixel ``i`` spans ``[i, i + 1)``; the image is ``[0, n_pixels)``.
    """
    return camera.n_pixels / 2.0 - np.tan(angle) / _plane_scale(camera)
