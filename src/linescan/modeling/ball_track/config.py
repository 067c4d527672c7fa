"""The ball filter's numbers (:class:`BallTrackConfig`, its defaults and checks) and its codes.

:class:`TrackStatus` says how far a robot's track has got, :class:`Side` by which side of the
image the ball left the view. Every number the filter reads is a field of
:class:`BallTrackConfig`, with its default and its check beside it (the names of the fields are
also the names of the kernel's parameters, :mod:`linescan.modeling.ball_track.layout`).
"""

from __future__ import annotations

from dataclasses import dataclass
from enum import IntEnum

from linescan.errors import InputError
from linescan.validation import NON_NEGATIVE, POSITIVE, Count, check_fields, checked

__all__ = ["DEFAULT_BALL_TRACK", "BallTrackConfig", "Side", "TrackStatus"]


class TrackStatus(IntEnum):
    """How far a robot's ball track has got."""

    NONE = 0
    TENTATIVE = 1
    CONFIRMED = 2


class Side(IntEnum):
    """On which side of the image the ball left the view."""

    NONE = 0
    LEFT = 1
    RIGHT = -1


@dataclass(frozen=True)
class BallTrackConfig:
    """Every number of the ball filter, with its default (sources in ``docs/tracking.md``).

    Every field is a finite number ≥ 0, declared beside it (:func:`linescan.validation.checked`):
    the noises, the gate and the bounds of doubt and time are > 0, ``confirm_hits`` is an int
    ≥ 1, ``coast_frames`` an int; and ``max_distance`` exceeds ``min_distance``.

    Attributes
    ----------
    ball_diameter : float
        Diameter of the ball, metres (the rules' tennis ball: 0.066).
    camera_offset : float
        How far ahead of the robot's centre the camera sits, metres (K213: 0.013).
    bearing_noise : float
        Standard deviation of a measured bearing, radians (about one pixel: 0.01).
    cut_bearing_noise : float
        The same for a ball cut by the image border, whose centre is inferred from one edge.
    partial_bearing_noise : float
        Extra bearing deviation as a share of the ball's angular half-width (a recogniser may
        label only part of the ball).
    distance_noise : float
        Relative standard deviation of a distance read from the ball's width (share of the
        distance).
    cut_distance_noise : float
        The same for a cut ball, whose width is only a bound.
    blur_distance_noise : float
        Extra relative distance deviation per rad/s of turn (the blur widens the ball).
    bearing_accel, distance_accel : float
        Standard deviation of the white acceleration of bearing (rad/s²) and distance (m/s²)
        that the ego-motion does not explain.
    slip : float
        Relative standard deviation of each wheel's travel (wheel slip), for the odometry's error.
    initial_bearing_rate_sd, initial_distance_rate_sd : float
        Standard deviation of the rates of a new track (rad/s, m/s).
    max_bearing_rate, max_distance_rate : float
        Bounds the rate estimates are clipped to (rad/s, m/s).
    min_distance, max_distance : float
        Bounds of a believed distance, metres (the ball touching the camera; the pitch diagonal).
    gate : float
        χ² threshold of the Mahalanobis gate on the two-dimensional innovation (13.8: 99.9 %).
    confirm_hits : int
        Gated measurements that confirm a new track; also the consecutive refused measurements,
        each inside the gate of the one before, that restart a confirmed one.
    coast_frames : int
        Frames a confirmed track predicted in view is still believed in view without a
        measurement.
    view_margin : float
        A predicted bearing this far inside the edge of the field of view counts as in view
        (radians); beyond it the ball is out of view.
    coast_bearing_sd : float
        A track is believed in view only while its bearing deviation is at most this (radians).
    max_bearing_sd : float
        A track whose bearing deviation grows beyond this (radians) is reset.
    gate_bearing_sd : float
        A track whose bearing deviation exceeds this (radians) takes in no measurement: the
        next ball seen starts a new track (so wide a gate would take in false balls). It is
        still predicted, and says on which side the ball left, until ``max_bearing_sd``.
    max_age : float
        A track not measured for this long (seconds) is reset.
    max_step_turn : float
        A turn between two frames beyond this (radians) is taken as odd input (an encoder jump).
    max_step_time : float
        A gap between frames beyond this (seconds) resets the track.
    confident_bearing_sd : float
        Bearing deviation (radians) at which the confidence is one half.
    image_lag : float
        How long before the encoder reading the image is taken, seconds: the middle of the
        exposure, which ends with the control step (half the K213's 20 ms exposure: 0.010). A
        robot turning at ω sees the ball ``ω · image_lag`` radians away from where it is at
        the encoder reading (0.11 rad, 11 pixels, at 11 rad/s).
    """

    ball_diameter: float = checked(0.066, POSITIVE)
    camera_offset: float = checked(0.013, NON_NEGATIVE)
    bearing_noise: float = checked(0.01, POSITIVE)
    cut_bearing_noise: float = checked(0.03, POSITIVE)
    partial_bearing_noise: float = checked(0.5, NON_NEGATIVE)
    distance_noise: float = checked(0.4, POSITIVE)
    cut_distance_noise: float = checked(0.6, POSITIVE)
    blur_distance_noise: float = checked(0.05, NON_NEGATIVE)
    bearing_accel: float = checked(1.5, NON_NEGATIVE)
    distance_accel: float = checked(1.0, NON_NEGATIVE)
    slip: float = checked(0.02, NON_NEGATIVE)
    initial_bearing_rate_sd: float = checked(1.0, NON_NEGATIVE)
    initial_distance_rate_sd: float = checked(0.3, NON_NEGATIVE)
    max_bearing_rate: float = checked(6.0, NON_NEGATIVE)
    max_distance_rate: float = checked(1.5, NON_NEGATIVE)
    min_distance: float = checked(0.035, POSITIVE)
    max_distance: float = checked(1.3, NON_NEGATIVE)
    gate: float = checked(13.8, POSITIVE)
    confirm_hits: int = checked(3, Count(1))
    coast_frames: int = checked(4, Count(0))
    view_margin: float = checked(0.0, NON_NEGATIVE)
    coast_bearing_sd: float = checked(0.04, NON_NEGATIVE)
    max_bearing_sd: float = checked(0.8, POSITIVE)
    gate_bearing_sd: float = checked(0.3, POSITIVE)
    max_age: float = checked(6.0, POSITIVE)
    max_step_turn: float = checked(1.5, POSITIVE)
    max_step_time: float = checked(0.5, POSITIVE)
    confident_bearing_sd: float = checked(0.05, POSITIVE)
    image_lag: float = checked(0.010, NON_NEGATIVE)

    def __post_init__(self) -> None:
        check_fields(self)
        if self.max_distance <= self.min_distance:
            raise InputError("BallTrackConfig.max_distance must exceed min_distance")


#: The filter's defaults.
DEFAULT_BALL_TRACK = BallTrackConfig()
