"""Reports of a match study: the table, and the verdicts on the project's targets for it.

The targets (:data:`TARGETS`) are the match study's own: what ``linescan match`` is judged
against. Its JSON records are written by :func:`linescan.evaluation.report.write_json`, its
drawing by :func:`linescan.figures.match_study.plot_match_study`.
"""

from __future__ import annotations

import math
import sys
from dataclasses import dataclass
from typing import TextIO

from linescan.evaluation.match import MatchStudy
from linescan.play.match import EpisodeResults

__all__ = ["TARGETS", "Target", "format_episode", "print_match_study"]


@dataclass(frozen=True)
class Target:
    """One target of the match study: a bound on one of its figures.

    Attributes
    ----------
    bound : float
        The bound, in percent.
    at_least : bool
        True: the figure must reach the bound (≥); False: it must not exceed it (≤).
    what : str
        The figure, and the records of :func:`~linescan.evaluation.match.summarise_episodes`
        it is read from.
    """

    bound: float
    at_least: bool
    what: str

    def __str__(self) -> str:
        """The target as the verdicts print it, e.g. ``target ≥ 60 %``."""
        return f"target {'≥' if self.at_least else '≤'} {self.bound:.0f} %"

    def met(self, value: float) -> bool:
        """Whether ``value`` meets the target (the bound itself does)."""
        return value >= self.bound if self.at_least else value <= self.bound


#: The targets ``linescan match`` prints its verdicts on, by name; condition percept plays on the
#: best recogniser's percept, truth on the true labels. Besides these, percept must score more
#: goals per episode than fuzzy-v2.
TARGETS = {
    "scoring_share": Target(60.0, True, "percept's episodes with a goal, % (scoring_share)"),
    "own_goal_share": Target(5.0, False, "percept's episodes with an own goal, % (own_goal_share)"),
    "goals_vs_truth": Target(80.0, True, "percept's goals per episode, % of truth's (goals)"),
}


def _num(value: float | None, digits: int = 1) -> str:
    if value is None or (isinstance(value, float) and not math.isfinite(value)):
        return "–"
    return f"{value:.{digits}f}"


def _interval(low: float | None, high: float | None, digits: int = 1) -> str:
    hi = "∞" if high is None else _num(high, digits)
    lo = "–" if low is None else _num(low, digits)
    return f"[{lo}, {hi}]"


def _row(study: MatchStudy, name: str) -> list[str]:
    def rec(metric: str):
        return study.find(name, metric)

    goals, share, own = rec("goals"), rec("scoring_share"), rec("own_goal_share")
    first, coll, stuck = rec("first_goal"), rec("collisions"), rec("stuck_time")
    ball, search = rec("time_to_ball"), rec("search_time")
    return [
        f"{_num(goals.value, 2)} {_interval(goals.low, goals.high, 2)}",
        f"{_num(share.value, 0)} {_interval(share.low, share.high, 0)}",
        f"{_num(own.value, 0)} {_interval(own.low, own.high, 0)}",
        f"{_num(first.value)} {_interval(first.low, first.high)}",
        f"{_num(coll.value)} ± {_num(coll.sd)}",
        f"{_num(stuck.value)} ± {_num(stuck.sd)}",
        f"{_num(ball.value)} {_interval(ball.low, ball.high)}",
        f"{_num(search.value)} ± {_num(search.sd)}",
    ]


HEADERS = (
    "condition",
    "goals/episode [95% CI]",
    "scoring % [Wilson]",
    "own-goal % [Wilson]",
    "1st goal s, median [CI]",
    "collisions",
    "stuck s",
    "to ball s, median [CI]",
    "search s",
)


def _targets(study: MatchStudy) -> list[str]:
    lines = []
    a, b, c = (study.find(n, "goals") for n in ("percept", "truth", "fuzzy-v2"))
    share, own = study.find("percept", "scoring_share"), study.find("percept", "own_goal_share")
    if share is not None and own is not None:
        scoring, own_goals = TARGETS["scoring_share"], TARGETS["own_goal_share"]
        met = scoring.met(share.value) and own_goals.met(own.value)
        lines.append(
            f"percept scores in {share.value:.0f} % of episodes ({scoring}),"
            f" own goals in {own.value:.0f} % ({own_goals}):"
            f" {'met' if met else 'MISSED'}"
        )
    if a is not None and b is not None and b.value > 0:
        ratio, target = 100.0 * a.value / b.value, TARGETS["goals_vs_truth"]
        lines.append(
            f"percept scores {ratio:.0f} % of truth's goals ({target}):"
            f" {'met' if target.met(ratio) else 'MISSED'}"
        )
    if a is not None and c is not None:
        met = a.value > c.value
        lines.append(
            f"percept {a.value:.2f} goals/episode vs fuzzy-v2 {c.value:.2f}:"
            f" {'met' if met else 'MISSED'}"
        )
    return lines


def print_match_study(study: MatchStudy, stream: TextIO | None = None) -> None:
    """Print the table of every condition and the targets' verdicts."""
    stream = stream or sys.stdout
    config = study.config
    rows = [HEADERS]
    for result in study.results:
        cond = result.condition
        rows.append((f"({cond.name}) {cond.title}", *_row(study, cond.name)))
    widths = [max(len(r[i]) for r in rows) for i in range(len(HEADERS))]
    print(
        f"{config.episodes} episodes of {config.duration:g} s per condition, seed {config.seed},"
        f" {config.kickoff} kick-offs; intervals 95 %",
        file=stream,
    )
    for i, row in enumerate(rows):
        print("  ".join(cell.ljust(w) for cell, w in zip(row, widths, strict=True)), file=stream)
        if i == 0:
            print("  ".join("-" * w for w in widths), file=stream)
    for line in _targets(study):
        print(line, file=stream)


def format_episode(result: EpisodeResults, episode: int = 0) -> str:
    """One episode as ``linescan play`` prints it."""
    first = result.first_goal[episode]
    lines = [
        f"goals {int(result.goals[episode])}",
        f"own goals {int(result.own_goals[episode])}",
        "time to first goal " + ("none" if not math.isfinite(first) else f"{first:.2f} s"),
        f"collisions {int(result.collisions[episode])}",
    ]
    if result.condition.opponent:
        lines.insert(1, f"conceded {int(result.conceded[episode])}")
    return "\n".join(lines)
