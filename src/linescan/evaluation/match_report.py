"""Reports of a match study: the table with the targets, JSON records, a PNG plot."""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path
from typing import TextIO

import numpy as np

from linescan.evaluation.match import MatchStudy
from linescan.files import atomic_write
from linescan.play.match import EpisodeResults

__all__ = ["TARGETS", "format_episode", "plot_match_study", "print_match_study", "write_match_json"]

#: The targets of the match study: percept scores in this share of episodes (percent) ...
TARGET_SCORING_SHARE = 60.0
#: ... with own goals in at most this share (percent) ...
TARGET_OWN_GOAL_SHARE = 5.0
#: ... and at least this share of truth's goals (percent); percept must outscore fuzzy-v2.
TARGET_GOALS_VS_TRUTH = 80.0

TARGETS = (TARGET_SCORING_SHARE, TARGET_OWN_GOAL_SHARE, TARGET_GOALS_VS_TRUTH)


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
        met = share.value >= TARGET_SCORING_SHARE and own.value <= TARGET_OWN_GOAL_SHARE
        lines.append(
            f"percept scores in {share.value:.0f} % of episodes"
            f" (target ≥ {TARGET_SCORING_SHARE:.0f} %),"
            f" own goals in {own.value:.0f} % (target ≤ {TARGET_OWN_GOAL_SHARE:.0f} %):"
            f" {'met' if met else 'MISSED'}"
        )
    if a is not None and b is not None and b.value > 0:
        ratio = 100.0 * a.value / b.value
        met = ratio >= TARGET_GOALS_VS_TRUTH
        lines.append(
            f"percept scores {ratio:.0f} % of truth's goals"
            f" (target ≥ {TARGET_GOALS_VS_TRUTH:.0f} %):"
            f" {'met' if met else 'MISSED'}"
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


def write_match_json(study: MatchStudy, path: str | Path) -> None:
    """Write every record as a JSON list of objects (written whole, or not at all)."""
    text = json.dumps([r.to_dict() for r in study.records], indent=1)
    with atomic_write(path, "w") as handle:
        handle.write(text + "\n")


def plot_match_study(study: MatchStudy, path: str | Path) -> None:
    """Goals per episode and scoring share per condition, and the time to the first goal."""
    from linescan.figures.scene import pyplot

    plt = pyplot()
    fig, (left, right) = plt.subplots(1, 2, figsize=(11.0, 4.2))
    names = [f"({r.condition.name}) {r.condition.title}" for r in study.results]
    x = np.arange(len(names))
    goals = [study.find(r.condition.name, "goals") for r in study.results]
    shares = [study.find(r.condition.name, "scoring_share") for r in study.results]
    values = np.array([g.value for g in goals])
    err = np.array([[g.value - g.low, g.high - g.value] for g in goals]).T
    left.bar(x - 0.2, values, 0.4, yerr=err, color="#2060c0", capsize=3, label="goals / episode")
    left.set_ylabel("goals per episode (mean, 95 % bootstrap CI)")
    twin = left.twinx()
    share_values = np.array([s.value for s in shares])
    share_err = np.array([[s.value - s.low, s.high - s.value] for s in shares]).T
    twin.bar(x + 0.2, share_values, 0.4, yerr=share_err, color="#f2c200", capsize=3)
    twin.set_ylabel("episodes with a goal, % (Wilson 95 %)")
    twin.set_ylim(0, 100)
    left.set_xticks(x, names, rotation=15, fontsize=8)
    left.set_title("goals per episode (blue) and scoring share (yellow)")
    duration = study.config.duration
    for name, result in zip(names, study.results, strict=True):
        times = np.sort(np.where(np.isnan(result.first_goal), np.inf, result.first_goal))
        shown = np.concatenate([[0.0], times[np.isfinite(times)], [duration]])
        reached = np.concatenate([[0.0], np.arange(1, np.isfinite(times).sum() + 1), [np.nan]])
        reached[-1] = reached[-2]
        right.step(shown, 100.0 * reached / len(result), where="post", label=name)
    right.set_xlim(0, duration)
    right.set_ylim(0, 100)
    right.set_xlabel("simulated time (s)")
    right.set_ylabel("episodes with a goal by then, %")
    right.set_title("time to the first goal")
    right.legend(fontsize=8, loc="lower right")
    fig.tight_layout()
    with atomic_write(path, "wb") as handle:
        fig.savefig(handle, format="png", dpi=110)
    plt.close(fig)
