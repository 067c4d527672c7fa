"""The walk of the tracking recogniser: the episodes side by side, frame by frame, with the track.

:func:`decide_sequence` runs a :class:`~linescan.modeling.ball_track.BallTracker` over every
episode of a sequence at once (row e of :func:`episode_grid` is episode e) and decides at each
frame the doubtful cases of :mod:`linescan.modeling.tracking`: a ball the gate refuses, a ball
seen in a fast turn, a ball missed where the track predicts one.
"""

from __future__ import annotations

import numpy as np

from linescan.labels import Label
from linescan.modeling.ball_track import BallTrack, BallTrackConfig, BallTracker, TrackStatus
from linescan.modeling.tracking.config import TrackingConfig
from linescan.perception.edges import Regions
from linescan.representations.percept import Percept
from linescan.representations.robot import RobotDescription

__all__ = ["decide_sequence", "episode_grid"]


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


def decide_sequence(
    base: Percept,
    regions: Regions,
    evidence: np.ndarray,
    turn_rates: np.ndarray,
    encoders: np.ndarray,
    time: np.ndarray,
    episode: np.ndarray,
    description: RobotDescription,
    track: BallTrackConfig,
    config: TrackingConfig,
) -> tuple[np.ndarray, ...]:
    """Walk the episodes side by side: the decided ball and the track of each frame.

    Parameters
    ----------
    base : Percept
        The inner recogniser's percept of the N frames (with ``ball_extent`` and ``labels``).
    regions : Regions
        The frames' edge regions (at ``config.edge_threshold``).
    evidence : numpy.ndarray of float, shape (N,)
        How sure the inner recogniser is of each ball it reports (NaN without its hook:
        :func:`~linescan.modeling.tracking.recogniser.inner_answer`).
    turn_rates : numpy.ndarray of float, shape (N,)
        Each frame's turn rate by the encoders
        (:func:`~linescan.modeling.odometry.encoder_turn_rates`).
    encoders : numpy.ndarray of int, shape (N, 2)
    time : numpy.ndarray of float, shape (N,)
    episode : numpy.ndarray of int, shape (N,)
        The sequence, as
        :meth:`~linescan.modeling.tracking.recogniser.TrackingRecogniser.track_sequence` takes it.
    description : RobotDescription
        The robot (odometry and camera).
    track : BallTrackConfig
        The filter's numbers.
    config : TrackingConfig
        How the track decides doubtful frames.

    Returns
    -------
    tuple of numpy.ndarray
        The decided ``ball_seen`` (N,) and ``ball_extent`` (N, 2), and the track's centre,
        status and in-view flag of each frame (N,).
    """
    cfg = config
    grid = episode_grid(episode)
    n_episodes, length = grid.shape
    tracker = BallTracker(description, track)
    n = base.ball_seen.shape[0]
    seen_out = np.zeros(n, dtype=bool)
    extent_out = np.full((n, 2), -1, dtype=np.int64)
    centre_out = np.full(n, -1.0)
    status_out = np.zeros(n, dtype=np.int8)
    in_view_out = np.zeros(n, dtype=bool)
    base_extent = np.asarray(base.ball_extent, dtype=np.int64)
    missing = _MissedBallSearch(regions, base.labels == Label.ROBOT, description, cfg)
    clock = np.zeros(n_episodes)
    counts = np.zeros((n_episodes, 2), dtype=np.int64)
    period = description.control_period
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
        ball = live & base.ball_seen[rows]
        extent = np.where(ball[:, np.newaxis], base_extent[rows], -1)
        found = coast = confirmed = np.zeros(n_episodes, dtype=bool)
        if step:
            predicted = tracker.predict(clock, counts)
            confirmed = predicted.status == TrackStatus.CONFIRMED
            found, coast, extent = missing.look(predicted, confirmed, rows, live, ball, extent)
            ball = ball | found
        # The filter's step: its gate refuses a false ball against a confirmed track.
        track = tracker.step(clock, counts, ball, extent)
        # The track's sightings together: a new track starts from this one's log-odds.
        sighting = np.where(ball & ~found, log_odds[rows], 0.0)
        track_odds = _summed_odds(track, sighting, track_odds)
        sure_track = False if needed is None else track.measured & (track_odds >= needed)
        steady = (np.abs(turn_rate) <= cfg.steady_turn_rate) & ~weak[rows]
        sure = False if cfg.sure_evidence is None else ball & (evidence[rows] >= cfg.sure_evidence)
        report, decided = _reported(
            cfg, track, ball, extent, found, coast, confirmed, steady, sure | sure_track
        )
        report &= live
        out = frame[live]
        seen_out[out] = report[live]
        extent_out[out] = np.where(report[live, np.newaxis], decided[live], -1)
        centre_out[out] = track.centre[live]
        status_out[out] = track.status[live]
        in_view_out[out] = track.in_view[live]
    return seen_out, extent_out, centre_out, status_out, in_view_out


def _log_odds(probability: np.ndarray | float) -> np.ndarray:
    """``log(p / (1 − p))``: infinite at 0 and 1, NaN for NaN."""
    probability = np.asarray(probability, dtype=np.float64)
    with np.errstate(divide="ignore"):
        return np.log(probability) - np.log1p(-probability)


class _MissedBallSearch:
    """Where a confirmed track predicts a ball that the inner recogniser did not report.

    Parameters
    ----------
    regions : Regions
        The edge regions of the sequence's frames.
    robot : numpy.ndarray of bool, shape (N, n_pixels)
        Pixels the inner recogniser labels robot (an opponent there hides the ball).
    description : RobotDescription
        The camera's field of view.
    config : TrackingConfig
        The search's numbers.
    """

    def __init__(
        self,
        regions: Regions,
        robot: np.ndarray,
        description: RobotDescription,
        config: TrackingConfig,
    ) -> None:
        self.regions = regions
        self.pixel_region = regions.pixel_region
        self.robot = robot
        self.half_fov = 0.5 * description.fov
        self.config = config

    def look(
        self,
        predicted: BallTrack,
        confirmed: np.ndarray,
        rows: np.ndarray,
        live: np.ndarray,
        ball: np.ndarray,
        extent: np.ndarray,
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The missed balls of one step of the episodes (E of them) where ``confirmed`` tracks
        predict the ball as ``predicted`` says, ``live`` episodes at frames ``rows`` report
        ``ball`` of ``extent``.

        Returns ``found`` (E,): the region under the predicted centre fits and is taken as the
        ball; ``coast`` (E,): none fits, and the predicted extent stands in while the track
        coasts; and ``extent`` (E, 2) with the regions found put in.
        """
        cfg, regions = self.config, self.regions
        # Where to look for a missed ball: a confirmed track inside the view whose bearing is
        # known well enough to point at a region.
        inside = np.abs(predicted.bearing) < self.half_fov
        expect = confirmed & inside & live & (predicted.bearing_sd <= cfg.search_bearing_sd)
        # A missed ball: the region under the predicted centre, if it fits.
        missed = expect & ~ball
        last_pixel = self.robot.shape[1] - 1
        centre = np.clip(np.rint(predicted.centre), 0, last_pixel).astype(np.int64)
        region = self.pixel_region[rows, centre]
        first, last = regions.first[region], regions.last[region]
        width = last - first + 1
        want = predicted.extent[:, 1] - predicted.extent[:, 0] + 1
        no_robot = ~self.robot[rows, centre]
        fits = (
            (width >= cfg.min_width_ratio * want)
            & (width <= cfg.max_width_ratio * want)
            & (regions.mean[region] >= cfg.min_region_mean)
            & no_robot
        )
        found = missed & fits
        extent = np.where(found[:, np.newaxis], np.column_stack([first, last]), extent)
        coast = missed & predicted.in_view & ~found & cfg.coast_predicted & no_robot
        return found, coast, extent


def _summed_odds(track: BallTrack, sighting: np.ndarray, track_odds: np.ndarray) -> np.ndarray:
    """Each track's log-odds after a step: its sightings summed, a new track from its first."""
    return np.where(
        track.measured,
        np.where(track.hits <= 1, sighting, track_odds + sighting),
        np.where(track.status == TrackStatus.NONE, 0.0, track_odds),
    )


def _reported(
    cfg: TrackingConfig,
    track: BallTrack,
    ball: np.ndarray,
    extent: np.ndarray,
    found: np.ndarray,
    coast: np.ndarray,
    confirmed: np.ndarray,
    steady: np.ndarray,
    sure: np.ndarray | bool,
) -> tuple[np.ndarray, np.ndarray]:
    """Whether each episode's ball is reported at a step, and its extent.

    A ball is reported where a track confirmed before this frame takes it in (and is still
    confirmed after it), or at once where the robot turns too slowly for blur to make the
    single frame doubtful (``steady``, unless the inner recogniser doubts it); one the gate
    refuses is not, unless the evidence is ``sure`` (which needs no track).
    """
    refused = ball & ~track.measured
    trusted = (
        (confirmed & (track.status == TrackStatus.CONFIRMED))
        | found
        | coast
        | steady
        | cfg.report_tentative
    )
    report = ((ball | coast) & trusted & ~refused) | sure
    decided = np.where(coast[:, np.newaxis], track.extent, extent)
    return report & (decided[:, 0] >= 0), decided
