"""Random scenes on the field: robot poses and ball positions clear of the walls and each other.

Every draw comes from the ``rng`` given (an int is a seed, None seed 0), so a seed gives the same
scenes; positions are uniform over the field shrunk by the body's clearance (rejection from its
rectangle), and a point that lands on a robot already placed is drawn again.
"""

from __future__ import annotations

import math

import numpy as np

from linescan.errors import InputError
from linescan.validation import as_count, as_generator
from linescan.world.camera import camera_position
from linescan.world.config import DEFAULT_WORLD, WorldSpec
from linescan.world.geometry import field_contains
from linescan.world.scene import as_rows

__all__ = ["points_ahead", "sample_ball_positions", "sample_robot_poses"]


def points_ahead(
    rng: np.random.Generator,
    pose: np.ndarray,
    distance: tuple[float, float],
    half_angle: float,
    world: WorldSpec = DEFAULT_WORLD,
) -> np.ndarray:
    """Points at a camera distance in ``distance`` and a bearing within ±``half_angle``.

    Parameters
    ----------
    rng : numpy.random.Generator
        Draws the distances, then the bearings.
    pose : numpy.ndarray of float, shape (m, 3)
        The robots carrying the cameras.
    distance : tuple of float
        Least and greatest distance from the camera, metres (uniform).
    half_angle : float
        Greatest bearing off the heading, radians (uniform).
    world : WorldSpec
        Gives the camera's offset.

    Returns
    -------
    numpy.ndarray of float, shape (m, 2)
    """
    m = pose.shape[0]
    d = rng.uniform(*distance, size=m)
    bearing = pose[:, 2] + rng.uniform(-half_angle, half_angle, size=m)
    cam = camera_position(pose, world)
    return cam + d[:, None] * np.stack([np.cos(bearing), np.sin(bearing)], axis=1)


def _rng(rng: np.random.Generator | int | None) -> np.random.Generator:
    return as_generator(rng, "rng")[0]


def _uniform_in_field(
    n: int, clearance: float, rng: np.random.Generator, world: WorldSpec
) -> np.ndarray:
    """n points uniform over the field shrunk by ``clearance``, by rejection from its rectangle."""
    fld = world.field
    half = np.array([fld.half_length - clearance, fld.half_width - clearance])
    if np.any(half <= 0) or fld.diagonal_offset - math.sqrt(2.0) * clearance <= 0:
        raise InputError(f"clearance {clearance} m leaves no room on the field")
    out = np.empty((n, 2))
    filled = 0
    while filled < n:
        # The octagon fills ≥ 98 % of its rectangle; draw a little more than needed.
        want = n - filled
        cand = rng.uniform(-half, half, size=(want + want // 16 + 8, 2))
        cand = cand[field_contains(cand, clearance, world)][:want]
        out[filled : filled + len(cand)] = cand
        filled += len(cand)
    return out


def _avoid_centres(avoid: object, n: int) -> np.ndarray:
    """Robot centres to keep clear of, shape (n, K, 2), NaN for absent robots."""
    if avoid is None:
        return np.full((n, 0, 2), np.nan)
    if isinstance(avoid, list | tuple):
        parts = [as_rows(a, 3, "avoid", n, against="n is {n}")[:, np.newaxis, :2] for a in avoid]
        return np.concatenate(parts, axis=1) if parts else np.full((n, 0, 2), np.nan)
    arr = np.asarray(avoid, dtype=float)
    if arr.ndim == 3 and arr.shape[0] == n and arr.shape[2] == 3:
        return arr[..., :2]
    return as_rows(arr, 3, "avoid", n, against="n is {n}")[:, np.newaxis, :2]


def _clear_of(xy: np.ndarray, centres: np.ndarray, gap: float) -> np.ndarray:
    """(n,) whether each point is at least ``gap`` from every (non-NaN) centre of its frame."""
    if centres.shape[1] == 0:
        return np.ones(len(xy), dtype=bool)
    dist = np.hypot(*(xy[:, np.newaxis, :] - centres).transpose(2, 0, 1))
    return np.all(np.isnan(dist) | (dist >= gap), axis=1)


def _sample_clear(
    n: int,
    clearance: float,
    centres: np.ndarray,
    gap: float,
    rng: np.random.Generator,
    world: WorldSpec,
) -> np.ndarray:
    out = _uniform_in_field(n, clearance, rng, world)
    todo = np.flatnonzero(~_clear_of(out, centres, gap))
    for _ in range(1000):
        if todo.size == 0:
            return out
        out[todo] = _uniform_in_field(todo.size, clearance, rng, world)
        todo = todo[~_clear_of(out[todo], centres[todo], gap)]
    raise InputError("could not place every object clear of the robots (is the field too full?)")


def sample_robot_poses(
    n: int,
    rng: np.random.Generator | int | None = None,
    world: WorldSpec = DEFAULT_WORLD,
    avoid: object = None,
) -> np.ndarray:
    """Robot poses uniform over the field, the body clear of every wall, heading uniform.

    Parameters
    ----------
    n : int
        Number of poses.
    rng : numpy.random.Generator or int or None
        Source of every random draw (an int is a seed, None is seed 0).
    world : WorldSpec
        The field and the robot; the body keeps ``robot.wall_clearance`` (0.03 m) from every wall,
        the cut corners included.
    avoid : array_like, shape (n, 3) or (n, K, 3), or a sequence of (n, 3) arrays, optional
        Robots already placed, per frame (NaN rows ignored); the new body does not overlap them.

    Returns
    -------
    numpy.ndarray of float, shape (n, 3)
        ``(x, y, θ)``, θ ∈ [-π, π).
    """
    n = as_count(n, "n")
    gen = _rng(rng)
    clearance = world.robot.radius + world.robot.wall_clearance
    centres = _avoid_centres(avoid, n)
    xy = _sample_clear(n, clearance, centres, world.robot.diameter, gen, world)
    heading = gen.uniform(-math.pi, math.pi, size=n)
    return np.column_stack([xy, heading])


def sample_ball_positions(
    n: int,
    rng: np.random.Generator | int | None = None,
    world: WorldSpec = DEFAULT_WORLD,
    avoid: object = None,
) -> np.ndarray:
    """Ball positions uniform over the field, not touching a wall or a robot.

    Parameters
    ----------
    n : int
        Number of positions.
    rng : numpy.random.Generator or int or None
        Source of every random draw (an int is a seed, None is seed 0).
    world : WorldSpec
        The field and the ball.
    avoid : array_like, shape (n, 3) or (n, K, 3), or a sequence of (n, 3) arrays, optional
        Robot poses per frame (the camera carrier, an opponent; NaN rows ignored); ball ``i``
        keeps clear of the robots of frame ``i``.

    Returns
    -------
    numpy.ndarray of float, shape (n, 2)
    """
    n = as_count(n, "n")
    gen = _rng(rng)
    centres = _avoid_centres(avoid, n)
    gap = world.ball.radius + world.robot.radius
    return _sample_clear(n, world.ball.radius, centres, gap, gen, world)
