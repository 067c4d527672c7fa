"""A plain top view of a match as an RGB array (the environment's ``render_mode="rgb_array"``)."""

from __future__ import annotations

from functools import lru_cache

import numpy as np

from linescan.world.config import DEFAULT_WORLD, WorldSpec
from linescan.world.geometry import field_contains, goal_box_contains

__all__ = ["PIXELS_PER_METRE", "top_view"]

#: Resolution of the top view.
PIXELS_PER_METRE = 200.0

_GRASS = (40, 120, 50)
_OUTSIDE = (200, 200, 200)
_GOAL = (25, 25, 25)
_BALL = (235, 215, 40)
_ROBOTS = ((40, 90, 220), (220, 60, 50))
_HEADING = (255, 255, 255)


@lru_cache(maxsize=4)
def _background(world: WorldSpec) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The empty field (H, W, 3) and the field coordinates of each pixel's centre (H, W) twice."""
    fld = world.field
    half_x = fld.half_length + fld.goal_depth
    half_y = fld.half_width
    width = round(2 * half_x * PIXELS_PER_METRE)
    height = round(2 * half_y * PIXELS_PER_METRE)
    x = (np.arange(width) + 0.5) / PIXELS_PER_METRE - half_x
    y = half_y - (np.arange(height) + 0.5) / PIXELS_PER_METRE  # row 0 at the top (+y)
    grid_x, grid_y = np.meshgrid(x, y)
    points = np.stack([grid_x, grid_y], axis=-1)
    image = np.empty((height, width, 3), dtype=np.uint8)
    image[:] = _OUTSIDE
    image[field_contains(points, 0.0, world)] = _GRASS
    image[goal_box_contains(points, 0.0, world)] = _GOAL
    for arr in (image, grid_x, grid_y):
        arr.flags.writeable = False
    return image, grid_x, grid_y


def top_view(
    robot_pose: np.ndarray, ball_xy: np.ndarray, world: WorldSpec = DEFAULT_WORLD
) -> np.ndarray:
    """Draw one match from above.

    Parameters
    ----------
    robot_pose : numpy.ndarray of float, shape (K, 3)
        Field-frame poses; robot 0 is blue, robot 1 red, each with a white line along its heading.
    ball_xy : numpy.ndarray of float, shape (2,)
    world : WorldSpec

    Returns
    -------
    numpy.ndarray of uint8, shape (H, W, 3)
        +x to the right, +y up; 200 pixels per metre.
    """
    background, grid_x, grid_y = _background(world)
    image = background.copy()
    ball_r = world.ball.radius
    inside = (grid_x - ball_xy[0]) ** 2 + (grid_y - ball_xy[1]) ** 2 <= ball_r**2
    image[inside] = _BALL
    radius = world.robot.radius
    for k, (x, y, heading) in enumerate(np.asarray(robot_pose, dtype=float)):
        dx, dy = grid_x - x, grid_y - y
        body = dx * dx + dy * dy <= radius * radius
        image[body] = _ROBOTS[k % len(_ROBOTS)]
        along = dx * np.cos(heading) + dy * np.sin(heading)
        across = -dx * np.sin(heading) + dy * np.cos(heading)
        line = body & (along > 0) & (np.abs(across) <= 1.0 / PIXELS_PER_METRE)
        image[line] = _HEADING
    return image
