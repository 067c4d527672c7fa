"""Matches with and without a ball model: how long the robot searches, how often it scores.

Three arms play the same episodes (the same platform seed: the same kick-offs, slip and noise)
with the same recogniser; they differ only in what the player keeps of past frames:

* ``no ball model`` — each frame judged alone (condition f of ``linescan match``): the
  behaviours know the ball only while it is in view, and the search turns the same way every
  time, not knowing where the ball went;
* ``ball memory`` — the last sighting kept in the attack frame by odometry
  (:class:`~linescan.modeling.ball.BallMemory`, condition a): the search turns towards its
  bearing and the approach goes on to where the ball was;
* ``ball track`` — the memory and the ball filter
  (:class:`~linescan.modeling.ball_track.BallTracker`, condition e), whose track tells the
  search on which side the ball left the view.

The search time of an episode is the mean spell of the ball out of the camera's view until it is
in view again (the simulator's truth). The paired change of the ball track against each of the
other arms is ``100 · mean(track − other) / mean(other)`` over the episodes with a spell in both,
with the normal interval of the paired differences on the same scale.

Free-play spells are over different situations in each arm. The *search trials*
(:func:`run_search_trials`) put every arm in the same ones instead: a seeded scene with the ball
in view, a few frames for the player to take it in, then a scripted turn away from it (or the
ball rolled out of view); from the first frame with the ball out of view the player searches on
its own percepts, and the trial's search time runs until the ball is in view again (the
simulator's truth), capped. The arms play the same scenes with the same platform seed, paired
trial by trial, on the shipped recogniser and on the true labels.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from linescan.behaviour import BEHAVIOURS, DEFAULT_BEHAVIOUR, BehaviourConfig
from linescan.behaviour.behaviours import wheel_speeds
from linescan.errors import InputError
from linescan.evaluation.benchmark import Record
from linescan.evaluation.match import (
    BOOTSTRAP_RESAMPLES,
    BOOTSTRAP_SEED,
    TRUTH,
    Condition,
    EpisodeResults,
    _conditions,
    _perceiver_of,
    _percept_of,
    _player_for,
    fitted_recogniser,
    play_matches,
)
from linescan.evaluation.stats import CONFIDENCE, mean_sd, paired_loss, wilson_interval
from linescan.labels import Label
from linescan.modeling.ball_track import DEFAULT_BALL_TRACK, BallTrackConfig
from linescan.modeling.odometry import wrap_angle
from linescan.perception.base import Recogniser
from linescan.perception.registry import resolve_method
from linescan.platform.simulated import SimulatedPlatform
from linescan.representations.robot import MotionRequest
from linescan.validation import as_count, as_number, as_seed

__all__ = [
    "DEFAULT_SEARCH_TRIALS",
    "SEARCH_ARMS",
    "SEARCH_CHANGES",
    "SEARCH_MEASURES",
    "TRIAL_ARMS",
    "TRIAL_KINDS",
    "TRIAL_METHODS",
    "SearchComparison",
    "SearchTrialConfig",
    "SearchTrials",
    "TrialResults",
    "TrialScenes",
    "compare_search",
    "play_search_trials",
    "print_search",
    "print_trials",
    "run_search_trials",
    "search_table",
    "trial_scenes",
    "trials_table",
]

#: The arms, as the table names them: no ball model, the last sighting kept, and the track.
SEARCH_ARMS = ("no ball model", "ball memory", "ball track")

#: What is compared, per episode: metric name, the table's words, the scale to print it on.
SEARCH_MEASURES = (
    ("search_time", "search spell, s (ball out of view until in view again)", 1.0),
    ("out_of_view", "ball out of view, % of the time", 100.0),
    ("searching", "in the search behaviour, % of the time", 100.0),
)

#: The arms the ball track is compared with, and the suffix of the change's metric name
#: (``search_time_change_vs_none`` …).
SEARCH_CHANGES = (("no ball model", "none"), ("ball memory", "memory"))


@dataclass(frozen=True)
class SearchComparison:
    """Per-episode figures of the arms and their summary records.

    Attributes
    ----------
    search_time, out_of_view, searching, time_to_ball, goals : dict of str to numpy.ndarray
        By arm, shape (E,): mean search spell (ball out of view until in view again, seconds;
        NaN without one), share of the time with the ball out of view, share of the time in
        the search behaviour, time to the first touch of the ball (seconds; NaN for none) and
        goals scored.
    records : list of Record
        ``dataset`` ``"match-search"``; per arm (the arm as ``method``) each metric of
        :data:`SEARCH_MEASURES` (mean, sd), ``time_to_ball`` (median) and ``goals`` (mean, sd);
        for the ball track, ``MEASURE_change_vs_none`` and ``MEASURE_change_vs_memory``: its
        paired change in percent against each other arm, over the episodes where both have the
        figure.
    """

    search_time: dict[str, np.ndarray]
    out_of_view: dict[str, np.ndarray]
    searching: dict[str, np.ndarray]
    time_to_ball: dict[str, np.ndarray]
    goals: dict[str, np.ndarray]
    records: list[Record]

    def measure(self, name: str) -> dict[str, np.ndarray]:
        """The per-episode figures of one metric of :data:`SEARCH_MEASURES`, by arm."""
        return getattr(self, name)


def _paired_change(after: np.ndarray, before: np.ndarray) -> tuple[float, float, float, int]:
    """``100 · mean(after − before) / mean(before)`` and its interval, over finite pairs."""
    both = np.isfinite(after) & np.isfinite(before)
    if not both.any() or before[both].mean() == 0:
        return float("nan"), float("nan"), float("nan"), 0
    # paired_loss gives 100 · mean(after − before) and its interval: as a share of before.
    change, low, high = (v / before[both].mean() for v in paired_loss(after[both], before[both]))
    return change, low, high, int(both.sum())


def compare_search(
    n_matches: int = 30,
    duration: float = 60.0,
    seed: int = 5,
    method: str = "best",
    ball_track: BallTrackConfig = DEFAULT_BALL_TRACK,
) -> SearchComparison:
    """Play the same episodes with no ball model, with the ball memory and with the ball track.

    Parameters
    ----------
    n_matches : int
        Episodes per arm, played side by side.
    duration : float
        Simulated seconds per episode.
    seed : int
        The platform's seed, shared by the arms (paired episodes).
    method : str
        The recogniser (``best`` resolves through the registry; a learning one is fitted on
        paper-train seed 0, as ``linescan match`` fits it).
    ball_track : BallTrackConfig
        The filter of the tracked arm.

    Returns
    -------
    SearchComparison
    """
    n_matches = as_count(n_matches, "n_matches", minimum=1)
    duration = as_number(duration, "duration", minimum=0.0, strict=True)
    seed = as_seed(seed)
    if not isinstance(ball_track, BallTrackConfig):
        raise InputError(f"ball_track must be a BallTrackConfig; got {type(ball_track).__name__}")
    conditions = _conditions(resolve_method(method))
    arms = dict(zip(SEARCH_ARMS, (conditions["f"], conditions["a"], conditions["e"]), strict=True))
    recogniser = fitted_recogniser(conditions["a"].method)
    results: dict[str, EpisodeResults] = {
        arm: play_matches(
            condition,
            n_matches,
            duration,
            seed,
            recogniser=recogniser,
            ball_track=ball_track if condition.ball_track else None,
        )
        for arm, condition in arms.items()
    }
    searching = BEHAVIOURS.index("search")
    comparison = {
        "search_time": {arm: r.search_time for arm, r in results.items()},
        "out_of_view": {arm: r.out_of_view for arm, r in results.items()},
        "searching": {arm: r.behaviour_share[:, searching] for arm, r in results.items()},
        "time_to_ball": {arm: r.time_to_ball for arm, r in results.items()},
        "goals": {arm: r.goals.astype(float) for arm, r in results.items()},
    }
    records: list[Record] = []
    for arm in SEARCH_ARMS:
        for metric, _, _ in SEARCH_MEASURES:
            values = comparison[metric][arm]
            finite = values[np.isfinite(values)]
            spread = mean_sd(finite)
            records.append(
                Record(
                    arm,
                    metric,
                    "match-search",
                    seed,
                    spread.mean,
                    None,
                    None,
                    spread.sd,
                    n=finite.size,
                )
            )
        touched = comparison["time_to_ball"][arm]
        touched = touched[np.isfinite(touched)]
        median = float(np.median(touched)) if touched.size else float("nan")
        records.append(
            Record(arm, "time_to_ball", "match-search", seed, median, None, None, n=touched.size)
        )
        scored = mean_sd(comparison["goals"][arm])
        records.append(
            Record(
                arm, "goals", "match-search", seed, scored.mean, None, None, scored.sd, n=n_matches
            )
        )
    for metric, _, _ in SEARCH_MEASURES:
        for other, suffix in SEARCH_CHANGES:
            change, low, high, n = _paired_change(
                comparison[metric]["ball track"], comparison[metric][other]
            )
            if n:
                records.append(
                    Record(
                        "ball track",
                        f"{metric}_change_vs_{suffix}",
                        "match-search",
                        seed,
                        change,
                        low,
                        high,
                        n=n,
                    )
                )
    return SearchComparison(**comparison, records=records)


def search_table(comparison: SearchComparison) -> list[list[str]]:
    """Rows of the side-by-side table: a header, each measure, time to ball, goals, changes."""

    def find(arm: str, metric: str) -> Record | None:
        return next((r for r in comparison.records if r.method == arm and r.metric == metric), None)

    def cell(arm: str, metric: str, scale: float = 1.0) -> str:
        record = find(arm, metric)
        if record is None or np.isnan(record.value):
            return "–"
        spread = "" if record.sd is None else f" ± {scale * record.sd:.2f}"
        return f"{scale * record.value:.2f}{spread}"

    rows = [["", *SEARCH_ARMS]]
    for metric, words, scale in SEARCH_MEASURES:
        rows.append([f"{words} (mean ± sd)", *(cell(a, metric, scale) for a in SEARCH_ARMS)])
    rows.append(["time to the ball, s (median)", *(cell(a, "time_to_ball") for a in SEARCH_ARMS)])
    rows.append(["goals per episode (mean ± sd)", *(cell(a, "goals") for a in SEARCH_ARMS)])
    for metric, words, _ in SEARCH_MEASURES:
        for other, suffix in SEARCH_CHANGES:
            change = find("ball track", f"{metric}_change_vs_{suffix}")
            if change is None:
                continue
            cells = ["" for _ in SEARCH_ARMS]
            cells[-1] = f"{change.value:+.1f} [{change.low:+.1f}, {change.high:+.1f}]"
            name = words.split(",")[0]
            rows.append([f"track vs {other}: {name}, change % (paired 95 % CI)", *cells])
    return rows


def print_search(comparison: SearchComparison, stream=None) -> None:
    """Print :func:`search_table` as a table."""
    from rich.console import Console
    from rich.table import Table

    rows = search_table(comparison)
    n = len(next(iter(comparison.goals.values())))
    table = Table(title=f"matches with and without a ball model ({n} paired episodes)")
    for i, name in enumerate(rows[0]):
        table.add_column(name, justify="left" if i == 0 else "right")
    for row in rows[1:]:
        table.add_row(*row)
    Console(file=stream, highlight=False, width=200).print(table)


# --- Search trials: the same lost-ball scenes for every arm ------------------------------------

#: How the ball leaves the view in a trial: the robot turns away, or the ball rolls away.
TRIAL_KINDS = ("turn", "roll")

#: The recognisers the trials run by default: the shipped one, and the true labels (to tell the
#: model's share of the search from recognition's).
TRIAL_METHODS = ("best", TRUTH)


@dataclass(frozen=True)
class SearchTrialConfig:
    """The scenes and clock of :func:`run_search_trials`.

    A trial puts the robot on the field with the ball in view in front of it, lets the player
    watch it for ``watch_time`` (standing still, so that its model takes the ball in), then
    makes the ball leave the view: the robot turns away on the spot (``turn``), on past the
    ball's leaving by ``overturn``, or the ball rolls away sideways (``roll``). From then (the
    ball out of view, by the simulator's truth) the player runs on its own percepts until the
    ball is in view again, or ``cap`` seconds pass.

    Attributes
    ----------
    cap : float
        Seconds of search after which a trial counts as not found (> 0).
    watch_time : float
        Seconds the robot stands and watches the ball before it leaves the view.
    leave_limit : float
        Seconds the scripted leaving may take; a trial whose ball is still in view then is left
        out (counted).
    roll_share : float
        Share of the trials where the ball rolls away (the others: the robot turns away), 0..1.
    ball_box : tuple of float
        Half length and half width (m) of the central box the ball is placed in.
    distance : tuple of float
        Range of the robot's centre to the ball's centre, m.
    bearing : float
        The ball's bearing at the start is drawn in ``±bearing``, radians (inside the view).
    turn_rate : tuple of float
        Range of the scripted turn's rate, rad/s (its side is drawn, half each way).
    overturn : tuple of float
        Range of the angle the scripted turn goes on past the ball's leaving the view, radians.
    roll_speed : tuple of float
        Range of the rolled ball's speed, m/s, across the line of sight (its side drawn).
    """

    cap: float = 10.0
    watch_time: float = 0.15
    leave_limit: float = 3.0
    roll_share: float = 0.5
    ball_box: tuple[float, float] = (0.3, 0.1)
    distance: tuple[float, float] = (0.1, 0.18)
    bearing: float = 0.15
    turn_rate: tuple[float, float] = (1.0, 3.0)
    overturn: tuple[float, float] = (0.3, 1.5)
    roll_speed: tuple[float, float] = (0.25, 0.45)

    def __post_init__(self) -> None:
        as_number(self.cap, "cap", minimum=0.0, strict=True)
        as_number(self.watch_time, "watch_time", minimum=0.0)
        as_number(self.leave_limit, "leave_limit", minimum=0.0, strict=True)
        share = as_number(self.roll_share, "roll_share", minimum=0.0)
        if share > 1.0:
            raise InputError(f"roll_share must be <= 1; got {self.roll_share!r}")
        as_number(self.bearing, "bearing", minimum=0.0)
        for name in ("ball_box", "distance", "turn_rate", "overturn", "roll_speed"):
            pair = getattr(self, name)
            if not isinstance(pair, tuple | list) or len(pair) != 2:
                raise InputError(f"{name} must be a pair of numbers; got {pair!r}")
            low, high = (as_number(v, name, minimum=0.0) for v in pair)
            if name != "ball_box" and low > high:
                raise InputError(f"{name} must be (low, high) with low <= high; got {pair!r}")


DEFAULT_SEARCH_TRIALS = SearchTrialConfig()


@dataclass(frozen=True)
class TrialScenes:
    """N seeded lost-ball scenes (the same for every arm).

    Attributes
    ----------
    robot_pose : numpy.ndarray of float, shape (N, 1, 3)
        Field-frame ``(x, y, θ)`` of the robot.
    ball_xy : numpy.ndarray of float, shape (N, 2)
    kind : numpy.ndarray of int, shape (N,)
        Index into :data:`TRIAL_KINDS`.
    side : numpy.ndarray of float, shape (N,)
        +1 or −1: the turn's sense (counter-clockwise +1), or the side the ball rolls to (left +1).
    turn_rate : numpy.ndarray of float, shape (N,)
        Signed scripted turn rate, rad/s (0 for a roll).
    overturn : numpy.ndarray of float, shape (N,)
        Seconds the scripted turn goes on after the ball left the view (0 for a roll).
    ball_velocity : numpy.ndarray of float, shape (N, 2)
        The ball's start velocity, m/s (0 for a turn).
    """

    robot_pose: np.ndarray
    ball_xy: np.ndarray
    kind: np.ndarray
    side: np.ndarray
    turn_rate: np.ndarray
    ball_velocity: np.ndarray
    overturn: np.ndarray


def trial_scenes(
    n_trials: int, seed: int, config: SearchTrialConfig = DEFAULT_SEARCH_TRIALS
) -> TrialScenes:
    """Draw ``n_trials`` lost-ball scenes from ``seed`` (same seed, same scenes).

    Returns
    -------
    TrialScenes
    """
    n = as_count(n_trials, "n_trials", minimum=1)
    rng = np.random.default_rng(as_seed(seed))
    half_length, half_width = config.ball_box
    ball = rng.uniform((-half_length, -half_width), (half_length, half_width), size=(n, 2))
    # The robot looks at the ball from a random direction, the ball a little off its axis.
    approach = rng.uniform(-np.pi, np.pi, n)
    distance = rng.uniform(*config.distance, n)
    bearing = rng.uniform(-config.bearing, config.bearing, n)
    robot_xy = ball - distance[:, np.newaxis] * np.column_stack(
        (np.cos(approach), np.sin(approach))
    )
    heading = approach - bearing
    kind = (rng.random(n) < config.roll_share).astype(np.int64)
    side = np.where(rng.random(n) < 0.5, -1.0, 1.0)
    rolls = kind == TRIAL_KINDS.index("roll")
    # A rolled ball starts on the far side of the view, so that it crosses it while watched.
    bearing = np.where(rolls, -side * np.abs(bearing), bearing)
    rate = rng.uniform(*config.turn_rate, n)
    turn_rate = np.where(rolls, 0.0, side * rate)
    overturn = np.where(rolls, 0.0, rng.uniform(*config.overturn, n) / rate)
    # Across the line of sight, to the robot's left for side +1.
    across = approach + 0.5 * np.pi
    speed = np.where(rolls, side * rng.uniform(*config.roll_speed, n), 0.0)
    velocity = speed[:, np.newaxis] * np.column_stack((np.cos(across), np.sin(across)))
    return TrialScenes(
        robot_pose=np.column_stack((robot_xy, heading))[:, np.newaxis, :],
        ball_xy=ball,
        kind=kind,
        side=side,
        turn_rate=turn_rate,
        ball_velocity=velocity,
        overturn=overturn,
    )


@dataclass(frozen=True, eq=False)
class TrialResults:
    """One arm's trials.

    Attributes
    ----------
    search_time : numpy.ndarray of float, shape (N,)
        Seconds from the player's taking over (the ball out of view, the scripted turn done) to
        the ball's being in view again, at most the cap; NaN for a trial left out (the ball not
        in view at the start, or never leaving it).
    found : numpy.ndarray of bool, shape (N,)
        The ball was back in view within the cap.
    exit_side : numpy.ndarray of float, shape (N,)
        Side of the view the ball left by (truth): +1 left, −1 right, NaN when left out.
    first_turn : numpy.ndarray of float, shape (N,)
        Sense of the robot's first turn after the ball left (+1 counter-clockwise, 0 none).
    """

    search_time: np.ndarray
    found: np.ndarray
    exit_side: np.ndarray
    first_turn: np.ndarray

    @property
    def valid(self) -> np.ndarray:
        """Trials that ran: the ball was in view and then left it."""
        return np.isfinite(self.search_time)


def play_search_trials(
    condition: Condition,
    scenes: TrialScenes,
    seed: int,
    *,
    recogniser: Recogniser | None = None,
    config: SearchTrialConfig = DEFAULT_SEARCH_TRIALS,
    ball_track: BallTrackConfig | None = None,
    behaviour: BehaviourConfig = DEFAULT_BEHAVIOUR,
) -> TrialResults:
    """Play the scenes as one batch with the player of ``condition``.

    Parameters
    ----------
    condition : Condition
        The player (its ball model) and its method (``truth``: the true labels).
    scenes : TrialScenes
        From :func:`trial_scenes`.
    seed : int
        The platform's seed (slip and sensor noise), shared by the arms.
    recogniser : Recogniser, optional
        Fitted recogniser for the condition's method (default: fitted here; none for truth).
    config : SearchTrialConfig
    ball_track : BallTrackConfig, optional
        The filter, for a condition with ``ball_track`` (default filter otherwise).
    behaviour : BehaviourConfig
        The player's tunables.

    Returns
    -------
    TrialResults
    """
    if not isinstance(condition, Condition) or condition.opponent:
        raise InputError("condition must be a Condition without an opponent")
    if not isinstance(scenes, TrialScenes):
        raise InputError(f"scenes must be TrialScenes; got {type(scenes).__name__}")
    if recogniser is None and condition.method != TRUTH:
        recogniser = fitted_recogniser(condition.method)
    n = scenes.kind.shape[0]
    platform = SimulatedPlatform(n, 1, seed=as_seed(seed))
    player = _player_for(condition, platform, behaviour, ball_track)
    period = platform.description.control_period
    observation = platform.place(
        scenes.robot_pose, scenes.ball_xy, ball_velocity=scenes.ball_velocity
    )
    clock = _TrialClock(scenes, period, config)
    scripted_turn = wheel_speeds(np.zeros(n), scenes.turn_rate, platform.description)
    rolls = scenes.kind == TRIAL_KINDS.index("roll")
    first_turn = np.zeros(n)
    perceive = _perceiver_of(recogniser, platform)
    while True:
        labels = platform.truth.labels
        clock.tick((labels == Label.BALL).any(axis=1), _truth_bearing(platform))
        if clock.done.all():
            break
        percept = _percept_of(perceive, observation, labels)
        speeds = player.step(observation, percept).wheel_speeds
        # Until the player takes over, the script drives: stand and watch, then turn away (or
        # stand while the ball rolls away).
        scripted = ~clock.searching
        still = scripted & (clock.watching | rolls)
        speeds = np.where(still[:, np.newaxis], 0.0, speeds)
        speeds = np.where((scripted & ~still)[:, np.newaxis], scripted_turn, speeds)
        # The player's first turn of its own: which way it went to look.
        own = clock.searching & (first_turn == 0)
        first_turn[own] = np.sign(speeds[own, 1] - speeds[own, 0])
        observation = platform.step(MotionRequest(speeds))
    return clock.results(first_turn)


class _TrialClock:
    """Per trial, in control steps: the ball leaving the view, the player taking over, the ball
    found again (−1: not yet), all judged on the simulator's truth."""

    def __init__(self, scenes: TrialScenes, period: float, config: SearchTrialConfig) -> None:
        n = scenes.kind.shape[0]
        self.period = period
        self.watch_steps = round(config.watch_time / period)
        self.leave_steps = round(config.leave_limit / period)
        self.cap_steps = round(config.cap / period)
        self.overturn_steps = np.round(scenes.overturn / period).astype(np.int64)
        self.step = -1
        self.exit_at = np.full(n, -1)
        self.left_at = np.full(n, -1)
        self.found_at = np.full(n, -1)
        self.seen_at_start = np.zeros(n, dtype=bool)
        self.exit_side = np.full(n, np.nan)
        self.done = np.zeros(n, dtype=bool)
        self._bearing = np.zeros(n)

    @property
    def watching(self) -> np.ndarray:
        """Still in the watching time (every trial alike), shape (N,)."""
        return np.full(self.exit_at.shape, self.step < self.watch_steps)

    @property
    def searching(self) -> np.ndarray:
        """The player has taken over, shape (N,)."""
        return self.left_at >= 0

    def tick(self, in_view: np.ndarray, bearing: np.ndarray) -> None:
        """Take in one frame's truth: the ball in view (N,) and its bearing (N,), radians."""
        self.step += 1
        step = self.step
        if step == self.watch_steps:
            self.seen_at_start = in_view.copy()
        exiting = (step >= self.watch_steps) & (self.exit_at < 0) & ~in_view & self.seen_at_start
        # It left by the side where it was last in view.
        self.exit_side[exiting] = np.sign(self._bearing[exiting])
        self.exit_at[exiting] = step
        self._bearing = bearing
        taking_over = (
            (self.exit_at >= 0) & ~self.searching & (step - self.exit_at >= self.overturn_steps)
        )
        self.left_at[taking_over] = step
        searched = step - self.left_at
        waiting = self.searching & (self.found_at < 0)
        found = waiting & in_view & (searched > 0) & (searched <= self.cap_steps)
        self.found_at[found] = step
        capped = waiting & ~found & (searched >= self.cap_steps)
        never_left = (self.exit_at < 0) & (step > self.watch_steps + self.leave_steps)
        unseen = (step >= self.watch_steps) & ~self.seen_at_start
        self.done = (self.found_at >= 0) | capped | never_left | unseen

    def results(self, first_turn: np.ndarray) -> TrialResults:
        """The trials' figures; a trial whose ball was not in view, or never left it, is NaN."""
        valid = self.seen_at_start & self.searching
        found = valid & (self.found_at >= 0)
        elapsed = np.where(found, self.found_at - self.left_at, self.cap_steps) * self.period
        return TrialResults(
            search_time=np.where(valid, elapsed, np.nan),
            found=found,
            exit_side=np.where(valid, self.exit_side, np.nan),
            first_turn=np.where(valid, first_turn, 0.0),
        )


def _truth_bearing(platform: SimulatedPlatform) -> np.ndarray:
    """The ball's true bearing from each robot, radians in (−π, π], shape (M,)."""
    truth = platform.truth
    pose = truth.robot_pose
    offset = truth.ball_xy - pose[:, :2]
    return wrap_angle(np.arctan2(offset[:, 1], offset[:, 0]) - pose[:, 2])


#: The arms of the trials, as :data:`SEARCH_ARMS` names them, and their conditions' letters.
TRIAL_ARMS = dict(zip(SEARCH_ARMS, ("f", "a", "e"), strict=True))


@dataclass(frozen=True)
class SearchTrials:
    """The trials of every method and arm, on the same scenes, and their summary.

    Attributes
    ----------
    scenes : TrialScenes
        The N scenes every arm played.
    results : dict of (str, str) to TrialResults
        By ``(method, arm)``.
    cap : float
        The cap, seconds (a trial not found counts as the cap in the means and medians).
    records : list of Record
        ``dataset`` ``"search-trials"``, ``method`` ``"ARM (METHOD)"``: ``search_time_mean``,
        ``search_time_median`` (seconds), ``found`` (share within the cap, Wilson interval),
        ``search_time_mean_far`` and ``search_time_mean_near`` (the mean over trials where the
        ball left by the right-hand side, away from the no-model search's fixed turn, and by the
        left); for the memory and the track,
        ``search_time_mean_change`` and ``search_time_median_change``: paired change in percent
        against no ball model with a paired bootstrap interval, over the trials every arm ran.
    """

    scenes: TrialScenes
    results: dict[tuple[str, str], TrialResults]
    cap: float
    records: list[Record]


def _paired_bootstrap_change(
    after: np.ndarray, before: np.ndarray, statistic: Callable[..., np.ndarray]
) -> tuple[float, float, float]:
    """``100 · (s(after) − s(before)) / s(before)`` and its paired bootstrap interval."""

    def change(a: np.ndarray, b: np.ndarray) -> np.ndarray:
        base = statistic(b, axis=-1)
        with np.errstate(divide="ignore", invalid="ignore"):
            return 100.0 * (statistic(a, axis=-1) - base) / base

    rng = np.random.default_rng(BOOTSTRAP_SEED)
    # The same resampled trials for both arms: the pairing survives the resampling.
    index = rng.integers(0, after.size, size=(BOOTSTRAP_RESAMPLES, after.size))
    resampled = change(after[index], before[index])
    tail = 100.0 * (1.0 - CONFIDENCE) / 2.0
    low, high = np.nanpercentile(resampled, [tail, 100.0 - tail])
    return float(change(after, before)), float(low), float(high)


def run_search_trials(
    n_trials: int = 300,
    seed: int = 7,
    methods: tuple[str, ...] = TRIAL_METHODS,
    config: SearchTrialConfig = DEFAULT_SEARCH_TRIALS,
    ball_track: BallTrackConfig = DEFAULT_BALL_TRACK,
    behaviour: BehaviourConfig = DEFAULT_BEHAVIOUR,
) -> SearchTrials:
    """Play the same lost-ball trials with no ball model, the ball memory and the ball track.

    Parameters
    ----------
    n_trials : int
        Scenes N, played as one batch per method and arm.
    seed : int
        Seed of the scenes and of the platform's slip and noise (shared by the arms: paired).
    methods : tuple of str
        Recognisers (``best`` resolves through the registry; ``truth`` feeds the true labels).
    config : SearchTrialConfig
        The scenes and the cap.
    ball_track : BallTrackConfig
        The filter of the tracked arm.
    behaviour : BehaviourConfig
        The players' tunables (``look_speed`` > 0: the approach looks for a lost ball).

    Returns
    -------
    SearchTrials
    """
    n_trials = as_count(n_trials, "n_trials", minimum=1)
    seed = as_seed(seed)
    if not isinstance(config, SearchTrialConfig):
        raise InputError(f"config must be a SearchTrialConfig; got {type(config).__name__}")
    if not isinstance(ball_track, BallTrackConfig):
        raise InputError(f"ball_track must be a BallTrackConfig; got {type(ball_track).__name__}")
    if not isinstance(behaviour, BehaviourConfig):
        raise InputError(f"behaviour must be a BehaviourConfig; got {type(behaviour).__name__}")
    if isinstance(methods, str) or not methods:
        raise InputError(f"methods must be a non-empty tuple of names; got {methods!r}")
    resolved = [m if m == TRUTH else resolve_method(m) for m in methods]
    scenes = trial_scenes(n_trials, seed, config)
    results: dict[tuple[str, str], TrialResults] = {}
    for method in resolved:
        conditions = _conditions(method)
        recogniser = fitted_recogniser(method)
        for arm, letter in TRIAL_ARMS.items():
            condition = conditions[letter]
            results[method, arm] = play_search_trials(
                condition,
                scenes,
                seed,
                recogniser=recogniser,
                config=config,
                ball_track=ball_track if condition.ball_track else None,
                behaviour=behaviour,
            )
    records = [r for method in resolved for r in _trial_records(method, results, seed)]
    return SearchTrials(scenes=scenes, results=results, cap=config.cap, records=records)


def _trial_records(
    method: str, results: dict[tuple[str, str], TrialResults], seed: int
) -> list[Record]:
    """The summary of one method's arms over the trials all of them ran."""
    ran = np.logical_and.reduce([results[method, arm].valid for arm in SEARCH_ARMS])
    times = {arm: results[method, arm].search_time[ran] for arm in SEARCH_ARMS}
    # The no-model search turns counter-clockwise: a ball gone by the right is on the far side
    # of its turn, one gone by the left on the near side.
    exit_side = results[method, SEARCH_ARMS[0]].exit_side[ran]
    sides = {"far": exit_side < 0, "near": exit_side > 0}
    records: list[Record] = []

    def add(arm: str, metric: str, value: float, low=None, high=None, n: int = 0) -> None:
        records.append(
            Record(f"{arm} ({method})", metric, "search-trials", seed, value, low, high, n=n)
        )

    for arm in SEARCH_ARMS:
        t, n = times[arm], int(ran.sum())
        add(arm, "search_time_mean", float(t.mean()) if n else float("nan"), n=n)
        add(arm, "search_time_median", float(np.median(t)) if n else float("nan"), n=n)
        found = int(results[method, arm].found[ran].sum())
        low, high = wilson_interval(found, n) if n else (np.nan, np.nan)
        add(arm, "found", found / n if n else float("nan"), float(low), float(high), n=n)
        for side, chosen in sides.items():
            value = float(t[chosen].mean()) if chosen.any() else float("nan")
            add(arm, f"search_time_mean_{side}", value, n=int(chosen.sum()))
    if ran.sum() > 1:
        for arm in SEARCH_ARMS[1:]:
            for name, statistic in (("mean", np.mean), ("median", np.median)):
                change = _paired_bootstrap_change(times[arm], times[SEARCH_ARMS[0]], statistic)
                add(arm, f"search_time_{name}_change", *change, n=int(ran.sum()))
    return records


def trials_table(trials: SearchTrials) -> list[list[str]]:
    """Rows of the trials' table: a header, then per method its measures and changes."""
    methods = list(dict.fromkeys(method for method, _ in trials.results))

    def find(arm: str, method: str, metric: str) -> Record | None:
        name = f"{arm} ({method})"
        return next((r for r in trials.records if r.method == name and r.metric == metric), None)

    def cell(arm: str, method: str, metric: str, percent: bool = False) -> str:
        record = find(arm, method, metric)
        if record is None or np.isnan(record.value):
            return "–"
        if metric.endswith("_change"):
            return f"{record.value:+.1f} [{record.low:+.1f}, {record.high:+.1f}]"
        if percent:
            return f"{100 * record.value:.1f} [{100 * record.low:.1f}, {100 * record.high:.1f}]"
        return f"{record.value:.2f}"

    rows = [["", *SEARCH_ARMS]]
    for method in methods:
        n = find(SEARCH_ARMS[0], method, "search_time_mean")
        rows.append([f"{method}: {n.n if n else 0} trials", "", "", ""])
        rows.append(
            ["  search time, s (mean)", *(cell(a, method, "search_time_mean") for a in SEARCH_ARMS)]
        )
        rows.append(
            [
                "  search time, s (median)",
                *(cell(a, method, "search_time_median") for a in SEARCH_ARMS),
            ]
        )
        for side, words in (("far", "right, away from"), ("near", "left, the way of")):
            record = find(SEARCH_ARMS[0], method, f"search_time_mean_{side}")
            rows.append(
                [
                    f"  search time, s (mean; ball gone {words} the fixed turn: "
                    f"{record.n if record else 0})",
                    *(cell(a, method, f"search_time_mean_{side}") for a in SEARCH_ARMS),
                ]
            )
        rows.append(
            [
                f"  found within {trials.cap:g} s, % (95 % CI)",
                *(cell(a, method, "found", percent=True) for a in SEARCH_ARMS),
            ]
        )
        for name in ("mean", "median"):
            rows.append(
                [
                    f"  change of the {name} vs no ball model, % (paired bootstrap 95 % CI)",
                    "",
                    *(cell(a, method, f"search_time_{name}_change") for a in SEARCH_ARMS[1:]),
                ]
            )
    return rows


def print_trials(trials: SearchTrials, stream=None) -> None:
    """Print :func:`trials_table` as a table."""
    from rich.console import Console
    from rich.table import Table

    rows = trials_table(trials)
    table = Table(title="search trials: the same lost-ball scenes for each arm")
    for i, name in enumerate(rows[0]):
        table.add_column(name, justify="left" if i == 0 else "right")
    for row in rows[1:]:
        table.add_row(*row)
    Console(file=stream, highlight=False, width=200).print(table)
