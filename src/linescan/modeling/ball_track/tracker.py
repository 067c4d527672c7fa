"""The ball filter's answer (:class:`BallTrack`) and the filter itself (:class:`BallTracker`).

:class:`BallTracker` keeps each robot's track in two arrays laid out by
:mod:`~linescan.modeling.ball_track.layout` and runs one frame of all of them through the
compiled :func:`~linescan.modeling.ball_track.kernel.track_kernel`; :class:`BallTrack` is the
frame's answer, read out of the kernel's output rows.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from linescan.errors import InputError
from linescan.modeling.ball_track.config import DEFAULT_BALL_TRACK, BallTrackConfig
from linescan.modeling.ball_track.kernel import track_kernel
from linescan.modeling.ball_track.layout import Count, Out, Slot, parameter_vector
from linescan.optics import pixel_edges
from linescan.representations.percept import Percept
from linescan.representations.robot import Observation, RobotDescription

__all__ = ["BallTrack", "BallTracker"]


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
        self._params = parameter_vector(description, config)
        self._edges = np.ascontiguousarray(pixel_edges(description), dtype=np.float64)
        self._state = np.zeros((0, len(Slot)))
        self._counts = np.zeros((0, len(Count)), dtype=np.int64)

    def reset(self) -> None:
        """Forget every track: the next frame starts afresh."""
        self._state = np.zeros((0, len(Slot)))
        self._counts = np.zeros((0, len(Count)), dtype=np.int64)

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
            self._state = np.zeros((n, len(Slot)))
            self._counts = np.zeros((n, len(Count)), dtype=np.int64)
            self._state[:, Slot.time] = np.where(np.isfinite(time), time, 0.0)
            self._state[:, Slot.encoder_left : Slot.encoder_right + 1] = np.where(
                np.isfinite(encoders), encoders, 0.0
            )
        elif self._state.shape[0] != n:
            raise InputError(f"the tracker follows {self._state.shape[0]} robots; got {n}")
        placed = np.zeros(n, dtype=bool) if placed is None else np.asarray(placed, dtype=bool)
        out = np.empty((len(Out), n))
        track_kernel(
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
        flags = out[Out.in_view : Out.reset + 1] > 0
        return BallTrack._unchecked(
            status=self._counts[:, Count.status].astype(np.int8),
            in_view=flags[Out.in_view - Out.in_view],
            measured=flags[Out.measured - Out.in_view],
            bearing=out[Out.bearing],
            bearing_rate=out[Out.bearing_rate],
            distance=out[Out.distance],
            centre=out[Out.centre],
            extent=out[Out.first : Out.last + 1].T.astype(np.int64, order="C"),
            confidence=out[Out.confidence],
            left_side=self._counts[:, Count.side].astype(np.int8),
            since_left=out[Out.since_left],
            since_seen=out[Out.since_seen],
            reset=flags[Out.reset - Out.in_view],
            bearing_sd=out[Out.bearing_sd],
            hits=self._counts[:, Count.hits].copy(),
        )
