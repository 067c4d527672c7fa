"""The match study as a PNG (``linescan match --png``): goals per episode and scoring share per
condition, and the share of episodes with a goal over time."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from linescan.evaluation.match import MatchStudy
from linescan.figures.scene import pyplot, save_png

__all__ = ["plot_match_study"]


def plot_match_study(study: MatchStudy, path: str | Path) -> None:
    """Goals per episode and scoring share per condition, and the time to the first goal.

    Parameters
    ----------
    study : MatchStudy
        What :func:`~linescan.evaluation.match.run_match_study` returned.
    path : str or pathlib.Path
        The PNG to write (whole, or not at all).
    """
    plt = pyplot()
    fig, (left, right) = plt.subplots(1, 2, figsize=(11.0, 4.2))
    try:
        names = [f"({r.condition.name}) {r.condition.title}" for r in study.results]
        _draw_goals(left, study, names)
        _draw_first_goals(right, study, names)
        fig.tight_layout()
        save_png(fig, path)
    finally:
        plt.close(fig)


def _draw_goals(left, study: MatchStudy, names: list[str]) -> None:
    """Bars of goals per episode (left axis) and of the scoring share (right axis)."""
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


def _draw_first_goals(right, study: MatchStudy, names: list[str]) -> None:
    """The share of episodes with a goal by each time, a step line per condition."""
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
