"""A tournament summarised: per pairing, wins, draws and losses and the goal difference.

:func:`run_tournament` plays a tournament (:func:`linescan.play.tournament.play_tournament`) and
summarises every pairing (:func:`summarise_pairing`) as the benchmark's JSON records;
:func:`print_tournament` prints the table and the verdicts on the targets (:data:`TARGETS`).

Per pairing of controller A against B, over its E episodes: A's wins, draws and losses (more,
as many, fewer goals counted for A's team than for B's; an own goal counts for the other team),
the goals, and the goal difference per episode (A's goals − B's) with a 95 % percentile
bootstrap interval (:func:`~linescan.evaluation.stats.bootstrap_mean_interval`). The interval
resamples kick-offs, not episodes: the two episodes of a kick-off (one with A as team 0, one
with A as team 1) are paired, so their mean is the unit resampled. Own goals: the share of the
episodes in which each controller put the ball into its own goal, with its Wilson interval.
"""

from __future__ import annotations

import sys
from dataclasses import dataclass
from typing import TextIO

import numpy as np

from linescan.evaluation.benchmark import Record
from linescan.evaluation.stats import bootstrap_mean_interval, wilson_interval
from linescan.play.controllers import CONTROLLERS
from linescan.play.tournament import PairingResults, TournamentConfig, play_tournament

__all__ = [
    "HEADERS",
    "TARGETS",
    "TournamentStudy",
    "print_tournament",
    "run_tournament",
    "summarise_pairing",
]

#: The dataset field of a pairing's records: ``tournament:A-v-B``.
_DATASET = "tournament:{a}-v-{b}"

#: The targets the verdicts are printed on: the behaviours on ``best`` beat the naive chaser
#: (the goal difference's interval lies above 0), and a controller of the behaviours puts the
#: ball into its own goal in at most 3 % of its 1 v 1 episodes.
TARGETS = {
    "beats_chaser": ("behaviours-best", "chaser", 0.0),
    "own_goal_share": 3.0,
}

#: The table's columns.
HEADERS = (
    "A v B",
    "episodes",
    "A wins",
    "draws",
    "B wins",
    "goals A–B",
    "goal diff./episode [95 % CI]",
    "own goals A % [Wilson]",
    "own goals B % [Wilson]",
)


@dataclass(frozen=True, eq=False)
class TournamentStudy:
    """Every pairing's episodes and their summary records.

    Attributes
    ----------
    config : TournamentConfig
    results : tuple of PairingResults
        One per pairing, in :attr:`TournamentConfig.pairings` order.
    records : list of Record
        The summaries (:func:`summarise_pairing`), as the benchmark's JSON records.
    """

    config: TournamentConfig
    results: tuple[PairingResults, ...]
    records: list[Record]

    def find(self, a: str, b: str, metric: str) -> Record | None:
        """The record of one pairing's metric, or None."""
        dataset = _DATASET.format(a=a, b=b)
        for record in self.records:
            if record.dataset == dataset and record.metric == metric:
                return record
        return None


def run_tournament(config: TournamentConfig | None = None, quiet: bool = False) -> TournamentStudy:
    """Play every pairing of ``config`` and summarise it.

    Parameters
    ----------
    config : TournamentConfig, optional
        Default: the default players, 50 episodes of 120 s per pairing, 2 worker processes.
    quiet : bool
        No progress bar.
    """
    config = config or TournamentConfig()
    results = play_tournament(config, quiet)
    records = [r for result in results for r in summarise_pairing(result, config.seed)]
    return TournamentStudy(config=config, results=results, records=records)


def summarise_pairing(result: PairingResults, seed: int | None = None) -> list[Record]:
    """The summary records of one pairing (``method`` is A, ``dataset`` ``tournament:A-v-B``).

    Counts: ``wins``, ``draws``, ``losses`` (A's), ``goals_total`` (A's team's),
    ``conceded_total`` (B's team's). ``goal_difference``: mean A − B per episode with its
    bootstrap interval over the kick-offs (``n`` the kick-offs). ``own_goal_share`` and
    ``opponent_own_goal_share``: percent of the episodes in which A (B) scored an own goal,
    with Wilson intervals.
    """
    dataset = _DATASET.format(a=result.a, b=result.b)
    n = len(result)
    records: list[Record] = []

    def add(metric: str, value: float, low: float | None, high: float | None, **more) -> None:
        records.append(Record(result.a, metric, dataset, seed, value, low, high, **more))

    def count(metric: str, value: int) -> None:
        add(metric, float(value), None, None, n=n)

    def share(metric: str, hits: np.ndarray) -> None:
        k = int(np.count_nonzero(hits))
        low, high = wilson_interval(k, n)
        add(metric, 100.0 * k / n, 100 * float(low), 100 * float(high), n=n)

    difference = (result.goals_a - result.goals_b).astype(float)
    # The two episodes of a kick-off (A as team 0, A as team 1) are one paired unit.
    per_kickoff = np.bincount(result.kickoff, weights=difference) / np.bincount(result.kickoff)
    low, high = bootstrap_mean_interval(per_kickoff)
    count("wins", int(np.count_nonzero(difference > 0)))
    count("draws", int(np.count_nonzero(difference == 0)))
    count("losses", int(np.count_nonzero(difference < 0)))
    count("goals_total", int(result.goals_a.sum()))
    count("conceded_total", int(result.goals_b.sum()))
    add("goal_difference", float(difference.mean()), low, high, n=int(per_kickoff.size))
    share("own_goal_share", result.own_goals_a > 0)
    share("opponent_own_goal_share", result.own_goals_b > 0)
    return records


def _cell(record: Record | None, digits: int = 2) -> str:
    if record is None:
        return "–"
    return f"{record.value:.{digits}f} [{record.low:.{digits}f}, {record.high:.{digits}f}]"


def _row(study: TournamentStudy, a: str, b: str) -> tuple[str, ...]:
    def value(metric: str) -> int:
        record = study.find(a, b, metric)
        return 0 if record is None else int(record.value)

    return (
        f"{a} v {b}",
        str(len(study.results[study.config.pairings.index((a, b))])),
        str(value("wins")),
        str(value("draws")),
        str(value("losses")),
        f"{value('goals_total')}–{value('conceded_total')}",
        _cell(study.find(a, b, "goal_difference")),
        _cell(study.find(a, b, "own_goal_share"), 0),
        _cell(study.find(a, b, "opponent_own_goal_share"), 0),
    )


def _verdicts(study: TournamentStudy) -> list[str]:
    """The lines on the targets that this tournament's pairings can judge."""
    lines = []
    a, b, bound = TARGETS["beats_chaser"]
    for first, second, sign in ((a, b, 1.0), (b, a, -1.0)):
        record = study.find(first, second, "goal_difference")
        if record is not None:
            low = min(sign * record.low, sign * record.high)
            verdict = "met" if low > bound else f"missed (the interval reaches {low:+.2f})"
            lines.append(f"{a} beats {b}, goal difference's 95 % interval above 0: {verdict}")
    limit = TARGETS["own_goal_share"]
    for result in study.results:
        sides = (
            (result.a, result.b, "own_goal_share"),
            (result.b, result.a, "opponent_own_goal_share"),
        )
        for name, other, metric in sides:
            record = study.find(result.a, result.b, metric)
            if not name.startswith("behaviours") or record is None:
                continue
            over = record.value - limit
            points = f"{over:.0f}"
            verdict = (
                "met" if over <= 0 else f"missed by {points} point{'' if points == '1' else 's'}"
            )
            lines.append(
                f"{name} own goals against {other}: {record.value:.0f} % of episodes"
                f" (target ≤ {limit:.0f} %): {verdict}"
            )
    return lines


def print_tournament(study: TournamentStudy, stream: TextIO | None = None) -> None:
    """Print the table of every pairing and the verdicts on the targets."""
    stream = stream or sys.stdout
    config = study.config
    rows = [HEADERS, *(_row(study, a, b) for a, b in config.pairings)]
    widths = [max(len(r[i]) for r in rows) for i in range(len(HEADERS))]
    print(
        f"{config.episodes} episodes of {config.duration:g} s per pairing"
        f" ({config.episodes // 2} {config.kickoff} kick-offs, each with either controller as"
        f" team 0), seed {config.seed}; intervals 95 %",
        file=stream,
    )
    for name in config.players:
        print(f"  {name}: {CONTROLLERS[name].title}", file=stream)
    for i, row in enumerate(rows):
        line = "  ".join(cell.ljust(w) for cell, w in zip(row, widths, strict=True))
        print(line.rstrip(), file=stream)
        if i == 0:
            print("  ".join("-" * w for w in widths), file=stream)
    for line in _verdicts(study):
        print(line, file=stream)
