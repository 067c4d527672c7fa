"""The ball tracked across frames: a Kalman filter over bearing and distance, moved by odometry.

Each robot keeps a state ``(bearing, bearing rate, distance, distance rate)`` of the ball relative
to its camera, and its covariance. One step of :class:`BallTracker`:

1. **Ego-motion.** The wheel encoders say how the robot moved since the last frame: it turned by
   ``Δθ = (d_r − d_l) / wheel_base`` and its centre moved along the chord of that arc. The ball's
   believed point is moved into the new camera frame exactly (a rigid transform; the camera sits
   ``camera_offset`` ahead of the centre, so a turn also shifts near balls), and a ball the robot
   drives into is pushed ahead of its body, not passed through; the odometry's own error (wheel
   slip) is added to the covariance.
2. **The ball's own motion.** A constant-rate model: bearing and distance drift by their rates
   over the period, with white-acceleration process noise (the ball rolls and is pushed).
3. **Measurement.** The percept's ball extent gives a bearing and a distance
   (:func:`~linescan.modeling.ball.ball_in_view`; a ball cut by the image border gives its
   distance only as a bound, so it is trusted less, and so is a ball smeared by a fast turn).
   The image is taken ``image_lag`` before the encoder reading (mid-exposure), so the bearing
   is moved by the turn since; what the track says about the image (centre, extent, in view)
   is moved back.
4. **Gating.** The measurement updates the track only when its Mahalanobis distance to the
   prediction lies inside a χ² gate. A measurement outside the gate of a confirmed track is
   refused and kept as a candidate (moved by odometry like the track); only ``confirm_hits``
   consecutive refusals, each inside the gate of the one before, restart the track on the new
   ball (confirmed at once), so neither one false ball nor a run of different ones captures it.
   A new track is *tentative* until ``confirm_hits`` gated measurements confirm it. A track
   whose bearing deviation exceeds ``gate_bearing_sd`` takes in no measurement (its gate would
   take in false balls): the next ball seen starts a new track.
5. **Bookkeeping.** A confirmed track whose prediction lies in the field of view but that has
   gone ``coast_frames`` frames without a measurement is no longer believed in view; one that
   leaves the field of view remembers on which side and when (also after it is dropped as too
   uncertain or too old); one that grows too uncertain, or
   meets odd input (a NaN, an encoder jump no wheel can make, time running backwards), is reset,
   and the reset is reported. The output is never NaN.

Bearing and distance are filtered as two independent two-state filters (their coupling through
the ego-motion is small against the noise and is left to the process noise). One step is one
compiled loop over the B robots (numba; the same code runs as Python where numba is missing),
so that one robot's frame costs microseconds, not the overhead of dozens of tiny array calls.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields
from enum import IntEnum

import numpy as np

from linescan.errors import InputError
from linescan.jit import jit
from linescan.optics import pixel_edges
from linescan.representations.percept import Percept
from linescan.representations.robot import Observation, RobotDescription

__all__ = [
    "DEFAULT_BALL_TRACK",
    "BallTrack",
    "BallTrackConfig",
    "BallTracker",
    "Side",
    "TrackStatus",
]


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

    def __post_init__(self) -> None:
        for item in fields(self):
            value = getattr(self, item.name)
            if isinstance(value, bool) or not isinstance(value, int | float):
                raise InputError(f"BallTrackConfig.{item.name} must be a number; got {value!r}")
            if not math.isfinite(value) or value < 0:
                raise InputError(f"BallTrackConfig.{item.name} must be finite and ≥ 0; got {value}")
        positive = (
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
        for name in positive:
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


@dataclass(frozen=True, eq=False)
class BallTrack:
    """The tracked ball of B robots after one frame. Every array is finite.

    Attributes
    ----------
    status : numpy.ndarray of int8, shape (B,)
        :class:`TrackStatus` code: no track, tentative, confirmed.
    in_view : numpy.ndarray of bool, shape (B,)
        The ball is believed in view: a confirmed track inside the field of view, measured now
        or coasting (missed in at most ``coast_frames`` frames that should have shown it, its
        bearing known to ``coast_bearing_sd``).
    measured : numpy.ndarray of bool, shape (B,)
        This frame's percept gave a ball that the track took in (inside its gate).
    bearing : numpy.ndarray of float, shape (B,)
        Direction of the ball from the camera's axis, radians, left positive (0 without a track).
    bearing_rate : numpy.ndarray of float, shape (B,)
        The bearing's rate that the robot's own motion does not explain, rad/s.
    distance : numpy.ndarray of float, shape (B,)
        Camera to ball centre, metres (0 without a track).
    centre : numpy.ndarray of float, shape (B,)
        Pixel of the ball's centre, ``(first + last) / 2`` of its extent; outside ``[0, 63]``
        for a ball out of view (−1 without a track).
    extent : numpy.ndarray of int64, shape (B, 2)
        Predicted first and last pixel of the ball where ``in_view``; ``(-1, -1)`` otherwise.
    confidence : numpy.ndarray of float, shape (B,)
        0 (no track) to 1: confirmation times how sharply the bearing is known.
    left_side : numpy.ndarray of int8, shape (B,)
        :class:`Side` the ball left the view by, while it is out of view, also after its track
        was dropped as too vague or too old (until a new track starts, odd input or a
        placement); NONE otherwise.
    since_left : numpy.ndarray of float, shape (B,)
        Seconds since it left the view, while ``left_side`` says where (0 otherwise).
    since_seen : numpy.ndarray of float, shape (B,)
        Seconds since the last measurement (0 without a track).
    reset : numpy.ndarray of bool, shape (B,)
        The track was reset at this frame (odd input, lost, or too uncertain).
    bearing_sd : numpy.ndarray of float, shape (B,)
        Standard deviation of the believed bearing, radians (0 without a track).
    hits : numpy.ndarray of int64, shape (B,)
        Measurements the track has taken in since it started (1 at a track's first frame; a
        track restarted on agreeing refused balls counts those); 0 without a track.
    """

    status: np.ndarray
    in_view: np.ndarray
    measured: np.ndarray
    bearing: np.ndarray
    bearing_rate: np.ndarray
    distance: np.ndarray
    centre: np.ndarray
    extent: np.ndarray
    confidence: np.ndarray
    left_side: np.ndarray
    since_left: np.ndarray
    since_seen: np.ndarray
    reset: np.ndarray
    bearing_sd: np.ndarray
    hits: np.ndarray

    def __len__(self) -> int:
        return int(self.status.shape[0])

    @classmethod
    def _unchecked(cls, **fields: np.ndarray) -> BallTrack:
        """The track of these fields, without the frozen dataclass's ``object.__setattr__`` per
        field: a robot's update is a hot path of the control loop."""
        track = cls.__new__(cls)
        track.__dict__.update(fields)
        return track


# Layout of the float state of a robot's track (one row of BallTracker._state).
# The candidate (_CAND_*) is the last measurement a confirmed track refused, moved by odometry
# since: a second refused measurement consistent with it restarts the track on both.
(
    _B,
    _BR,
    _D,
    _DR,
    _PBB,
    _PBR,
    _PRR,
    _PDD,
    _PDR,
    _PRD,
    _SEEN_AT,
    _LEFT_AT,
    _TIME,
    _ENC_L,
    _ENC_R,
    _CAND_B,
    _CAND_D,
    _CAND_VB,
    _CAND_VD,
    _CAND_AT,
) = range(20)
_N_STATE = 20
# ... of its counters (BallTracker._counts).
_STATUS, _HITS, _REFUSED, _MISSES, _SIDE, _CANDIDATE = range(6)
_N_COUNTS = 6
# ... of the output rows the kernel writes.
(
    _O_BEARING,
    _O_RATE,
    _O_DISTANCE,
    _O_CENTRE,
    _O_FIRST,
    _O_LAST,
    _O_CONFIDENCE,
    _O_SINCE_LEFT,
    _O_SINCE_SEEN,
    _O_IN_VIEW,
    _O_MEASURED,
    _O_RESET,
    _O_BEARING_SD,
) = range(13)
_N_OUT = 13
# ... of the parameter vector (BallTracker._params), from the config and the robot.
_PARAM_NAMES = (
    "ball_radius",
    "camera_offset",
    "bearing_noise",
    "cut_bearing_noise",
    "partial_bearing_noise",
    "distance_noise",
    "cut_distance_noise",
    "blur_distance_noise",
    "bearing_accel",
    "distance_accel",
    "slip",
    "initial_bearing_rate_sd",
    "initial_distance_rate_sd",
    "max_bearing_rate",
    "max_distance_rate",
    "min_distance",
    "max_distance",
    "gate",
    "confirm_hits",
    "coast_frames",
    "view_margin",
    "coast_bearing_sd",
    "max_bearing_sd",
    "gate_bearing_sd",
    "max_age",
    "max_step_turn",
    "max_step_time",
    "confident_bearing_sd",
    "image_lag",
    "pulse_length",
    "wheel_base",
    "half_fov",
    "plane_scale",
    "n_pixels",
    "body_radius",
)
(
    P_RADIUS,
    P_OFFSET,
    P_BEARING_NOISE,
    P_CUT_BEARING_NOISE,
    P_PARTIAL,
    P_DISTANCE_NOISE,
    P_CUT_DISTANCE_NOISE,
    P_BLUR,
    P_BEARING_ACCEL,
    P_DISTANCE_ACCEL,
    P_SLIP,
    P_RATE_SD,
    P_DISTANCE_RATE_SD,
    P_MAX_RATE,
    P_MAX_DISTANCE_RATE,
    P_MIN_DISTANCE,
    P_MAX_DISTANCE,
    P_GATE,
    P_CONFIRM,
    P_COAST,
    P_MARGIN,
    P_COAST_SD,
    P_MAX_SD,
    P_GATE_SD,
    P_MAX_AGE,
    P_MAX_TURN,
    P_MAX_DT,
    P_CONFIDENT_SD,
    P_IMAGE_LAG,
    P_PULSE,
    P_WHEEL_BASE,
    P_HALF_FOV,
    P_SCALE,
    P_N_PIXELS,
    P_BODY_RADIUS,
) = range(len(_PARAM_NAMES))


@jit
def _wrap_scalar(angle):  # pragma: no cover - compiled
    return (angle + math.pi) % (2.0 * math.pi) - math.pi


@jit
def _to_pixel(angle, p):  # pragma: no cover - compiled
    # The pinhole map's inverse (linescan.optics.angle_to_pixel) for one angle.
    return 0.5 * p[P_N_PIXELS] - math.tan(angle) / p[P_SCALE]


@jit
def _clear_row(state, counts, i):  # pragma: no cover - compiled
    for k in range(_SEEN_AT + 1):
        state[i, k] = 0.0
    for k in range(_N_COUNTS):
        counts[i, k] = 0


@jit
def _measure_row(first, last, edges, distance_before, tracked, turn_rate, p):  # pragma: no cover
    """Bearing, distance and their variances of one ball extent (as modeling.ball.ball_in_view).

    A ball cut by a border shows one true edge: its distance is at most the remembered one and
    its centre lies ``asin(r / d)`` inside the edge it shows.
    """
    radius = p[P_RADIUS]
    n = int(p[P_N_PIXELS])
    left, right = edges[first], edges[last + 1]
    half = 0.5 * (left - right)
    width_distance = radius / math.sin(max(half, 1e-6))
    cut_left, cut_right = first == 0, last == n - 1
    distance = width_distance
    if cut_left or cut_right:
        remembered = distance_before if tracked else width_distance
        distance = min(width_distance, remembered)
    if cut_left and cut_right:
        distance = min(distance, radius / math.sin(p[P_HALF_FOV]))
    # No nearer than a ball touching the body, as modeling.ball.ball_in_view has it.
    distance = max(distance, p[P_BODY_RADIUS] + radius)
    inside = math.asin(min(radius / distance, 1.0))
    bearing = 0.5 * (left + right)
    if cut_left and not cut_right:
        bearing = right + inside
    elif cut_right and not cut_left:
        bearing = left - inside
    elif cut_left and cut_right:
        bearing = 0.0
    distance = min(max(distance, p[P_MIN_DISTANCE]), p[P_MAX_DISTANCE])
    cut = cut_left or cut_right
    # A recogniser may label only part of the ball: the wider it looks, the more its labelled
    # centre may be off.
    half_width = math.asin(min(radius / distance, 1.0))
    sd = p[P_CUT_BEARING_NOISE] if cut else p[P_BEARING_NOISE]
    bearing_var = (sd + p[P_PARTIAL] * half_width) ** 2
    if cut_left and cut_right:
        # A ball filling the view covers both image borders: its centre lies within
        # half_width − half_fov of the axis (a uniform spread over that interval).
        spread = max(half_width - p[P_HALF_FOV], p[P_CUT_BEARING_NOISE])
        bearing_var = spread * spread / 3.0
    relative = p[P_CUT_DISTANCE_NOISE] if cut else p[P_DISTANCE_NOISE]
    relative += p[P_BLUR] * abs(turn_rate)
    return bearing, distance, bearing_var, (relative * distance) ** 2


@jit
def _moved_point(bearing, distance, travel_left, travel_right, turn, p):  # pragma: no cover
    """A ball point (bearing, distance from the camera) moved into the camera frame after a step.

    The point is taken into the old centre frame, moved by the arc of the step (its chord) and
    turned into the new frame; a ball the robot drives into is pushed ahead of its body, never
    inside it.
    """
    offset = p[P_OFFSET]
    qx = offset + distance * math.cos(bearing)
    qy = distance * math.sin(bearing)
    mean_travel = 0.5 * (travel_left + travel_right)
    half_turn = 0.5 * turn
    chord = mean_travel * (math.sin(half_turn) / half_turn if half_turn != 0.0 else 1.0)
    qx -= chord * math.cos(half_turn)
    qy -= chord * math.sin(half_turn)
    cx = math.cos(turn) * qx + math.sin(turn) * qy
    cy = -math.sin(turn) * qx + math.cos(turn) * qy
    reach = p[P_BODY_RADIUS] + p[P_RADIUS]
    from_centre = math.hypot(cx, cy)
    if from_centre < reach:
        if from_centre > 0.0:
            cx, cy = cx * reach / from_centre, cy * reach / from_centre
        else:
            cx, cy = reach, 0.0
    rx = cx - offset
    return math.atan2(cy, rx), math.hypot(rx, cy)


@jit
def _agrees_with_candidate(state, i, z_b, z_d, r_b, r_d, now, p):  # pragma: no cover
    """Whether a refused measurement lies inside the gate of the last refused one (moved)."""
    elapsed = now - state[i, _CAND_AT]
    if not 0.0 < elapsed <= p[P_MAX_DT]:
        return False
    # The new ball's unknown motion since: its rates' initial spread over the time between.
    s_b = state[i, _CAND_VB] + r_b + (p[P_RATE_SD] * elapsed) ** 2
    s_d = state[i, _CAND_VD] + r_d + (p[P_DISTANCE_RATE_SD] * elapsed) ** 2
    nu_b = _wrap_scalar(z_b - state[i, _CAND_B])
    nu_d = z_d - state[i, _CAND_D]
    return nu_b * nu_b / s_b + nu_d * nu_d / s_d <= p[P_GATE]


@jit
def _track_kernel(
    state, counts, time, encoders, seen, extent, placed, edges, p, out
):  # pragma: no cover
    """One frame of every robot's filter: odometry, prediction, gate, correction, books."""
    last_pixel = p[P_N_PIXELS] - 1.0
    for i in range(state.shape[0]):
        first_pixel, end_pixel = extent[i, 0], extent[i, 1]
        # A seen ball with a NaN extent, or one outside the image, is no measurement.
        valid = seen[i] and 0.0 <= first_pixel <= end_pixel <= last_pixel
        now = time[i]
        dt = now - state[i, _TIME] if math.isfinite(now) else -1.0
        travel_left = (encoders[i, 0] - state[i, _ENC_L]) * p[P_PULSE]
        travel_right = (encoders[i, 1] - state[i, _ENC_R]) * p[P_PULSE]
        if math.isfinite(encoders[i, 0]) and math.isfinite(encoders[i, 1]):
            state[i, _ENC_L], state[i, _ENC_R] = encoders[i, 0], encoders[i, 1]
        if math.isfinite(now):
            state[i, _TIME] = now
        else:
            now = state[i, _TIME]
        odd = not (math.isfinite(travel_left) and math.isfinite(travel_right))
        if odd:
            travel_left = travel_right = 0.0
        turn = (travel_right - travel_left) / p[P_WHEEL_BASE]
        first = dt == 0.0
        moved = travel_left != 0.0 or travel_right != 0.0
        # Time standing still is a track's first frame; backwards, a gap or NaN is odd input.
        odd = odd or abs(turn) > p[P_MAX_TURN] or placed[i]
        odd = odd or (not first and not (0.0 < dt <= p[P_MAX_DT])) or (first and moved)
        reset = False
        if odd:
            reset = counts[i, _STATUS] != 0
            _clear_row(state, counts, i)
            travel_left = travel_right = turn = 0.0
        if odd or first:
            dt = 0.0
        tracked = counts[i, _STATUS] != 0
        if tracked:
            state[i, _B], moved_distance = _moved_point(
                state[i, _B], state[i, _D], travel_left, travel_right, turn, p
            )
            # The ball's own motion: constant rates.
            state[i, _B] = _wrap_scalar(state[i, _B] + dt * state[i, _BR])
            distance = moved_distance + dt * state[i, _DR]
            state[i, _D] = min(max(distance, p[P_MIN_DISTANCE]), p[P_MAX_DISTANCE])
            for base, accel in ((_PBB, p[P_BEARING_ACCEL]), (_PDD, p[P_DISTANCE_ACCEL])):
                pxx, pxr, prr = state[i, base], state[i, base + 1], state[i, base + 2]
                q = accel * accel
                state[i, base] = pxx + 2.0 * dt * pxr + dt * dt * prr + q * dt**3 / 3.0
                state[i, base + 1] = pxr + dt * prr + q * dt * dt / 2.0
                state[i, base + 2] = prr + q * dt
            # The odometry's own error: each wheel slips by `slip` of its travel.
            wheel_sd = p[P_SLIP] * math.hypot(travel_left, travel_right)
            shift_var = (0.5 * wheel_sd) ** 2
            near = max(moved_distance, p[P_MIN_DISTANCE])
            state[i, _PBB] += (wheel_sd / p[P_WHEEL_BASE]) ** 2 + shift_var / (near * near)
            state[i, _PDD] += shift_var
            too_vague = state[i, _PBB] > p[P_MAX_SD] ** 2
            if too_vague or now - state[i, _SEEN_AT] > p[P_MAX_AGE]:
                reset = True
                # Where the ball went outlives the track: the search still needs the side.
                side = counts[i, _SIDE]
                _clear_row(state, counts, i)
                counts[i, _SIDE] = side
                tracked = False
        if counts[i, _CANDIDATE] != 0:
            state[i, _CAND_B], state[i, _CAND_D] = _moved_point(
                state[i, _CAND_B], state[i, _CAND_D], travel_left, travel_right, turn, p
            )
        # Measurement and gate.
        status = counts[i, _STATUS]
        gated = outside = False
        z_b = z_d = r_b = r_d = 0.0
        turn_rate = turn / dt if dt > 0.0 else 0.0
        # The image shows the ball where it was `image_lag` before the encoder reading.
        lag_turn = turn_rate * p[P_IMAGE_LAG]
        if valid:
            z_b, z_d, r_b, r_d = _measure_row(
                int(first_pixel), int(end_pixel), edges, state[i, _D], tracked, turn_rate, p
            )
            z_b -= lag_turn
            if tracked and state[i, _PBB] <= p[P_GATE_SD] ** 2:
                s_b = state[i, _PBB] + r_b
                s_d = state[i, _PDD] + r_d
                nu_b = _wrap_scalar(z_b - state[i, _B])
                nu_d = z_d - state[i, _D]
                if nu_b * nu_b / s_b + nu_d * nu_d / s_d <= p[P_GATE]:
                    gated = True
                    for base, col, nu, s in ((_PBB, _B, nu_b, s_b), (_PDD, _D, nu_d, s_d)):
                        pxx, pxr, prr = state[i, base], state[i, base + 1], state[i, base + 2]
                        k0, k1 = pxx / s, pxr / s
                        state[i, col] += k0 * nu
                        state[i, col + 1] += k1 * nu
                        state[i, base] = (1.0 - k0) * pxx
                        state[i, base + 1] = (1.0 - k0) * pxr
                        state[i, base + 2] = prr - k1 * pxr
                    state[i, _B] = _wrap_scalar(state[i, _B])
                    max_rate, max_distance_rate = p[P_MAX_RATE], p[P_MAX_DISTANCE_RATE]
                    state[i, _BR] = min(max(state[i, _BR], -max_rate), max_rate)
                    state[i, _D] = min(max(state[i, _D], p[P_MIN_DISTANCE]), p[P_MAX_DISTANCE])
                    rate = state[i, _DR]
                    state[i, _DR] = min(max(rate, -max_distance_rate), max_distance_rate)
                else:
                    outside = True
        in_fov = abs(state[i, _B] + lag_turn) < p[P_HALF_FOV] - p[P_MARGIN]
        if gated:
            counts[i, _HITS] += 1
            counts[i, _REFUSED] = 0
            counts[i, _MISSES] = 0
            counts[i, _CANDIDATE] = 0
            state[i, _SEEN_AT] = now
        else:
            if outside:
                # Refusals count in a row only while each agrees with the one before (moved
                # by odometry): two different false balls restart nothing.
                follows = counts[i, _CANDIDATE] != 0 and _agrees_with_candidate(
                    state, i, z_b, z_d, r_b, r_d, now, p
                )
                counts[i, _REFUSED] = counts[i, _REFUSED] + 1 if follows else 1
                counts[i, _CANDIDATE] = 1
                state[i, _CAND_B], state[i, _CAND_D] = z_b, z_d
                state[i, _CAND_VB], state[i, _CAND_VD] = r_b, r_d
                state[i, _CAND_AT] = now
            # Only a frame that should have shown the ball counts as a miss.
            if tracked and in_fov:
                counts[i, _MISSES] += 1
        # One refused ball leaves a confirmed track alone; `confirm_hits` in a row restart it.
        restart = valid and (
            not tracked
            or not (gated or outside)
            or (outside and status == 1)
            or (outside and counts[i, _REFUSED] >= p[P_CONFIRM])
        )
        if restart:
            # A restart on agreeing refusals has seen the new ball that often: confirmed.
            hits = counts[i, _REFUSED] if outside and status == 2 else 1
            _clear_row(state, counts, i)
            state[i, _B], state[i, _D] = z_b, z_d
            state[i, _PBB], state[i, _PRR] = r_b, p[P_RATE_SD] ** 2
            state[i, _PDD], state[i, _PRD] = r_d, p[P_DISTANCE_RATE_SD] ** 2
            counts[i, _HITS] = hits
            counts[i, _STATUS] = 1
            state[i, _SEEN_AT] = now
        if counts[i, _STATUS] != 0 and counts[i, _HITS] >= p[P_CONFIRM]:
            counts[i, _STATUS] = 2
        measured = gated or restart
        # The books: side and time of leaving the view, what is believed in view.
        bearing, distance = state[i, _B], state[i, _D]
        # Where this frame's image shows it (centre, extent, in view), not where it is now.
        shown = bearing + lag_turn
        tracked = counts[i, _STATUS] != 0
        in_fov = abs(shown) < p[P_HALF_FOV] - p[P_MARGIN]
        if tracked and not in_fov and counts[i, _SIDE] == 0:
            counts[i, _SIDE] = 1 if bearing > 0 else -1
            state[i, _LEFT_AT] = now
        if tracked and in_fov:
            counts[i, _SIDE] = 0
        coasting = counts[i, _MISSES] <= p[P_COAST] and state[i, _PBB] <= p[P_COAST_SD] ** 2
        in_view = counts[i, _STATUS] == 2 and in_fov and (measured or coasting)
        out[i, _O_BEARING] = bearing
        out[i, _O_RATE] = state[i, _BR]
        out[i, _O_DISTANCE] = distance
        limit = 0.5 * math.pi - 1e-3
        out[i, _O_CENTRE] = _to_pixel(min(max(shown, -limit), limit), p) - 0.5 if tracked else -1.0
        out[i, _O_FIRST] = out[i, _O_LAST] = -1.0
        if in_view:
            half = math.asin(min(p[P_RADIUS] / max(distance, 1e-9), 1.0))
            left_edge = _to_pixel(min(max(shown + half, -1.5), 1.5), p)
            right_edge = _to_pixel(min(max(shown - half, -1.5), 1.5), p)
            shown_first = min(max(math.floor(left_edge), 0.0), last_pixel)
            shown_last = min(max(math.ceil(right_edge) - 1.0, 0.0), last_pixel)
            out[i, _O_FIRST] = shown_first
            out[i, _O_LAST] = max(shown_first, shown_last)
        confident = p[P_CONFIDENT_SD] ** 2
        share = min(counts[i, _HITS], p[P_CONFIRM]) / p[P_CONFIRM]
        sharpness = confident / (confident + state[i, _PBB])
        out[i, _O_CONFIDENCE] = share * sharpness if tracked else 0.0
        out[i, _O_SINCE_LEFT] = now - state[i, _LEFT_AT] if counts[i, _SIDE] != 0 else 0.0
        out[i, _O_SINCE_SEEN] = now - state[i, _SEEN_AT] if tracked else 0.0
        out[i, _O_IN_VIEW] = 1.0 if in_view else 0.0
        out[i, _O_MEASURED] = 1.0 if measured else 0.0
        out[i, _O_RESET] = 1.0 if reset else 0.0
        out[i, _O_BEARING_SD] = math.sqrt(state[i, _PBB]) if tracked else 0.0


class BallTracker:
    """A Kalman filter of the ball for each of B robots (see the module's description).

    Parameters
    ----------
    description : RobotDescription
        The robots' nominal numbers: wheel base, pulse length, camera.
    config : BallTrackConfig
        The filter's numbers.

    Examples
    --------
    In a control loop::

        tracker = BallTracker(platform.description)
        percept = recogniser.predict(observation.scanline, camera=platform.description)
        track = tracker.update(observation, percept)
    """

    def __init__(
        self, description: RobotDescription, config: BallTrackConfig = DEFAULT_BALL_TRACK
    ) -> None:
        if not isinstance(config, BallTrackConfig):
            raise InputError(f"config must be a BallTrackConfig; got {type(config).__name__}")
        self.description = description
        self.config = config
        robot = {
            "ball_radius": 0.5 * config.ball_diameter,
            "pulse_length": description.pulse_length,
            "wheel_base": description.wheel_base,
            "half_fov": 0.5 * description.fov,
            "plane_scale": math.tan(0.5 * description.fov) / (0.5 * description.n_pixels),
            "n_pixels": description.n_pixels,
            "body_radius": description.body_radius,
        }
        self._params = np.array(
            [robot[k] if k in robot else getattr(config, k) for k in _PARAM_NAMES],
            dtype=np.float64,
        )
        self._edges = np.ascontiguousarray(pixel_edges(description), dtype=np.float64)
        self._state = np.zeros((0, _N_STATE))
        self._counts = np.zeros((0, _N_COUNTS), dtype=np.int64)

    def reset(self) -> None:
        """Forget every track: the next frame starts afresh."""
        self._state = np.zeros((0, _N_STATE))
        self._counts = np.zeros((0, _N_COUNTS), dtype=np.int64)

    def update(self, observation: Observation, percept: Percept) -> BallTrack:
        """Take in one observation and its percept for the B robots.

        Parameters
        ----------
        observation : Observation
            Time and encoder counts of the B robots; a finite ``placement`` row resets that
            robot's track (a kick-off moves the ball).
        percept : Percept
            The recogniser's answer for ``observation.scanline``.

        Returns
        -------
        BallTrack
        """
        if len(percept) != len(observation):
            raise InputError(f"the percept has {len(percept)} frames for {len(observation)} robots")
        placement = np.asarray(observation.placement, dtype=np.float64)
        placed = np.isfinite(placement).all(axis=1) if placement.ndim == 2 else None
        return self.step(
            observation.time,
            observation.encoders,
            np.asarray(percept.ball_seen, dtype=bool),
            self._extent_of(percept),
            placed=placed,
        )

    def _extent_of(self, percept: Percept) -> np.ndarray:
        seen = np.asarray(percept.ball_seen, dtype=bool)
        if percept.ball_extent is not None:
            return np.asarray(percept.ball_extent)
        # A centre-only percept (the neural network): a ball one or two pixels wide there.
        centre = np.where(seen, np.nan_to_num(np.asarray(percept.ball_centre, dtype=float)), -1)
        last = self.description.n_pixels - 1
        extent = np.column_stack([np.floor(centre), np.ceil(centre)]).clip(-1, last)
        extent[~seen] = -1
        return extent.astype(np.int64)

    def predict(self, time: float | np.ndarray, encoders: np.ndarray) -> BallTrack:
        """Where the ball should be now, without a measurement and without changing the state.

        Parameters
        ----------
        time : float or numpy.ndarray of float, shape (B,)
            Seconds, the frame's time.
        encoders : numpy.ndarray of int64, shape (B, 2)
            The wheel counters at that frame.

        Returns
        -------
        BallTrack
            As :meth:`step` would give with no ball seen; the tracker is left as it was.
        """
        state, counts = self._state.copy(), self._counts.copy()
        try:
            n = np.asarray(encoders).shape[0] if np.ndim(encoders) == 2 else 0
            return self.step(time, encoders, np.zeros(n, dtype=bool), np.full((n, 2), -1))
        finally:
            self._state, self._counts = state, counts

    def step(
        self,
        time: float | np.ndarray,
        encoders: np.ndarray,
        ball_seen: np.ndarray,
        ball_extent: np.ndarray,
        placed: np.ndarray | None = None,
    ) -> BallTrack:
        """One frame for the B robots: predict by odometry, gate, correct, keep the books.

        Parameters
        ----------
        time : float or numpy.ndarray of float, shape (B,)
            Seconds (one clock, or one per robot); a frame before the previous one, or more than
            ``max_step_time`` after it, or NaN, resets that robot's track. The same time as the
            previous frame is no step (its first frame, or a repeat).
        encoders : numpy.ndarray of int, shape (B, 2)
            Left and right wheel counters, pulses.
        ball_seen : numpy.ndarray of bool, shape (B,)
            Whether the percept reports a ball.
        ball_extent : numpy.ndarray of int, shape (B, 2)
            First and last ball pixel (ignored where ``ball_seen`` is false); a seen ball with an
            extent outside the image, or NaN, is no measurement.
        placed : numpy.ndarray of bool, shape (B,), optional
            Robots placed anew (kick-off): their tracks are reset.

        Returns
        -------
        BallTrack

        Raises
        ------
        InputError
            On arrays of the wrong shape or a number of robots that changes between calls.
        """
        encoders = np.asarray(encoders, dtype=np.float64)
        if encoders.ndim != 2 or encoders.shape[1] != 2:
            raise InputError(f"encoders must have shape (B, 2); got {encoders.shape}")
        n = encoders.shape[0]
        ball_seen = np.asarray(ball_seen, dtype=bool)
        extent = np.asarray(ball_extent, dtype=np.float64)
        if ball_seen.shape != (n,) or extent.shape != (n, 2):
            raise InputError(
                f"ball_seen must have shape ({n},) and ball_extent ({n}, 2) for {n} robots; "
                f"got {ball_seen.shape} and {extent.shape}"
            )
        time = np.asarray(time, dtype=np.float64)
        # One clock for every robot, or one each (np.full is cheaper than broadcast_to here).
        time = np.full(n, float(time)) if time.ndim == 0 else np.ascontiguousarray(time)
        if time.shape != (n,):
            raise InputError(f"time must be one number or have shape ({n},); got {time.shape}")
        if self._state.shape[0] == 0:
            self._state = np.zeros((n, _N_STATE))
            self._counts = np.zeros((n, _N_COUNTS), dtype=np.int64)
            self._state[:, _TIME] = np.where(np.isfinite(time), time, 0.0)
            self._state[:, _ENC_L : _ENC_R + 1] = np.where(np.isfinite(encoders), encoders, 0.0)
        elif self._state.shape[0] != n:
            raise InputError(f"the tracker follows {self._state.shape[0]} robots; got {n}")
        placed = np.zeros(n, dtype=bool) if placed is None else np.asarray(placed, dtype=bool)
        out = np.empty((n, _N_OUT))
        _track_kernel(
            self._state,
            self._counts,
            time,
            encoders,
            ball_seen,
            extent,
            placed,
            self._edges,
            self._params,
            out,
        )
        # The three flags in one comparison (they are neighbours in the output).
        flags = out[:, _O_IN_VIEW : _O_RESET + 1] > 0
        return BallTrack._unchecked(
            status=self._counts[:, _STATUS].astype(np.int8),
            in_view=flags[:, _O_IN_VIEW - _O_IN_VIEW],
            measured=flags[:, _O_MEASURED - _O_IN_VIEW],
            bearing=out[:, _O_BEARING],
            bearing_rate=out[:, _O_RATE],
            distance=out[:, _O_DISTANCE],
            centre=out[:, _O_CENTRE],
            extent=out[:, _O_FIRST : _O_LAST + 1].astype(np.int64),
            confidence=out[:, _O_CONFIDENCE],
            left_side=self._counts[:, _SIDE].astype(np.int8),
            since_left=out[:, _O_SINCE_LEFT],
            since_seen=out[:, _O_SINCE_SEEN],
            reset=flags[:, _O_RESET - _O_IN_VIEW],
            bearing_sd=out[:, _O_BEARING_SD],
            hits=self._counts[:, _HITS].copy(),
        )
