"""The walls as constraints: what a robot knows of where it can be and of when it slips.

A believed position is odometry's sum of wheel travels, and the wheels slip most where the robot
pushes against a wall: odometry then believes it further on than it is, beyond the wall. Two
things a robot knows bound that error:

* the pitch's outline (the octagon of :class:`~linescan.representations.robot.PitchDescription`,
  the goal boxes behind the mouths included) bounds every body, so a belief beyond it is pulled
  back onto it (:func:`into_pitch`), which undoes the slip's error across the wall;
* a proximity sensor that reads contact in the direction the robot drives, with no ball there,
  says that the body presses an obstacle (:func:`pressing`): its wheels then slip, by an amount
  the robot cannot measure, and odometry believes only a share of their travel.
"""

from __future__ import annotations

import numpy as np

from linescan.modeling.odometry import wrap_angle
from linescan.representations.robot import PitchDescription, RobotDescription

__all__ = ["into_pitch", "off_pitch", "on_pitch", "pressing"]


def _limits(margin: float, pitch: PitchDescription) -> tuple[float, float, float]:
    """The pitch less ``margin``: half length, half width and the corner walls' ``|x| + |y|``."""
    diagonal = 0.5 * (pitch.length + pitch.width) - pitch.corner_cut - np.sqrt(2.0) * margin
    return 0.5 * pitch.length - margin, 0.5 * pitch.width - margin, diagonal


def off_pitch(points: np.ndarray, margin: float, pitch: PitchDescription) -> np.ndarray:
    """How far points (..., 2) lie beyond the pitch less ``margin`` (0 on it), metres.

    The sum of the excesses over the end walls, the side walls and the cut corners (the lines
    ``|x| + |y| = L/2 + W/2 − cut``); the goal boxes do not count as the pitch here.
    """
    half_length, half_width, diagonal = _limits(margin, pitch)
    x, y = np.abs(points[..., 0]), np.abs(points[..., 1])
    return (
        np.maximum(x - half_length, 0.0)
        + np.maximum(y - half_width, 0.0)
        + np.maximum(x + y - diagonal, 0.0)
    )


def on_pitch(points: np.ndarray, margin: float, pitch: PitchDescription) -> np.ndarray:
    """Whether points (..., 2) lie on the pitch at least ``margin`` from every wall."""
    return off_pitch(points, margin, pitch) <= 0.0


def into_pitch(points: np.ndarray, margin: float, pitch: PitchDescription) -> np.ndarray:
    """Points (..., 2) moved onto the pitch's outline less ``margin``, the goal boxes included.

    A point within it is kept; one beyond a side or end wall is moved straight back to it, one
    beyond a cut corner along the corner wall's normal; between the posts (``|y|`` at most
    half the mouth less ``margin``) the end wall is the goal box's back, ``goal_depth``
    further. NaN rows stay NaN.

    Parameters
    ----------
    points : numpy.ndarray of float, shape (..., 2)
        Attack-frame positions, metres.
    margin : float
        The body's radius: how far its centre keeps from every wall, metres.
    pitch : PitchDescription

    Returns
    -------
    numpy.ndarray of float, shape (..., 2)
    """
    points = np.asarray(points, dtype=float)
    half_length, half_width, diagonal = _limits(margin, pitch)
    sign = np.where(points < 0, -1.0, 1.0)
    x, y = np.abs(points[..., 0]), np.minimum(np.abs(points[..., 1]), half_width)
    in_box = y <= 0.5 * pitch.goal_width - margin
    end = half_length + np.where(in_box, pitch.goal_depth, 0.0)
    x = np.minimum(x, end)
    # Beyond a corner wall: back along its normal (1, 1)/√2, then into the box again.
    excess = 0.5 * np.maximum(x + y - diagonal, 0.0)
    x, y = np.minimum(x - excess, end), np.minimum(y - excess, half_width)
    return sign * np.stack([x, y], axis=-1)


def pressing(
    proximity: np.ndarray,
    forward: np.ndarray,
    ball_distance: np.ndarray,
    ball_bearing: np.ndarray,
    description: RobotDescription,
    *,
    reading: float,
    sector: float,
    ball_reach: float,
    ball_radius: float,
    ball_free: np.ndarray | None = None,
) -> np.ndarray:
    """Whether each robot's body presses an obstacle in the direction it drives, shape (B,).

    A sensor presses when it reads at least ``reading`` (a share of ``proximity_max``: the body
    all but touches), lies within ``sector`` of the direction of travel (ahead when ``forward``
    is positive, behind when negative; none when 0), and the ball does not explain it. A ball
    in the open (``ball_free``), believed within ``ball_reach`` of the robot's centre, explains
    the sensors within its disc's half-width (``asin(ball_radius / distance)``) plus half
    ``sector`` of its believed bearing: it moves with the robot that pushes it, and a ball held
    against the front sensors fills the image, so its bearing is rough. A ball by a wall or in a
    corner explains none: held there, it blocks the robot as the wall does.

    Parameters
    ----------
    proximity : numpy.ndarray of int, shape (B, n_proximity)
        The readings.
    forward : numpy.ndarray of float, shape (B,)
        The robot's travel along its heading over the step (its sign is what counts).
    ball_distance, ball_bearing : numpy.ndarray of float, shape (B,)
        The believed ball from the robot (NaN: none believed).
    description : RobotDescription
        ``proximity_angles`` and ``proximity_max``.
    reading, sector, ball_reach, ball_radius : float
        See above (a share, radians, metres, metres).
    ball_free : numpy.ndarray of bool, shape (B,), optional
        Whether each believed ball lies in the open (default: all do).
    """
    readings = np.asarray(proximity, dtype=np.float64) / description.proximity_max
    angles = np.asarray(description.proximity_angles, dtype=np.float64)
    direction = np.where(np.asarray(forward) < 0, np.pi, 0.0)
    off_travel = np.abs(wrap_angle(angles[np.newaxis, :] - direction[:, np.newaxis]))
    facing = (off_travel < sector) & (np.asarray(forward) != 0)[:, np.newaxis]
    if ball_free is None:
        ball_free = np.ones(readings.shape[0], dtype=bool)
    distance = np.asarray(ball_distance, dtype=np.float64)[:, np.newaxis]
    off_ball = angles[np.newaxis, :] - np.asarray(ball_bearing, dtype=np.float64)[:, np.newaxis]
    with np.errstate(invalid="ignore", divide="ignore"):
        # The ball's disc, widened by half the sector (its believed bearing is rough when it
        # fills the image and is held by the front sensors), covers the sensor's direction.
        half = np.arcsin(np.minimum(ball_radius / distance, 1.0)) + 0.5 * sector
        explained = (
            np.asarray(ball_free, dtype=bool)[:, np.newaxis]
            & (distance < ball_reach)
            & (np.abs(wrap_angle(off_ball)) < half)
        )
    return ((readings >= reading) & facing & ~explained).any(axis=1)
