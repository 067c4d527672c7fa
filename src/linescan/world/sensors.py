"""The Khepera's other sensors: eight infra-red proximity sensors and the wheel encoders.

Both are vectorised over robots. The proximity sensors cast one ray each from their mount along
their direction (``ProximitySpec``) against the walls and goal boxes (the exact caster of
:mod:`~linescan.world.rays`, from anywhere in the field's outline, a goal box included), the
ball's circle and the other robots' circles; the reading falls linearly from ``max_reading`` at
contact to 0 at ``range``, with Gaussian noise of a share of the reading. The encoders count the
*commanded* wheel travel (what the wheels turned), in int64 position counters whose rounding
remainder is carried to the next step, so the counts drift from the body's true motion exactly
as the wheels slip.
"""

from __future__ import annotations

import numpy as np

from linescan.errors import InputError
from linescan.world.config import DEFAULT_WORLD, WorldSpec
from linescan.world.geometry import field_contains, outline_contains
from linescan.world.rays import cast_rays

__all__ = ["Encoders", "proximity_distance", "proximity_readings"]


def _mounts(robot_pose: np.ndarray, world: WorldSpec) -> tuple[np.ndarray, np.ndarray]:
    """Field-frame sensor positions (B, P, 2) and ray headings (B, P)."""
    prox = world.proximity
    mounts = np.asarray(prox.mounts, dtype=float)  # (P, 2): ahead, left
    heading = robot_pose[:, 2:3]
    cos_h, sin_h = np.cos(heading), np.sin(heading)
    x = robot_pose[:, 0:1] + cos_h * mounts[:, 0] - sin_h * mounts[:, 1]
    y = robot_pose[:, 1:2] + sin_h * mounts[:, 0] + cos_h * mounts[:, 1]
    return np.stack([x, y], axis=-1), heading + np.asarray(prox.angles)


def _circle_distance(
    origin: np.ndarray, direction: np.ndarray, centre: np.ndarray, radius: float
) -> np.ndarray:
    """Distance along rays to circles: 0 from inside, inf on a miss or for NaN circles.

    ``origin``/``direction`` (B, P, 2), ``centre`` (B, 2).
    """
    offset = origin - centre[:, np.newaxis, :]
    along = np.sum(offset * direction, axis=-1)
    gap2 = np.sum(offset * offset, axis=-1) - radius * radius
    with np.errstate(invalid="ignore"):
        disc = along * along - gap2
        hit = (disc >= 0.0) & (along < 0.0)
        dist = np.where(hit, -along - np.sqrt(np.where(hit, disc, 0.0)), np.inf)
        return np.where(gap2 <= 0.0, 0.0, dist)


def proximity_distance(
    robot_pose: np.ndarray,
    ball_xy: np.ndarray | None = None,
    others: np.ndarray | None = None,
    world: WorldSpec = DEFAULT_WORLD,
) -> np.ndarray:
    """How far each proximity sensor's ray travels to the first wall, ball or robot.

    Parameters
    ----------
    robot_pose : numpy.ndarray of float, shape (B, 3)
        Field-frame ``(x, y, θ)`` of the robots carrying the sensors.
    ball_xy : numpy.ndarray of float, shape (B, 2), optional
        The ball each robot's sensors may see (NaN rows or None: none).
    others : numpy.ndarray of float, shape (B, R, 2), optional
        Centres of the other robots each robot's sensors may see (NaN rows: none).
    world : WorldSpec

    Returns
    -------
    numpy.ndarray of float, shape (B, P)
        Metres from the mount; 0 where the mount already lies in a wall (a body pressed against
        it, by the solver's slop), in the ball or in a robot; inf for robots with nothing within
        a sensor's reach (``range`` beyond the farthest mount).
    """
    pose = np.asarray(robot_pose, dtype=float)
    prox = world.proximity
    dist = np.full((pose.shape[0], prox.n_sensors), np.inf)
    # Most robots have nothing within reach of any sensor: cast only for the others.
    near = _anything_near(pose, ball_xy, others, world)
    if not np.any(near):
        return dist
    rows = np.flatnonzero(near)
    origin, heading = _mounts(pose[rows], world)
    flat_origin = origin.reshape(-1, 2)
    wall, _, _ = cast_rays(flat_origin, heading.reshape(-1, 1), np.zeros(1), None, None, world)
    part = np.where(outline_contains(flat_origin, world), wall[:, 0], 0.0).reshape(heading.shape)
    direction = np.stack([np.cos(heading), np.sin(heading)], axis=-1)
    if ball_xy is not None:
        # The sensors sit near the ball's equator: its full radius.
        ball = np.asarray(ball_xy)[rows]
        np.minimum(part, _circle_distance(origin, direction, ball, world.ball.radius), out=part)
    if others is not None:
        for r in range(others.shape[1]):
            robot = _circle_distance(origin, direction, others[rows, r], world.robot.radius)
            np.minimum(part, robot, out=part)
    dist[rows] = part
    return dist


def _anything_near(
    pose: np.ndarray, ball_xy: np.ndarray | None, others: np.ndarray | None, world: WorldSpec
) -> np.ndarray:
    """(B,) whether a wall, the ball or a robot may lie within a sensor's reach of a robot."""
    prox = world.proximity
    mounts = np.asarray(prox.mounts, dtype=float)
    reach = float(np.hypot(mounts[:, 0], mounts[:, 1]).max()) + prox.range
    near = ~field_contains(pose[:, :2], reach, world)
    with np.errstate(invalid="ignore"):  # NaN rows (no ball, no robot) compare False
        if ball_xy is not None:
            gap = np.hypot(*(np.asarray(ball_xy) - pose[:, :2]).T)
            near |= gap <= reach + world.ball.radius
        if others is not None:
            gap = np.hypot(*(others - pose[:, np.newaxis, :2]).transpose(2, 0, 1))
            near |= np.any(gap <= reach + world.robot.radius, axis=1)
    return near


def proximity_readings(
    robot_pose: np.ndarray,
    ball_xy: np.ndarray | None = None,
    others: np.ndarray | None = None,
    rng: np.random.Generator | None = None,
    world: WorldSpec = DEFAULT_WORLD,
) -> np.ndarray:
    """The eight 10-bit proximity readings of each robot.

    ``max_reading · (1 − d / range)`` clipped to ``[0, max_reading]``, times
    ``1 + noise_std · N(0, 1)`` (one draw per sensor), rounded and clipped again.

    Parameters
    ----------
    robot_pose, ball_xy, others, world
        As :func:`proximity_distance`.
    rng : numpy.random.Generator, optional
        Source of the noise; None gives the noiseless reading.

    Returns
    -------
    numpy.ndarray of int16, shape (B, P)
    """
    prox = world.proximity
    dist = proximity_distance(robot_pose, ball_xy, others, world)
    reading = prox.max_reading * np.clip(1.0 - dist / prox.range, 0.0, 1.0)
    if rng is not None:
        reading *= 1.0 + prox.noise_std * rng.standard_normal(reading.shape)
    np.rint(reading, out=reading)
    np.clip(reading, 0, prox.max_reading, out=reading)
    return reading.astype(np.int16)


class Encoders:
    """Wheel position counters of B robots, in pulses of ``odometry.pulse_length``.

    Parameters
    ----------
    n_robots : int
    world : WorldSpec

    Attributes
    ----------
    counts : numpy.ndarray of int64, shape (B, 2)
        Left and right counters since the start.
    """

    def __init__(self, n_robots: int, world: WorldSpec = DEFAULT_WORLD) -> None:
        self._pulse = world.odometry.pulse_length
        self.counts = np.zeros((n_robots, 2), dtype=np.int64)
        # Travel (in pulses) not yet counted: the rounding of each step is carried, not lost.
        self._remainder = np.zeros((n_robots, 2))

    def advance(self, travel: np.ndarray) -> np.ndarray:
        """Count the wheels' commanded travel of one step.

        Parameters
        ----------
        travel : numpy.ndarray of float, shape (B, 2)
            Metres each wheel turned (negative backwards).

        Returns
        -------
        numpy.ndarray of int64, shape (B, 2)
            The counters after the step (a copy).
        """
        travel = np.asarray(travel, dtype=float)
        if travel.shape != self.counts.shape or not np.all(np.isfinite(travel)):
            raise InputError(f"travel must be finite with shape {self.counts.shape}")
        exact = travel / self._pulse + self._remainder
        whole = np.rint(exact)
        self._remainder = exact - whole
        self.counts += whole.astype(np.int64)
        return self.counts.copy()
