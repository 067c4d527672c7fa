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
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from linescan.behaviour import BEHAVIOURS
from linescan.errors import InputError
from linescan.evaluation.benchmark import Record
from linescan.evaluation.match import EpisodeResults, _conditions, fitted_recogniser, play_matches
from linescan.evaluation.stats import mean_sd, paired_loss
from linescan.modeling.ball_track import DEFAULT_BALL_TRACK, BallTrackConfig
from linescan.perception.registry import resolve_method
from linescan.validation import as_count, as_number, as_seed

__all__ = [
    "SEARCH_ARMS",
    "SEARCH_CHANGES",
    "SEARCH_MEASURES",
    "SearchComparison",
    "compare_search",
    "print_search",
    "search_table",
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
