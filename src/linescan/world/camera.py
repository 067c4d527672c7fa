"""Where the robot's camera is on the field: its mounting applied to the robot's pose.

Where each pixel looks relative to the heading is the camera's own pinhole map
(:mod:`linescan.optics`, for any :class:`~linescan.cameras.LineCameraSpec`); what depends on the
robot is only where the camera sits, ``CameraSpec.forward_offset`` ahead of the robot's centre.
"""

from __future__ import annotations

import numpy as np

from linescan.world.config import DEFAULT_WORLD, WorldSpec

__all__ = ["camera_position"]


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
