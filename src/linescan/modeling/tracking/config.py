"""How the tracking recogniser decides doubtful frames: :class:`TrackingConfig` and its defaults.

:data:`DEFAULT_TRACKING` is the default over a single-frame recogniser, :data:`MOTION_TRACKING`
over one that reads the turn rate; :func:`tracking_config_for` picks between them. The ball
filter's own numbers are :class:`~linescan.modeling.ball_track.BallTrackConfig`.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

from linescan.errors import InputError
from linescan.perception.base import Recogniser
from linescan.perception.edges import EDGE_THRESHOLD_MEANING, MAX_EDGE_THRESHOLD
from linescan.validation import NON_NEGATIVE, Instance, Number, check_fields, checked

__all__ = ["DEFAULT_TRACKING", "MOTION_TRACKING", "TrackingConfig", "tracking_config_for"]


#: What the rules' numbers may be: flags, finite numbers ≥ 0 (NON_NEGATIVE; the edge threshold
#: in (0, MAX_EDGE_THRESHOLD]) and probabilities.
_FLAG = Instance(bool)
_PROBABILITY = Number(0.0, 1.0, meaning="it is a probability")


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

    report_tentative: bool = checked(False, _FLAG)
    edge_threshold: float = checked(
        0.15, Number(0.0, MAX_EDGE_THRESHOLD, above=True, meaning=EDGE_THRESHOLD_MEANING)
    )
    min_width_ratio: float = checked(0.4, NON_NEGATIVE)
    max_width_ratio: float = checked(2.5, NON_NEGATIVE)
    min_region_mean: float = checked(0.3, NON_NEGATIVE)
    coast_predicted: bool = checked(True, _FLAG)
    search_bearing_sd: float = checked(0.04, NON_NEGATIVE)
    steady_turn_rate: float = checked(2.0, NON_NEGATIVE)
    sure_evidence: float | None = None  # None (off), or a probability: __post_init__
    steady_evidence: float = checked(0.7, _PROBABILITY)
    track_evidence: float | None = None  # the same

    def __post_init__(self) -> None:
        check_fields(self)
        for name in ("sure_evidence", "track_evidence"):
            value = getattr(self, name)
            if value is not None:
                _PROBABILITY(value, f"TrackingConfig.{name}")
        if self.min_width_ratio > self.max_width_ratio:
            raise InputError("TrackingConfig.min_width_ratio must not exceed max_width_ratio")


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
