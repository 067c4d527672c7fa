"""The robot's believed pose, integrated from its wheel encoders (dead reckoning).

Each control step the two wheels' encoder counters advance by some pulses; with the pulse length
and the wheel base of the :class:`~linescan.representations.robot.RobotDescription` that is a travel
``d_l, d_r`` of each wheel. Between two observations the wheel speeds are taken as constant, so
the robot drove an arc: it turned by ``Δθ = (d_r − d_l) / wheel_base`` and its centre moved by the
chord ``s · sinc(Δθ / 2)`` (``s = (d_l + d_r) / 2``) in the direction ``θ + Δθ / 2``. The arc is
exact for constant wheel speeds; a straight line is its ``Δθ = 0`` limit, with no special case.

The pose lives in the robot's *attack frame* (:class:`~linescan.representations.PitchDescription`):
+x towards the goal it attacks, so which goal to attack is simply where +x points. A robot's pose
is reset to its placement whenever the platform reports one (at the start and at each kick-off).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from linescan.errors import InputError
from linescan.jit import jit
from linescan.representations.robot import Observation, RobotDescription

__all__ = [
    "COUNTER_BITS",
    "Odometry",
    "PoseBelief",
    "counter_difference",
    "encoder_turn_rates",
    "integrate_arcs",
    "wheel_turn",
    "wrap_angle",
    "wrap_counts",
]


#: Width of a wheel's position counter (a Khepera's ``H`` answer is a signed 32-bit integer that
#: wraps around): encoder differences are taken modulo ``2**COUNTER_BITS``.
COUNTER_BITS = 32


def counter_difference(
    later: np.ndarray, earlier: np.ndarray, bits: int = COUNTER_BITS
) -> np.ndarray:
    """Pulses counted from ``earlier`` to ``later``, across a counter's rollover.

    A counter of ``bits`` bits wraps from its largest value to its smallest (``2**31 - 1`` to
    ``-2**31``); the difference is taken modulo ``2**bits`` into ``[-2**(bits-1), 2**(bits-1))``,
    so a wheel that turned less than half the counter's range between two reads is counted
    right whatever the counters read. Differences that small are returned unchanged.

    Parameters
    ----------
    later, earlier : numpy.ndarray of int, any shape (broadcast)
        Counter readings.
    bits : int
        The counters' width.

    Returns
    -------
    numpy.ndarray of int64
    """
    half = np.int64(1) << np.int64(bits - 1)
    raw = np.asarray(later, dtype=np.int64) - np.asarray(earlier, dtype=np.int64)
    return wrap_counts(raw, half)


@jit(inline=True)
def wrap_counts(pulses, half):
    """A raw counter difference taken into ``[-half, half)`` modulo ``2 · half``: the one formula
    of the rollover, for :func:`counter_difference` and the ball filter's compiled kernel
    (NaN stays NaN; a difference already in range is returned unchanged)."""
    return (pulses + half) % (2 * half) - half


def wrap_angle(angle: np.ndarray | float) -> np.ndarray:
    """Angles wrapped to ``[-π, π)``, any shape."""
    return (np.asarray(angle, dtype=np.float64) + np.pi) % (2.0 * np.pi) - np.pi


def wheel_turn(
    travel_left: np.ndarray | float, travel_right: np.ndarray | float, wheel_base: float
) -> np.ndarray | float:
    """The turn of the arc that two wheel travels describe, radians: ``(d_r − d_l) / wheel_base``.

    The package's one formula from the encoders to the turn: the odometry, the ball filter's
    compiled kernel (:mod:`linescan.modeling.ball_track.kernel`) and the tracking recogniser's
    turn rates (:func:`encoder_turn_rates`) all take it; a turn rate
    is this turn over the time of the step.

    Parameters
    ----------
    travel_left, travel_right : float or numpy.ndarray of float, any shape (broadcast)
        Each wheel's travel, metres (forward positive; pulses times the pulse length).
    wheel_base : float
        Distance between the wheels, metres.

    Returns
    -------
    float or numpy.ndarray of float
        Left (counter-clockwise) positive, the shape of the travels broadcast.
    """
    return (travel_right - travel_left) / wheel_base


def encoder_turn_rates(
    encoders: np.ndarray, time: np.ndarray, episode: np.ndarray, description: RobotDescription
) -> np.ndarray:
    """Each frame's rate of turn by the wheel encoders, rad/s (an episode's first frame at rest).

    Parameters
    ----------
    encoders : numpy.ndarray of int, shape (N, 2)
        Wheel counters (left, right) of each frame, episode after episode, in time order
        (differences across a counter's rollover are unwrapped, :func:`counter_difference`).
    time : numpy.ndarray of float, shape (N,)
    episode : numpy.ndarray of int, shape (N,)
    description : RobotDescription
        Pulse length and wheel base.

    Returns
    -------
    numpy.ndarray of float, shape (N,)
        The turn since the frame before over the time since it; 0 where there is none before in
        the episode, or no time between.
    """
    n = encoders.shape[0]
    rates = np.zeros(n)
    if n < 2:
        return rates
    same = episode[1:] == episode[:-1]
    travel = counter_difference(encoders[1:], encoders[:-1]) * description.pulse_length
    turned = wheel_turn(travel[:, 0], travel[:, 1], description.wheel_base)
    elapsed = np.diff(time)
    with np.errstate(divide="ignore", invalid="ignore"):
        rates[1:] = np.where(same & (elapsed > 0), turned / elapsed, 0.0)
    return rates


def integrate_arcs(pose: np.ndarray, wheel_travel: np.ndarray, wheel_base: float) -> np.ndarray:
    """Move poses along the arcs that two wheel travels describe.

    Parameters
    ----------
    pose : numpy.ndarray of float, shape (B, 3)
        ``(x, y, θ)`` before the move.
    wheel_travel : numpy.ndarray of float, shape (B, 2)
        Left and right wheel travel, metres (forward positive).
    wheel_base : float
        Distance between the wheels, metres.

    Returns
    -------
    numpy.ndarray of float, shape (B, 3)
        The poses after the move, headings wrapped to ``[-π, π)``.
    """
    travel = 0.5 * (wheel_travel[:, 0] + wheel_travel[:, 1])
    turn = wheel_turn(wheel_travel[:, 0], wheel_travel[:, 1], wheel_base)
    # np.sinc(u) = sin(πu)/(πu): the chord of an arc of length s turning by Δθ is s·sinc(Δθ/2).
    chord = travel * np.sinc(turn / (2.0 * np.pi))
    direction = pose[:, 2] + 0.5 * turn
    moved = np.empty_like(pose)
    moved[:, 0] = pose[:, 0] + chord * np.cos(direction)
    moved[:, 1] = pose[:, 1] + chord * np.sin(direction)
    moved[:, 2] = wrap_angle(pose[:, 2] + turn)
    return moved


@dataclass(frozen=True, eq=False)
class PoseBelief:
    """Where the robots believe they are, batched over B robots.

    Attributes
    ----------
    pose : numpy.ndarray of float, shape (B, 3)
        ``(x, y, θ)`` in each robot's attack frame (metres, radians in ``[-π, π)``); NaN rows for
        a robot never placed.
    speed : numpy.ndarray of float, shape (B,)
        Forward speed of the centre over the last control step, m/s.
    turn_rate : numpy.ndarray of float, shape (B,)
        Turn rate over the last control step, rad/s.
    placed : numpy.ndarray of bool, shape (B,)
        Whether the robot was (re)placed at this observation: its pose is its placement.
    """

    pose: np.ndarray
    speed: np.ndarray
    turn_rate: np.ndarray
    placed: np.ndarray

    def __len__(self) -> int:
        return int(self.pose.shape[0])


class Odometry:
    """Dead reckoning for B robots from successive observations.

    Parameters
    ----------
    description : RobotDescription
        Pulse length and wheel base of the robots.
    """

    def __init__(self, description: RobotDescription) -> None:
        self.description = description
        self._pose: np.ndarray | None = None
        self._encoders: np.ndarray | None = None
        self._time = 0.0

    def reset(self) -> None:
        """Forget every pose: the next observation starts afresh."""
        self._pose = None
        self._encoders = None

    @property
    def pose(self) -> np.ndarray:
        """The believed poses, shape (B, 3) (a copy; empty before the first observation)."""
        return np.zeros((0, 3)) if self._pose is None else self._pose.copy()

    def turn_by(self, change: np.ndarray) -> None:
        """Correct the believed headings by ``change`` (radians, shape (B,); NaN leaves a row)."""
        if self._pose is None:
            return
        change = np.nan_to_num(np.asarray(change, dtype=np.float64))
        self._pose[:, 2] = wrap_angle(self._pose[:, 2] + change)

    def move_by(self, change: np.ndarray) -> None:
        """Correct the believed positions by ``change`` (metres, shape (B, 2); NaN leaves a row)."""
        if self._pose is None:
            return
        self._pose[:, :2] += np.nan_to_num(np.asarray(change, dtype=np.float64))

    def counted_travel(self, observation: Observation) -> np.ndarray:
        """Each wheel's travel the encoders count since the last observation, metres (B, 2).

        Zero before the first observation; the belief is not changed.
        """
        encoders = np.asarray(observation.encoders, dtype=np.int64)
        if self._encoders is None or self._encoders.shape != encoders.shape:
            return np.zeros(encoders.shape, dtype=np.float64)
        return counter_difference(encoders, self._encoders) * self.description.pulse_length

    def update(
        self, observation: Observation, travel_share: np.ndarray | None = None
    ) -> PoseBelief:
        """Integrate the encoder counts since the last observation; reset to finite placements.

        The counts are unwrapped across a counter's rollover (:func:`counter_difference`).

        Parameters
        ----------
        observation : Observation
            The new observation of the B robots (B must not change between calls).
        travel_share : numpy.ndarray of float, shape (B,), optional
            Share of each robot's counted travel to believe (default: all of it): less where
            the wheels are known to slip (:func:`linescan.modeling.walls.pressing`).

        Returns
        -------
        PoseBelief
            The believed poses after this observation.

        Raises
        ------
        InputError
            When the number of robots changes or the encoders are not of shape (B, 2).
        """
        encoders = np.asarray(observation.encoders, dtype=np.int64)
        n_robots = len(observation)
        if encoders.shape != (n_robots, 2):
            raise InputError(f"encoders must have shape ({n_robots}, 2); got {encoders.shape}")
        if self._pose is None or self._encoders is None:
            self._pose = np.full((n_robots, 3), np.nan)
            self._encoders = encoders.copy()
            self._time = observation.time
        if self._pose.shape[0] != n_robots:
            raise InputError(
                f"odometry tracks {self._pose.shape[0]} robots; the observation has {n_robots}"
            )
        travel = self.counted_travel(observation)
        if travel_share is not None:
            share = np.asarray(travel_share, dtype=np.float64)
            if share.shape != (n_robots,):
                raise InputError(f"travel_share must have shape ({n_robots},); got {share.shape}")
            travel = travel * share[:, np.newaxis]
        before = self._pose
        pose = integrate_arcs(before, travel, self.description.wheel_base)
        elapsed = observation.time - self._time
        rate = 1.0 / elapsed if elapsed > 0 else 0.0
        speed = 0.5 * (travel[:, 0] + travel[:, 1]) * rate
        turn_rate = wheel_turn(travel[:, 0], travel[:, 1], self.description.wheel_base) * rate
        placement = np.asarray(observation.placement, dtype=np.float64)
        if placement.shape != (n_robots, 3):
            raise InputError(f"placement must have shape ({n_robots}, 3); got {placement.shape}")
        placed = np.all(np.isfinite(placement), axis=1)
        pose[placed] = placement[placed]
        pose[placed, 2] = wrap_angle(pose[placed, 2])
        self._pose = pose
        self._encoders = encoders.copy()
        self._time = observation.time
        return PoseBelief(pose=pose.copy(), speed=speed, turn_rate=turn_rate, placed=placed)
