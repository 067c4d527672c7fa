"""The ball filter's numbers (:class:`BallTrackConfig`, its defaults and checks) and its codes.

:class:`TrackStatus` says how far a robot's track has got, :class:`Side` by which side of the
image the ball left the view. Every number the filter reads is a field of
:class:`BallTrackConfig`, with its default and its check beside it (the names of the fields are
also the names of the kernel's parameters, :mod:`linescan.modeling.ball_track.layout`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields
from enum import IntEnum

from linescan.errors import InputError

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

    Every field is a finite number ≥ 0; those in :attr:`POSITIVE` are > 0; ``confirm_hits`` is
    an int ≥ 1, ``coast_frames`` an int, and ``max_distance`` exceeds ``min_distance``.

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

    ball_diameter: float = 0.066
    camera_offset: float = 0.013
    bearing_noise: float = 0.01
    cut_bearing_noise: float = 0.03
    partial_bearing_noise: float = 0.5
    distance_noise: float = 0.4
    cut_distance_noise: float = 0.6
    blur_distance_noise: float = 0.05
    bearing_accel: float = 1.5
    distance_accel: float = 1.0
    slip: float = 0.02
    initial_bearing_rate_sd: float = 1.0
    initial_distance_rate_sd: float = 0.3
    max_bearing_rate: float = 6.0
    max_distance_rate: float = 1.5
    min_distance: float = 0.035
    max_distance: float = 1.3
    gate: float = 13.8
    confirm_hits: int = 3
    coast_frames: int = 4
    view_margin: float = 0.0
    coast_bearing_sd: float = 0.04
    max_bearing_sd: float = 0.8
    gate_bearing_sd: float = 0.3
    max_age: float = 6.0
    max_step_turn: float = 1.5
    max_step_time: float = 0.5
    confident_bearing_sd: float = 0.05
    image_lag: float = 0.010

    #: The fields that must be > 0 (a zero would divide, or take in nothing).
    POSITIVE = (
        "ball_diameter",
        "bearing_noise",
        "cut_bearing_noise",
        "distance_noise",
        "cut_distance_noise",
        "gate",
        "max_bearing_sd",
        "gate_bearing_sd",
        "max_age",
        "max_step_turn",
        "max_step_time",
        "confident_bearing_sd",
        "min_distance",
    )

    def __post_init__(self) -> None:
        for item in fields(self):
            value = getattr(self, item.name)
            if isinstance(value, bool) or not isinstance(value, int | float):
                raise InputError(f"BallTrackConfig.{item.name} must be a number; got {value!r}")
            if not math.isfinite(value) or value < 0:
                raise InputError(f"BallTrackConfig.{item.name} must be finite and ≥ 0; got {value}")
        for name in self.POSITIVE:
            if getattr(self, name) == 0:
                raise InputError(f"BallTrackConfig.{name} must be > 0")
        if not isinstance(self.confirm_hits, int) or self.confirm_hits < 1:
            raise InputError(
                f"BallTrackConfig.confirm_hits must be an int ≥ 1; got {self.confirm_hits!r}"
            )
        if not isinstance(self.coast_frames, int):
            raise InputError(
                f"BallTrackConfig.coast_frames must be an int; got {self.coast_frames!r}"
            )
        if self.max_distance <= self.min_distance:
            raise InputError("BallTrackConfig.max_distance must exceed min_distance")


#: The filter's defaults.
DEFAULT_BALL_TRACK = BallTrackConfig()
