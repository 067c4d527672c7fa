"""Where the robot believes the ball is: located from one camera frame, remembered when unseen.

A frame gives the ball's bearing and, from its apparent width, its distance. With the pinhole
map (:mod:`linescan.optics`) the ball's first and last pixel have left and right edge angles
``a_l > a_r``; a sphere of radius ``r`` at distance ``d`` spans ``2·asin(r / d)``, so
``d = r / sin((a_l − a_r) / 2)`` and the bearing is ``(a_l + a_r) / 2``. A ball cut by an image
border shows only one true edge: its distance is then the remembered one (a cut ball is near, and
the width-based distance only an upper bound), and its centre lies ``asin(r / d)`` inside the
edge it shows. With the believed pose that is a position in the attack frame, which is kept when
the ball leaves the view (the robot turned away, or the ball is behind an opponent).

This is the simplest ball model: the last sighting, not a filtered track; with ``keep=False`` it
is no model at all (each frame judged alone), the baseline the ball models are measured against.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from linescan.errors import InputError
from linescan.optics import pixel_edges
from linescan.representations.percept import Percept
from linescan.representations.robot import RobotDescription

__all__ = ["BallBelief", "BallMemory", "ball_in_view", "filling_the_view"]


def ball_in_view(
    percept: Percept,
    description: RobotDescription,
    ball_radius: float,
    fallback_distance: np.ndarray,
    min_pixels: int = 1,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Bearing and distance of the ball in each frame, from its pixel extent.

    Parameters
    ----------
    percept : Percept
        The recogniser's answer for B frames; a percept without ``ball_extent`` (the neural
        network's) gives one-pixel balls at ``ball_centre``, whose distance is the fallback.
    description : RobotDescription
        The camera (``n_pixels``, ``fov``).
    ball_radius : float
        Radius of the ball, metres.
    fallback_distance : numpy.ndarray of float, shape (B,)
        Distance to use for a ball cut by an image border (the remembered one; NaN for none).
    min_pixels : int
        Narrower balls are taken for noise and not seen (a percept without extents is exempt).

    Returns
    -------
    seen : numpy.ndarray of bool, shape (B,)
    bearing : numpy.ndarray of float, shape (B,)
        Direction of the ball's centre from the heading, radians, left positive; NaN when unseen.
    distance : numpy.ndarray of float, shape (B,)
        Camera to ball centre, metres; NaN when unseen.
    """
    seen = np.asarray(percept.ball_seen, dtype=bool)
    n = description.n_pixels
    if percept.ball_extent is None:
        centre = np.where(seen, np.asarray(percept.ball_centre, dtype=float), 0.0)
        first = np.clip(np.floor(centre), 0, n - 1).astype(np.int64)
        last = np.clip(np.ceil(centre), 0, n - 1).astype(np.int64)
    else:
        extent = np.asarray(percept.ball_extent)
        first = np.clip(extent[:, 0], 0, n - 1)
        last = np.clip(extent[:, 1], 0, n - 1)
        seen = seen & (last - first + 1 >= min_pixels)
    edges = pixel_edges(description)
    left, right = edges[first], edges[last + 1]
    half_width = 0.5 * (left - right)
    # The widest a ball may look is the whole field of view: nearer, it fills the image.
    width_distance = ball_radius / np.sin(np.maximum(half_width, 1e-6))
    contact = ball_radius / np.sin(0.5 * description.fov)
    cut_left, cut_right = first == 0, last == n - 1
    cut = cut_left | cut_right
    remembered = np.where(np.isfinite(fallback_distance), fallback_distance, width_distance)
    distance = np.where(cut, np.minimum(width_distance, remembered), width_distance)
    distance = np.where(cut_left & cut_right, np.minimum(distance, contact), distance)
    # The ball cannot be nearer than touching the body.
    distance = np.maximum(distance, description.body_radius + ball_radius)
    inside = np.arcsin(np.clip(ball_radius / distance, 0.0, 1.0))
    bearing = 0.5 * (left + right)
    bearing = np.where(cut_left & ~cut_right, right + inside, bearing)
    bearing = np.where(cut_right & ~cut_left, left - inside, bearing)
    bearing = np.where(cut_left & cut_right, 0.0, bearing)
    return seen, np.where(seen, bearing, np.nan), np.where(seen, distance, np.nan)


def filling_the_view(
    extent: np.ndarray,
    bearing: np.ndarray,
    touching: np.ndarray,
    flank: np.ndarray,
    description: RobotDescription,
    ball_radius: float,
) -> np.ndarray:
    """Which sightings of a ball held against the body are a ball filling the whole view.

    A ball touching the front of the body spans ``2·asin(r / (R + r))`` (``R`` the body
    radius), wider than the camera's field: within ``asin(r / (R + r)) − fov / 2`` of the
    heading it fills the image, beyond it it shows one edge and presses on the flank's proximity
    sensor on its side. A recogniser that labels part of a ball filling the view as wall (the
    learned one does, most of all with a wall behind the ball) makes a sighting cut by one border
    with an edge inside the image: its bearing then lies beyond that limit although the flank
    sensor reads nothing. Such a sighting is a ball filling the view.

    Parameters
    ----------
    extent : numpy.ndarray of int, shape (B, 2)
        First and last ball pixel, ``(-1, -1)`` unseen.
    bearing : numpy.ndarray of float, shape (B,)
        The sightings' bearings (:func:`ball_in_view`), radians, left positive.
    touching : numpy.ndarray of bool, shape (B,)
        Robots pushing something with the front of the body.
    flank : numpy.ndarray of bool, shape (B, 2)
        Whether a proximity sensor on the left and on the right flank (beside the view, within
        the front) reads contact.
    description : RobotDescription
        The robots' body and camera.
    ball_radius : float
        Metres.

    Returns
    -------
    numpy.ndarray of bool, shape (B,)
        Sightings to take as a ball filling the view (bearing 0, touching the body).
    """
    extent = np.asarray(extent)
    n = description.n_pixels
    full = (extent[:, 0] == 0) & (extent[:, 1] == n - 1)
    seen = extent[:, 0] >= 0
    contact = description.body_radius + ball_radius
    limit = max(float(np.arcsin(min(ball_radius / contact, 1.0))) - 0.5 * description.fov, 0.0)
    flank = np.asarray(flank, dtype=bool)
    side_reads = np.where(np.asarray(bearing) > 0, flank[:, 0], flank[:, 1])
    with np.errstate(invalid="ignore"):
        beyond = np.abs(bearing) > limit
    return np.asarray(touching, dtype=bool) & seen & ~full & beyond & ~side_reads


@dataclass(frozen=True, eq=False)
class BallBelief:
    """Where B robots believe the ball is, in their attack frames.

    Attributes
    ----------
    position : numpy.ndarray of float, shape (B, 2)
        Believed ball centre ``(x, y)``; NaN rows where the ball was never seen since the last
        placement.
    seen : numpy.ndarray of bool, shape (B,)
        Whether the ball is in view now.
    age : numpy.ndarray of float, shape (B,)
        Seconds since the ball was last in view (0 when seen now, inf when never).
    bearing : numpy.ndarray of float, shape (B,)
        Direction of the believed ball from the believed heading, radians in ``[-π, π)``, left
        positive; NaN with no position.
    distance : numpy.ndarray of float, shape (B,)
        Distance from the robot to the believed ball, metres; NaN with no position.
    """

    position: np.ndarray
    seen: np.ndarray
    age: np.ndarray
    bearing: np.ndarray
    distance: np.ndarray

    @property
    def known(self) -> np.ndarray:
        """Whether the robot has any belief about the ball, shape (B,)."""
        return np.isfinite(self.position[:, 0])


class BallMemory:
    """The last sighting of the ball of B robots, kept in their attack frames.

    A recogniser's false balls come mostly from blurred frames (a turning robot) and are short-
    lived, so a sighting is taken only when it is plausible: while the robot turns slower than
    ``max_turn_rate``, on the pitch, and either near the current belief or seen ``confirm``
    frames running at one place. A belief that should be in view but has not been seen for
    ``vanish_time`` seconds is forgotten (the ball is not where it was believed).

    Parameters
    ----------
    description : RobotDescription
        The robots' camera.
    ball_diameter : float
        Diameter of the ball, metres (a rule of the game: 0.066 m).
    min_pixels : int
        Fewest ball pixels that count as a sighting (a ball across the whole pitch is wider).
    pitch_half : tuple of float, optional
        Half length and half width of the pitch: sightings beyond them are refused (default: no
        limit), except in a goal mouth.
    mouth_half_width : float
        Half width of the goal mouths: there a ball may lie up to a diameter past the goal
        line (a ball that rolled in slowly and stopped short of a goal).
    gate : float
        A sighting within this distance (metres) of the believed ball updates it at once.
    confirm : int
        Frames running a new sighting must be seen (within ``gate`` of each other).
    max_turn_rate : float
        Above this turn rate (rad/s) no sighting is taken.
    vanish_time : float
        Seconds a ball believed in view may go unseen before it is forgotten.
    keep : bool
        Keep the belief across frames (the default). Without it the memory judges each frame
        alone: a sighting is taken when it is plausible in that frame (``confirm`` does not
        apply), and a ball out of view is not believed anywhere: no ball model at all.
    """

    def __init__(
        self,
        description: RobotDescription,
        ball_diameter: float,
        min_pixels: int = 1,
        *,
        pitch_half: tuple[float, float] | None = None,
        gate: float = np.inf,
        confirm: int = 1,
        max_turn_rate: float = np.inf,
        vanish_time: float = np.inf,
        mouth_half_width: float = 0.0,
        keep: bool = True,
    ) -> None:
        if not ball_diameter > 0:
            raise InputError(f"ball_diameter must be > 0; got {ball_diameter!r}")
        self.description = description
        self.ball_radius = 0.5 * float(ball_diameter)
        self.min_pixels = int(min_pixels)
        limit = np.inf if pitch_half is None else np.asarray(pitch_half, dtype=float)
        # A ball centre beyond the walls (less a radius, plus as much again for the estimate's
        # error) is a false ball.
        self.limit = limit
        self.mouth_half_width = float(mouth_half_width)
        self.gate = float(gate)
        self.confirm = int(confirm)
        self.max_turn_rate = float(max_turn_rate)
        self.vanish_time = float(vanish_time)
        self.keep = bool(keep)
        self.reset()

    def reset(self) -> None:
        """Forget the ball."""
        self._position: np.ndarray | None = None
        self._seen_at = np.zeros(0)
        self._candidate = np.zeros((0, 2))
        self._candidate_count = np.zeros(0, dtype=np.int64)
        self._missed_since = np.zeros(0)

    def _start(self, n_robots: int) -> None:
        self._position = np.full((n_robots, 2), np.nan)
        self._seen_at = np.full(n_robots, -np.inf)
        self._candidate = np.full((n_robots, 2), np.nan)
        self._candidate_count = np.zeros(n_robots, dtype=np.int64)
        self._missed_since = np.full(n_robots, np.inf)

    def update(
        self,
        time: float,
        percept: Percept,
        pose: np.ndarray,
        placed: np.ndarray,
        turn_rate: np.ndarray | None = None,
        touching: np.ndarray | None = None,
        flank: np.ndarray | None = None,
    ) -> BallBelief:
        """Take in one frame per robot.

        Parameters
        ----------
        time : float
            The observation's time, seconds.
        percept : Percept
            The recogniser's answer for the B frames.
        pose : numpy.ndarray of float, shape (B, 3)
            Believed poses in the attack frames.
        placed : numpy.ndarray of bool, shape (B,)
            Robots placed at this observation: their old sighting is forgotten (a kick-off moves
            the ball).
        turn_rate : numpy.ndarray of float, shape (B,), optional
            The robots' turn rates (odometry), rad/s; default 0.
        touching : numpy.ndarray of bool, shape (B,), optional
            Robots whose front proximity sensors touch something: where the ball is believed
            within ``gate`` of the front of the body and not seen now, it is taken to be held
            there (pushed along), without counting as a sighting.
        flank : numpy.ndarray of bool, shape (B, 2), optional
            Whether a left and a right flank proximity sensor reads contact: with ``touching``,
            a sighting that the flank sensors say is a ball filling the view
            (:func:`filling_the_view`) is taken so, at bearing 0 touching the body.
        """
        n_robots = pose.shape[0]
        if len(percept) != n_robots:
            raise InputError(f"the percept has {len(percept)} frames for {n_robots} robots")
        if self._position is None:
            self._start(n_robots)
        position = self._position
        assert position is not None
        # Without a memory every frame starts from nothing: no belief, no candidate.
        self._forget(np.asarray(placed, dtype=bool) | (not self.keep))
        if not self.keep:
            self._candidate[:] = np.nan
            self._candidate_count[:] = 0
        seen, sighted = self._sighting(percept, pose, position, touching, flank)
        with np.errstate(invalid="ignore"):
            inside = np.all(np.abs(sighted) <= self.limit, axis=1)
            in_mouth = (np.abs(sighted[:, 1]) <= self.mouth_half_width) & (
                np.abs(sighted[:, 0]) <= self.limit[0] + 2.0 * self.ball_radius
                if np.ndim(self.limit)
                else True
            )
            seen &= inside | in_mouth
            steady = np.ones(n_robots, dtype=bool)
            if turn_rate is not None:
                steady = np.abs(np.asarray(turn_rate, dtype=float)) <= self.max_turn_rate
            near_belief = np.hypot(*(sighted - position).T) <= self.gate
            near_candidate = np.hypot(*(sighted - self._candidate).T) <= self.gate
        self._candidate_count = np.where(
            seen & steady, np.where(near_candidate, self._candidate_count + 1, 1), 0
        )
        self._candidate = np.where((seen & steady)[:, np.newaxis], sighted, np.nan)
        confirm = self.confirm if self.keep else 1
        taken = seen & steady & (near_belief | (self._candidate_count >= confirm))
        position[taken] = sighted[taken]
        self._seen_at[taken] = time
        if touching is not None:
            self._hold(pose, np.asarray(touching, dtype=bool) & ~taken)
        offset = position - pose[:, :2]
        believed_bearing = (np.arctan2(offset[:, 1], offset[:, 0]) - pose[:, 2] + np.pi) % (
            2.0 * np.pi
        ) - np.pi
        believed_distance = np.hypot(offset[:, 0], offset[:, 1])
        # Negative information: a ball that should fill part of the view but is not seen.
        with np.errstate(invalid="ignore"):
            in_view = (np.abs(believed_bearing) < 0.5 * self.description.fov - self._margin) & (
                believed_distance > self.ball_radius / np.sin(0.5 * self.description.fov)
            )
        # Only a steady frame can tell that the ball is not there (blurred ones are refused).
        missing = in_view & ~taken & steady
        self._missed_since = np.where(missing, np.minimum(self._missed_since, time), np.inf)
        vanished = time - self._missed_since > self.vanish_time
        self._forget(vanished)
        offset = position - pose[:, :2]
        return BallBelief(
            position=position.copy(),
            seen=taken,
            age=time - self._seen_at,
            bearing=np.where(vanished, np.nan, believed_bearing),
            distance=np.hypot(offset[:, 0], offset[:, 1]),
        )

    def _sighting(
        self,
        percept: Percept,
        pose: np.ndarray,
        position: np.ndarray,
        touching: np.ndarray | None,
        flank: np.ndarray | None,
    ) -> tuple[np.ndarray, np.ndarray]:
        """Whether each frame shows the ball, and where it puts it (attack frame), before the
        plausibility checks: a held ball the flank sensors say fills the view is taken so, and
        a cut ball is brought back onto the pitch along its ray."""
        previous = np.hypot(*(position - pose[:, :2]).T)
        seen, bearing, distance = ball_in_view(
            percept, self.description, self.ball_radius, previous, self.min_pixels
        )
        seen &= np.all(np.isfinite(pose), axis=1)
        if touching is not None and flank is not None and percept.ball_extent is not None:
            fills = filling_the_view(
                percept.ball_extent, bearing, touching, flank, self.description, self.ball_radius
            )
            bearing = np.where(fills, 0.0, bearing)
            distance = np.where(fills, self.description.body_radius + self.ball_radius, distance)
        direction = pose[:, 2] + bearing
        ray = np.column_stack([np.cos(direction), np.sin(direction)])
        if np.ndim(self.limit) and percept.ball_extent is not None:
            # A ball cut by the image border is at most as far as its width says; where that
            # is beyond a wall, it is nearer: at most where the ray leaves the pitch.
            extent = np.asarray(percept.ball_extent)
            cut = (extent[:, 0] == 0) | (extent[:, 1] == self.description.n_pixels - 1)
            with np.errstate(divide="ignore", invalid="ignore"):
                room = (np.sign(ray) * self.limit - pose[:, :2]) / ray
            reach = np.min(np.where(room > 0, room, np.inf), axis=1) - self.ball_radius
            distance = np.where(cut, np.minimum(distance, np.maximum(reach, 0.0)), distance)
        sighted = pose[:, :2] + distance[:, np.newaxis] * ray
        return seen, sighted

    @property
    def _margin(self) -> float:
        # A ball whose centre is this far inside the image border shows most of itself.
        return 2.0 * self.description.fov / self.description.n_pixels

    def _hold(self, pose: np.ndarray, touching: np.ndarray) -> None:
        """Move a ball believed just ahead of a touching robot to the front of its body."""
        assert self._position is not None
        reach = self.description.body_radius + self.ball_radius
        ahead = np.column_stack([np.cos(pose[:, 2]), np.sin(pose[:, 2])])
        front = pose[:, :2] + reach * ahead
        with np.errstate(invalid="ignore"):
            held = touching & (np.hypot(*(self._position - front).T) <= self.gate)
        self._position[held] = front[held]

    def _forget(self, rows: np.ndarray) -> None:
        assert self._position is not None
        self._position[rows] = np.nan
        self._seen_at[rows] = -np.inf
        self._missed_since[rows] = np.inf
