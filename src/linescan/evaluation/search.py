"""Matches with and without a ball model: how long the robot searches, how often it scores.

Three arms play the same episodes (the same platform seed: the same kick-offs, slip and noise)
with the same recogniser; they differ only in what the player keeps of past frames:

* ``no ball model`` — each frame judged alone (condition ``no-model`` of ``linescan match``): the
  behaviours know the ball only while it is in view, and the search turns the same way every
  time, not knowing where the ball went;
* ``ball memory`` — the last sighting kept in the attack frame by odometry
  (:class:`~linescan.modeling.ball.BallMemory`, condition ``percept``): the search turns towards its
  bearing and the approach goes on to where the ball was;
* ``ball track`` — the memory and the ball filter
  (:class:`~linescan.modeling.ball_track.BallTracker`, condition ``track``), whose track tells the
  search on which side the ball left the view.

The search time of an episode is the mean spell of the ball out of the camera's view until it is
in view again (the simulator's truth). The paired change of the ball track against each of the
other arms is ``100 · mean(track − other) / mean(other)`` over the episodes with a spell in both,
with the normal interval of the paired differences on the same scale.

Free-play spells are over different situations in each arm. The *search trials*
(:func:`run_search_trials`, played by :mod:`linescan.play.search`) put every arm in the same
ones instead: a seeded scene with the ball
in view, a few frames for the player to take it in, then a scripted turn away from it (or the
ball rolled out of view); from the first frame with the ball out of view the player searches on
its own percepts, and the trial's search time runs until the ball is in view again (the
simulator's truth), capped. The arms play the same scenes with the same platform seed, paired
trial by trial, on the shipped recogniser and on the true labels.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from linescan.behaviour import BEHAVIOURS, DEFAULT_BEHAVIOUR, BehaviourConfig
from linescan.errors import InputError
from linescan.evaluation.benchmark import Record
from linescan.evaluation.stats import (
    mean_sd,
    paired_change_bootstrap,
    paired_change_normal,
    wilson_interval,
)
from linescan.limits import LIMITS
from linescan.modeling.ball_track import DEFAULT_BALL_TRACK, BallTrackConfig
from linescan.perception.registry import resolve_method
from linescan.play.match import (
    TRUTH,
    EpisodeResults,
    conditions_for,
    fitted_recogniser,
    play_matches,
)
from linescan.play.search import (
    DEFAULT_SEARCH_TRIALS,
    SearchTrialConfig,
    TrialResults,
    TrialScenes,
    play_search_trials,
    trial_scenes,
)
from linescan.validation import as_count, as_number, as_seed

__all__ = [
    "SEARCH_ARMS",
    "SEARCH_CHANGES",
    "SEARCH_MEASURES",
    "TRIAL_ARMS",
    "TRIAL_METHODS",
    "SearchComparison",
    "SearchTrials",
    "compare_search",
    "print_search",
    "print_trials",
    "run_search_trials",
    "search_table",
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
    n_matches = as_count(n_matches, "n_matches", minimum=1, maximum=LIMITS.max_episodes)
    duration = as_number(duration, "duration", minimum=0.0, strict=True)
    seed = as_seed(seed)
    if not isinstance(ball_track, BallTrackConfig):
        raise InputError(f"ball_track must be a BallTrackConfig; got {type(ball_track).__name__}")
    conditions = conditions_for(resolve_method(method))
    arms = {arm: conditions[name] for arm, name in TRIAL_ARMS.items()}
    recogniser = fitted_recogniser(conditions["percept"].method)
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
    records = _search_records(comparison, seed, n_matches)
    return SearchComparison(**comparison, records=records)


def _search_records(
    comparison: dict[str, dict[str, np.ndarray]], seed: int, n_matches: int
) -> list[Record]:
    """The records of :func:`compare_search`: each arm's measures, time to ball and goals, then
    the ball track's paired changes against the other arms."""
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
            change, low, high, n = paired_change_normal(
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
    return records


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
    from linescan.evaluation.report import print_rows

    n = len(next(iter(comparison.goals.values())))
    title = f"matches with and without a ball model ({n} paired episodes)"
    print_rows(search_table(comparison), title, stream)


# --- Search trials: the same lost-ball scenes for every arm ------------------------------------

#: The recognisers the trials run by default: the shipped one, and the true labels (to tell the
#: model's share of the search from recognition's).
TRIAL_METHODS = ("best", TRUTH)

#: The arms, as :data:`SEARCH_ARMS` names them, and the match conditions that play them.
TRIAL_ARMS = dict(zip(SEARCH_ARMS, ("no-model", "percept", "track"), strict=True))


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
    n_trials = as_count(n_trials, "n_trials", minimum=1, maximum=LIMITS.max_episodes)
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
        conditions = conditions_for(method)
        recogniser = fitted_recogniser(method)
        for arm, name in TRIAL_ARMS.items():
            condition = conditions[name]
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
                change = paired_change_bootstrap(times[arm], times[SEARCH_ARMS[0]], statistic)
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
    from linescan.evaluation.report import print_rows

    title = "search trials: the same lost-ball scenes for each arm"
    print_rows(trials_table(trials), title, stream)
