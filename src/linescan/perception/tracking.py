"""A tracking recogniser: a single-frame recogniser whose doubtful frames the ball track decides.

:class:`TrackingRecogniser` wraps any recogniser. It labels every frame of a sequence with the
inner recogniser (batched, as usual), then walks the episodes forward in time, all episodes side
by side, with a :class:`~linescan.modeling.ball_track.BallTracker` per episode. At each frame the
track's prediction (from the previous frames and the odometry since) decides three doubtful
cases:

* **a false ball** — the inner recogniser reports a ball outside the gate of a confirmed track:
  the track refuses it, and so does the percept (its pixels become wall), unless the refusals
  persist long enough to restart the track (:attr:`BallTrackConfig.confirm_hits`);
* **a new ball** — a ball is reported at once while the robot turns at most
  ``steady_turn_rate`` (by the encoders: little blur, the single frame is reliable); turning
  faster, only where a track confirmed before the frame takes it in and stays confirmed
  (``report_tentative`` reports every ball the track does not refuse);
* **a missed ball** — no ball reported, but a confirmed track predicts it in view: the edge
  region under the predicted centre is taken as the ball when its width agrees with the
  predicted one and it is not as dark as the goal (a ball smeared by a fast turn, or a weak
  region labelled wall); failing such a region, the predicted extent itself is reported while
  the track coasts (``coast_frames``), unless the inner recogniser sees an opponent there.

An inner recogniser may say how sure it is of its ball through an optional hook,
``predict_with_ball_probability`` (:func:`inner_answer`; ``pixelnet`` and ``neuro-fuzzy`` have
it): a steady robot's first sighting it doubts (``steady_evidence``) then waits for a confirmed
track, and, if asked (``sure_evidence``), a ball it is sure of is reported whatever the track
says. Without the hook the tracker decides from the frames alone.

The result is an ordinary :class:`~linescan.representations.percept.Percept` per frame, so every
metric of the benchmark applies unchanged.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields, replace

import numpy as np

from linescan.errors import InputError
from linescan.labels import Label
from linescan.modeling.ball_track import (
    DEFAULT_BALL_TRACK,
    BallTrackConfig,
    BallTracker,
    TrackStatus,
)
from linescan.perception.base import Recogniser
from linescan.perception.edges import find_regions
from linescan.representations.percept import Percept
from linescan.representations.robot import RobotDescription
from linescan.validation import as_scanlines

__all__ = [
    "DEFAULT_TRACKING",
    "MOTION_TRACKING",
    "TrackedSequence",
    "TrackingConfig",
    "TrackingRecogniser",
    "encoder_turn_rates",
    "episode_grid",
    "inner_answer",
    "tracking_config_for",
]


@dataclass(frozen=True)
class TrackingConfig:
    """How the track decides doubtful frames (the filter's own numbers are in BallTrackConfig).

    Attributes
    ----------
    report_tentative : bool
        Report a ball that only a tentative (or no) track stands behind.
    edge_threshold : float
        Edge threshold of the regions searched for a missed ball.
    min_width_ratio, max_width_ratio : float
        A region under the predicted centre is the missed ball when its width lies within these
        shares of the predicted width.
    min_region_mean : float
        ... and its mean grey level (on [0, 1]) is at least this (darker is the goal's tone).
    coast_predicted : bool
        Report the predicted extent when no region qualifies, while the track coasts.
    search_bearing_sd : float
        A missed ball is looked for under the predicted centre while the track's bearing
        deviation is at most this (radians).
    steady_turn_rate : float
        A ball seen while the robot turns at most this fast (rad/s, by the encoders) is
        reported at once, without waiting for a second frame to confirm it: the blur is small.
    sure_evidence : float or None
        If given, a ball is reported whatever the track says (a first sighting in a fast turn,
        a ball outside the gate of a confirmed track) when the inner recogniser's mean ball
        probability over its pixels is at least this (only for an inner recogniser with the
        ``predict_with_ball_probability`` hook, :func:`inner_answer`). Off by default: it
        trusts the recogniser's calibration, and one fitted on frames at rest is confidently
        wrong in fast turns (``docs/tracking.md``).
    steady_evidence : float
        ... and a ball seen while it turns at most ``steady_turn_rate`` is reported at once only
        when that probability is at least this (without the hook: always); below it, only a
        confirmed track that takes it in reports it.
    track_evidence : float or None
        If given, a ball that a track takes in is also reported once the sightings of that track
        are together this sure: the sum of their log-odds, ``log(p / (1 − p))`` of each one's
        mean ball probability, reaches that of ``track_evidence`` (two agreeing sightings of
        0.7 pass 0.84; a region found under the prediction adds nothing). Only with the hook;
        off by default, like ``sure_evidence``, whose calibration it trusts.
    """

    report_tentative: bool = False
    edge_threshold: float = 0.15
    min_width_ratio: float = 0.4
    max_width_ratio: float = 2.5
    min_region_mean: float = 0.3
    coast_predicted: bool = True
    search_bearing_sd: float = 0.04
    steady_turn_rate: float = 2.0
    sure_evidence: float | None = None
    steady_evidence: float = 0.7
    track_evidence: float | None = None

    def __post_init__(self) -> None:
        for item in fields(self):
            value = getattr(self, item.name)
            if value is None and item.name in ("sure_evidence", "track_evidence"):
                continue
            if item.type in ("bool", bool):
                if not isinstance(value, bool):
                    raise InputError(f"TrackingConfig.{item.name} must be a bool; got {value!r}")
                continue
            if isinstance(value, bool) or not isinstance(value, int | float):
                raise InputError(f"TrackingConfig.{item.name} must be a number; got {value!r}")
            if not math.isfinite(value) or value < 0:
                raise InputError(f"TrackingConfig.{item.name} must be finite and ≥ 0; got {value}")
        if self.min_width_ratio > self.max_width_ratio:
            raise InputError("TrackingConfig.min_width_ratio must not exceed max_width_ratio")
        if not 0 < self.edge_threshold:
            raise InputError("TrackingConfig.edge_threshold must be > 0")
        for name in ("sure_evidence", "steady_evidence", "track_evidence"):
            value = getattr(self, name)
            if value is not None and value > 1:
                raise InputError(f"TrackingConfig.{name} is a probability, ≤ 1; got {value}")


#: The tracking recogniser's defaults.
DEFAULT_TRACKING = TrackingConfig()
#: The defaults over an inner recogniser that reads the turn rate (``turn_input``): trained on
#: fast turns and told how fast the robot turns, its ball probability holds there, so a first
#: sighting it is sure of, or two agreeing ones, are reported at once (docs/tracking.md).
MOTION_TRACKING = replace(DEFAULT_TRACKING, sure_evidence=0.7, track_evidence=0.85)


def tracking_config_for(inner: Recogniser) -> TrackingConfig:
    """The tracking recogniser's defaults over ``inner``: :data:`MOTION_TRACKING` for one that
    reads the turn rate (``turn_input``), :data:`DEFAULT_TRACKING` for the others."""
    return MOTION_TRACKING if getattr(inner, "turn_input", False) else DEFAULT_TRACKING


@dataclass(frozen=True, eq=False)
class TrackedSequence:
    """A sequence's percepts and the ball track behind them, per frame.

    Attributes
    ----------
    percept : Percept
        Of N frames, the ball decided with the track.
    track_centre : numpy.ndarray of float, shape (N,)
        The track's ball centre pixel after each frame (outside ``[0, 63]`` when it is believed
        out of view; −1 without a track).
    track_status : numpy.ndarray of int8, shape (N,)
        :class:`~linescan.modeling.ball_track.TrackStatus` after each frame.
    track_in_view : numpy.ndarray of bool, shape (N,)
        Whether the track believed the ball in view.
    """

    percept: Percept
    track_centre: np.ndarray
    track_status: np.ndarray
    track_in_view: np.ndarray


def episode_grid(episode: np.ndarray) -> np.ndarray:
    """Frames laid out episode by step: row e holds episode e's frames in order, −1 past its end.

    Parameters
    ----------
    episode : numpy.ndarray of int, shape (N,)
        Episode id of each frame; each episode's frames contiguous and in time order.

    Returns
    -------
    numpy.ndarray of int64, shape (E, L)
        Frame indices; L is the longest episode.
    """
    episode = np.asarray(episode)
    starts = np.flatnonzero(np.r_[True, episode[1:] != episode[:-1]])
    lengths = np.diff(np.r_[starts, episode.shape[0]])
    step = np.arange(episode.shape[0]) - np.repeat(starts, lengths)
    row = np.repeat(np.arange(starts.size), lengths)
    grid = np.full((starts.size, int(lengths.max(initial=0))), -1, dtype=np.int64)
    grid[row, step] = np.arange(episode.shape[0])
    return grid


def inner_answer(
    inner: Recogniser, scanlines: np.ndarray, turn_rate: np.ndarray | None = None
) -> tuple[Percept, np.ndarray]:
    """The inner recogniser's percept of each frame and how sure it is of the ball it reports.

    The optional hook: a recogniser that defines ``predict_with_ball_probability(scanlines)``
    returns its :meth:`~linescan.perception.base.Recogniser.predict` percept together with each
    pixel's probability of being ball, shape (N, n_pixels), on [0, 1] (from one pass where it
    can); the evidence is the mean of that probability over the pixels of the reported ball.
    Without the hook the percept is ``predict``'s and the evidence NaN, which passes no
    threshold: the tracker then decides from the frames alone.

    Parameters
    ----------
    inner : Recogniser
    scanlines : numpy.ndarray of float, shape (N, n_pixels)
        Validated scanlines.
    turn_rate : numpy.ndarray of float, shape (N,), optional
        Each frame's rate of turn by the encoders, rad/s: passed on to an inner recogniser that
        reads it (``turn_input``, :meth:`~linescan.perception.pixelnet.PixelNetRecogniser.
        predict_turning`); the others never see it.

    Returns
    -------
    percept : Percept
    evidence : numpy.ndarray of float, shape (N,)
        On [0, 1] where a ball is reported; NaN where none is, or without the hook.

    Raises
    ------
    InputError
        On a hook whose probability has the wrong shape or lies outside [0, 1].
    """
    evidence = np.full(scanlines.shape[0], np.nan)
    hook = getattr(inner, "predict_with_ball_probability", None)
    if hook is None:
        return inner.predict(scanlines), evidence
    reads_turn = bool(getattr(inner, "turn_input", False)) and turn_rate is not None
    percept, probability = hook(scanlines, turn_rate) if reads_turn else hook(scanlines)
    probability = np.asarray(probability, dtype=np.float64)
    if probability.shape != scanlines.shape:
        raise InputError(
            f"{inner.name}.predict_with_ball_probability must give probabilities of shape "
            f"{scanlines.shape}; got {probability.shape}"
        )
    if not ((probability >= 0.0) & (probability <= 1.0)).all():
        raise InputError(f"{inner.name}'s ball probabilities must lie on [0, 1] (and not be NaN)")
    if percept.ball_extent is None:
        return percept, evidence
    columns = np.arange(scanlines.shape[1])
    extent = np.asarray(percept.ball_extent)
    seen = np.asarray(percept.ball_seen, dtype=bool)
    inside = (columns >= extent[:, :1]) & (columns <= extent[:, 1:]) & seen[:, np.newaxis]
    pixels = inside.sum(axis=1)
    with np.errstate(invalid="ignore", divide="ignore"):
        mean = (probability * inside).sum(axis=1) / pixels
    return percept, np.where(pixels > 0, mean, evidence)


def encoder_turn_rates(
    encoders: np.ndarray, time: np.ndarray, episode: np.ndarray, description: RobotDescription
) -> np.ndarray:
    """Each frame's rate of turn by the wheel encoders, rad/s (an episode's first frame at rest).

    Parameters
    ----------
    encoders : numpy.ndarray of int, shape (N, 2)
        Wheel counters (left, right) of each frame, episode after episode, in time order.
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
    pulse_turn = description.pulse_length / description.wheel_base
    same = episode[1:] == episode[:-1]
    turned = np.diff(np.diff(encoders, axis=0), axis=1)[:, 0] * pulse_turn
    elapsed = np.diff(time)
    with np.errstate(divide="ignore", invalid="ignore"):
        rates[1:] = np.where(same & (elapsed > 0), turned / elapsed, 0.0)
    return rates


def _log_odds(probability: np.ndarray | float) -> np.ndarray:
    """``log(p / (1 − p))``: infinite at 0 and 1, NaN for NaN."""
    probability = np.asarray(probability, dtype=np.float64)
    with np.errstate(divide="ignore"):
        return np.log(probability) - np.log1p(-probability)


class TrackingRecogniser:
    """A recogniser of sequences: ``inner`` per frame, the ball track across frames.

    Parameters
    ----------
    inner : Recogniser
        A fitted single-frame recogniser that labels pixels (its percept has ``ball_extent``).
    description : RobotDescription
        The robot: wheel base and pulse length for the odometry, the camera for bearings.
    track : BallTrackConfig
        The filter's numbers.
    config : TrackingConfig, optional
        How the track decides doubtful frames; by default :func:`tracking_config_for` the inner
        recogniser.
    """

    def __init__(
        self,
        inner: Recogniser,
        description: RobotDescription,
        track: BallTrackConfig = DEFAULT_BALL_TRACK,
        config: TrackingConfig | None = None,
    ) -> None:
        if not isinstance(inner, Recogniser):
            raise InputError(f"inner must be a Recogniser; got {type(inner).__name__}")
        if config is None:
            config = tracking_config_for(inner)
        if not isinstance(config, TrackingConfig):
            raise InputError(f"config must be a TrackingConfig; got {type(config).__name__}")
        self.inner = inner
        self.description = description
        self.track = track
        self.config = config
        self.name = f"{inner.name}+track"

    def predict_frames(
        self,
        scanlines: np.ndarray,
        encoders: np.ndarray,
        time: np.ndarray,
        episode: np.ndarray,
    ) -> Percept:
        """Each frame judged alone by the inner recogniser, with no track: the single-frame
        answer beside :meth:`predict_sequence`. An inner recogniser that reads the turn rate
        (``turn_input``) gets each frame's from the encoders (:func:`encoder_turn_rates`);
        the others answer as :meth:`~linescan.perception.base.Recogniser.predict` does.

        Parameters are those of :meth:`track_sequence`.
        """
        x = as_scanlines(scanlines)
        encoders, time, episode = self._sequence_arrays(x.shape[0], encoders, time, episode)
        turn_rate = encoder_turn_rates(encoders, time, episode, self.description)
        return inner_answer(self.inner, x, turn_rate)[0]

    def predict_sequence(
        self,
        scanlines: np.ndarray,
        encoders: np.ndarray,
        time: np.ndarray,
        episode: np.ndarray,
    ) -> Percept:
        """A percept per frame of a sequence, the ball decided with the track.

        Parameters and errors are those of :meth:`track_sequence`.
        """
        return self.track_sequence(scanlines, encoders, time, episode).percept

    def track_sequence(
        self,
        scanlines: np.ndarray,
        encoders: np.ndarray,
        time: np.ndarray,
        episode: np.ndarray,
    ) -> TrackedSequence:
        """Percepts and the track of each frame of a sequence.

        Parameters
        ----------
        scanlines : numpy.ndarray, shape (N, 64)
            Grey levels (uint8 0–255 or float 0–1), episode after episode, in time order.
        encoders : numpy.ndarray of int, shape (N, 2)
            Wheel counters of each frame.
        time : numpy.ndarray of float, shape (N,)
            Seconds.
        episode : numpy.ndarray of int, shape (N,)
            Episode of each frame (contiguous; a new episode starts a new track).

        Returns
        -------
        TrackedSequence
            The percept has the inner recogniser's fields with the ball replaced.

        Raises
        ------
        InputError
            On bad scanlines, arrays whose lengths disagree, or an inner recogniser that labels
            no pixels.
        """
        x = as_scanlines(scanlines)
        encoders, time, episode = self._sequence_arrays(x.shape[0], encoders, time, episode)
        turn_rate = encoder_turn_rates(encoders, time, episode, self.description)
        base, evidence = inner_answer(self.inner, x, turn_rate)
        if base.ball_extent is None or base.labels is None:
            raise InputError(f"{self.inner.name} labels no pixels; the tracker needs ball extents")
        regions = find_regions(x, self.config.edge_threshold)
        pixel_region = regions.pixel_region
        seen, extent, track_centre, track_status, track_in_view = self._decide(
            base, regions, pixel_region, evidence, turn_rate, encoders, time, episode
        )
        labels = base.labels.copy()
        was_ball = labels == Label.BALL
        labels[was_ball] = Label.WALL
        columns = np.arange(labels.shape[1])
        inside = (
            seen[:, np.newaxis]
            & (columns >= extent[:, :1])
            & (columns <= extent[:, 1:])
            & (base.labels != Label.ROBOT)
            & (base.labels != Label.GOAL)
        )
        labels[inside] = Label.BALL
        # The extent keeps what the decision gave, even where goal pixels were left untouched.
        centre = np.where(seen, extent.sum(axis=1) / 2.0, np.nan)
        same = seen == base.ball_seen
        distance = base.ball_distance
        if distance is not None:
            distance = np.where(same & seen, distance, np.nan)
        percept = replace(
            base,
            ball_seen=seen,
            ball_centre=centre,
            ball_extent=extent.astype(base.ball_extent.dtype),
            labels=labels,
            ball_distance=distance,
        )
        return TrackedSequence(percept, track_centre, track_status, track_in_view)

    @staticmethod
    def _sequence_arrays(
        n: int, encoders: object, time: object, episode: object
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        encoders = np.asarray(encoders)
        time = np.asarray(time, dtype=np.float64)
        episode = np.asarray(episode)
        if encoders.shape != (n, 2) or time.shape != (n,) or episode.shape != (n,):
            raise InputError(
                f"encoders, time and episode must have shapes ({n}, 2), ({n},), ({n},) for {n} "
                f"scanlines; got {encoders.shape}, {time.shape}, {episode.shape}"
            )
        return encoders, time, episode

    def _decide(
        self,
        base: Percept,
        regions,
        pixel_region: np.ndarray,
        evidence: np.ndarray,
        turn_rates: np.ndarray,
        encoders: np.ndarray,
        time: np.ndarray,
        episode: np.ndarray,
    ) -> tuple[np.ndarray, ...]:
        """Walk the episodes side by side: the decided ball and the track of each frame."""
        cfg = self.config
        grid = episode_grid(episode)
        n_episodes, length = grid.shape
        tracker = BallTracker(self.description, self.track)
        seen_out = np.zeros(base.ball_seen.shape[0], dtype=bool)
        extent_out = np.full((base.ball_seen.shape[0], 2), -1, dtype=np.int64)
        centre_out = np.full(base.ball_seen.shape[0], -1.0)
        status_out = np.zeros(base.ball_seen.shape[0], dtype=np.int8)
        in_view_out = np.zeros(base.ball_seen.shape[0], dtype=bool)
        base_extent = np.asarray(base.ball_extent, dtype=np.int64)
        robot = base.labels == Label.ROBOT
        last_pixel = base.labels.shape[1] - 1
        clock = np.zeros(n_episodes)
        counts = np.zeros((n_episodes, 2), dtype=np.int64)
        period = self.description.control_period
        # NaN evidence (no hook) is never weak.
        weak = evidence < cfg.steady_evidence
        # Each sighting's log-odds, summed over a track's sightings (NaN, no hook, never passes).
        log_odds = _log_odds(evidence)
        needed = None if cfg.track_evidence is None else float(_log_odds(cfg.track_evidence))
        track_odds = np.zeros(n_episodes)
        for step in range(length):
            frame = grid[:, step]
            live = frame >= 0
            rows = np.where(live, frame, 0)
            # Finished episodes stand still at the control period, seeing nothing.
            clock = np.where(live, time[rows], clock + period)
            counts = np.where(live[:, np.newaxis], encoders[rows], counts)
            # The turn rate by the encoders; an episode's first frame is taken at rest.
            turn_rate = np.where(live, turn_rates[rows], 0.0)
            if step == 0:
                tracker.reset()
            predicted = tracker.predict(clock, counts) if step else None
            ball = live & base.ball_seen[rows]
            extent = np.where(ball[:, np.newaxis], base_extent[rows], -1)
            found = coast = confirmed = np.zeros(n_episodes, dtype=bool)
            if predicted is not None:
                confirmed = predicted.status == TrackStatus.CONFIRMED
                # Where to look for a missed ball: a confirmed track inside the view whose
                # bearing is known well enough to point at a region.
                inside = np.abs(predicted.bearing) < 0.5 * self.description.fov
                expect = confirmed & inside & live & (predicted.bearing_sd <= cfg.search_bearing_sd)
                # A missed ball: the region under the predicted centre, if it fits.
                missed = expect & ~ball
                centre = np.clip(np.rint(predicted.centre), 0, last_pixel).astype(np.int64)
                region = pixel_region[rows, centre]
                first, last = regions.first[region], regions.last[region]
                width = last - first + 1
                want = predicted.extent[:, 1] - predicted.extent[:, 0] + 1
                fits = (
                    (width >= cfg.min_width_ratio * want)
                    & (width <= cfg.max_width_ratio * want)
                    & (regions.mean[region] >= cfg.min_region_mean)
                    & ~robot[rows, centre]
                )
                found = missed & fits
                extent = np.where(found[:, np.newaxis], np.column_stack([first, last]), extent)
                ball = ball | found
                coast = (
                    missed & predicted.in_view & ~found & cfg.coast_predicted & ~robot[rows, centre]
                )
            # The filter's step: its gate refuses a false ball against a confirmed track.
            track = tracker.step(clock, counts, ball, extent)
            refused = ball & ~track.measured
            # The track's sightings together: a new track starts from this one's log-odds.
            sighting = np.where(ball & ~found, log_odds[rows], 0.0)
            track_odds = np.where(
                track.measured,
                np.where(track.hits <= 1, sighting, track_odds + sighting),
                np.where(track.status == TrackStatus.NONE, 0.0, track_odds),
            )
            sure_track = False if needed is None else track.measured & (track_odds >= needed)
            # A ball is reported where a track confirmed before this frame takes it in (and is
            # still confirmed after it), or at once where the robot turns too slowly for blur
            # to make the single frame doubtful (unless the inner recogniser doubts it).
            trusted = (
                (confirmed & (track.status == TrackStatus.CONFIRMED))
                | found
                | coast
                | ((np.abs(turn_rate) <= cfg.steady_turn_rate) & ~weak[rows])
                | cfg.report_tentative
            )
            # A ball the inner recogniser is sure of needs no track, and beats a refusal.
            sure = (
                False if cfg.sure_evidence is None else ball & (evidence[rows] >= cfg.sure_evidence)
            )
            report = ((ball | coast) & trusted & ~refused) | sure | sure_track
            decided = np.where(coast[:, np.newaxis], track.extent, extent)
            report &= (decided[:, 0] >= 0) & live
            out = frame[live]
            seen_out[out] = report[live]
            extent_out[out] = np.where(report[live, np.newaxis], decided[live], -1)
            centre_out[out] = track.centre[live]
            status_out[out] = track.status[live]
            in_view_out[out] = track.in_view[live]
        return seen_out, extent_out, centre_out, status_out, in_view_out
