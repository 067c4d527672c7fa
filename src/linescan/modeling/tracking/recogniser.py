"""The tracking recogniser (:class:`TrackingRecogniser`) and its answer (:class:`TrackedSequence`).

:func:`inner_answer` is the inner recogniser's percept with how sure it is of its ball (the
optional ``predict_with_ball_probability`` hook); the walk that decides each frame with the
track is :func:`~linescan.modeling.tracking.decide.decide_sequence`.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from linescan.errors import InputError
from linescan.labels import Label
from linescan.modeling.ball_track import DEFAULT_BALL_TRACK, BallTrackConfig
from linescan.modeling.odometry import encoder_turn_rates
from linescan.modeling.tracking.config import TrackingConfig, tracking_config_for
from linescan.modeling.tracking.decide import decide_sequence
from linescan.perception.base import Recogniser
from linescan.perception.edges import find_regions
from linescan.representations.percept import Percept
from linescan.representations.robot import RobotDescription
from linescan.validation import as_scanlines

__all__ = ["TrackedSequence", "TrackingRecogniser", "inner_answer"]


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
        (``turn_input``) gets each frame's from the encoders (:func:`~linescan.modeling.
        odometry.encoder_turn_rates`); the others answer as :meth:`~linescan.perception.base.
        Recogniser.predict` does.

        Parameters are those of :meth:`track_sequence`.
        """
        x, encoders, time, episode, turn_rate = self._inputs(scanlines, encoders, time, episode)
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
        x, encoders, time, episode, turn_rate = self._inputs(scanlines, encoders, time, episode)
        base, evidence = inner_answer(self.inner, x, turn_rate)
        if base.ball_extent is None or base.labels is None:
            raise InputError(f"{self.inner.name} labels no pixels; the tracker needs ball extents")
        regions = find_regions(x, self.config.edge_threshold)
        seen, extent, track_centre, track_status, track_in_view = decide_sequence(
            base,
            regions,
            evidence,
            turn_rate,
            encoders,
            time,
            episode,
            self.description,
            self.track,
            self.config,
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

    def _inputs(
        self, scanlines: object, encoders: object, time: object, episode: object
    ) -> tuple[np.ndarray, ...]:
        """The scanlines and the sequence's arrays, checked, and each frame's turn rate."""
        x = as_scanlines(scanlines)
        n = x.shape[0]
        encoders = np.asarray(encoders)
        time = np.asarray(time, dtype=np.float64)
        episode = np.asarray(episode)
        if encoders.shape != (n, 2) or time.shape != (n,) or episode.shape != (n,):
            raise InputError(
                f"encoders, time and episode must have shapes ({n}, 2), ({n},), ({n},) for {n} "
                f"scanlines; got {encoders.shape}, {time.shape}, {episode.shape}"
            )
        turn_rate = encoder_turn_rates(encoders, time, episode, self.description)
        return x, encoders, time, episode, turn_rate
