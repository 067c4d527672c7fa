"""The K213's pinhole geometry: where each pixel looks, and where the camera is.

Pixel ``i`` looks at ``φ_i = atan(((31.5 - i) / 32) · tan(FOV / 2))`` left of the heading
(counter-clockwise positive), so pixel 0 is the left end of the image and the angles are not
evenly spaced: pixels are a little narrower towards the image borders.
"""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from linescan.world.config import DEFAULT_WORLD, CameraSpec, WorldSpec

__all__ = [
    "angle_to_pixel",
    "camera_position",
    "pixel_angles",
    "pixel_edges",
]


def _plane_scale(camera: CameraSpec) -> float:
    # Image-plane width of one pixel, in units of the focal length.
    return float(np.tan(camera.fov / 2.0)) / (camera.n_pixels / 2.0)


def pixel_angles(camera: CameraSpec = DEFAULT_WORLD.camera, guard: int = 0) -> np.ndarray:
    """Viewing angle of each pixel's centre ray, relative to the heading.

    Parameters
    ----------
    camera : CameraSpec
        The camera.
    guard : int
        Extra pixels continued beyond each image border at the same pinhole spacing (used by the
        motion blur to see what the turn brings into view); 0 for the image itself.

    Returns
    -------
    numpy.ndarray of float, shape (n_pixels + 2·guard,)
        Angles in radians, decreasing from left (positive) to right (negative); entry ``k`` is
        pixel ``k - guard``.
    """
    return _pixel_angles(camera, int(guard)).copy()


@lru_cache(maxsize=64)
def _pixel_angles(camera: CameraSpec, guard: int) -> np.ndarray:
    centre = (camera.n_pixels - 1) / 2.0
    index = np.arange(-guard, camera.n_pixels + guard, dtype=float)
    angles = np.arctan((centre - index) * _plane_scale(camera))
    angles.flags.writeable = False
    return angles


def pixel_edges(camera: CameraSpec = DEFAULT_WORLD.camera, guard: int = 0) -> np.ndarray:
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


def angle_to_pixel(
    angle: np.ndarray | float, camera: CameraSpec = DEFAULT_WORLD.camera
) -> np.ndarray:
    """Continuous pixel coordinate of a viewing angle (the inverse of the pinhole map).

    Parameters
    ----------
    angle : array_like of float, any shape
        Angles left of the heading, |angle| < π/2.

    Returns
    -------
    numpy.ndarray of float, same shape
        ``p`` such that pixel ``i`` spans ``[i, i + 1)``; the image is ``[0, n_pixels)``.
    """
    return camera.n_pixels / 2.0 - np.tan(angle) / _plane_scale(camera)


def camera_position(robot_pose: np.ndarray, world: WorldSpec = DEFAULT_WORLD) -> np.ndarray:
    """Where the camera is on the field for each robot pose.

    Parameters
    ----------
    robot_pose : numpy.ndarray of float, shape (..., 3)
        ``(x, y, θ)`` of the robot's centre and heading.
    world : WorldSpec
        Gives the camera's offset ahead of the centre.

    Returns
    -------
    numpy.ndarray of float, shape (..., 2)
        ``(x, y)`` of the camera.
    """
    pose = np.asarray(robot_pose, dtype=float)
    offset = world.camera.forward_offset
    heading = pose[..., 2]
    return np.stack(
        [pose[..., 0] + offset * np.cos(heading), pose[..., 1] + offset * np.sin(heading)], axis=-1
    )
