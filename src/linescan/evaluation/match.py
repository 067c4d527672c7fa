"""Matches summarised: each condition's episodes as records with intervals.

:func:`run_match_study` plays a study (:func:`linescan.play.match.play_study`) and summarises
every condition (:func:`summarise_episodes`): shares with Wilson intervals, means with a
bootstrap interval, medians with an order-statistic interval.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from linescan.behaviour import BEHAVIOURS
from linescan.evaluation.benchmark import Record
from linescan.evaluation.stats import (
    bootstrap_mean_interval,
    mean_sd,
    median_with_exact_interval,
    wilson_interval,
)
from linescan.play.match import EpisodeResults, MatchConfig, play_study

__all__ = [
    "MatchStudy",
    "run_match_study",
    "summarise_episodes",
]


@dataclass(frozen=True, eq=False)
class MatchStudy:
    """Every condition's episodes and their summary records.

    Attributes
    ----------
    config : MatchConfig
    results : tuple of EpisodeResults
        One per condition, in :attr:`MatchConfig.condition_list` order.
    records : list of Record
        The summaries (:func:`summarise_episodes`), as the benchmark's JSON records.
    """

    config: MatchConfig
    results: tuple[EpisodeResults, ...]
    records: list[Record]

    def find(self, condition: str, metric: str) -> Record | None:
        """The record of one condition's metric, or None."""
        for record in self.records:
            if record.dataset == f"match-{condition}" and record.metric == metric:
                return record
        return None


def run_match_study(config: MatchConfig | None = None, quiet: bool = False) -> MatchStudy:
    """Play every condition of ``config`` and summarise it.

    Parameters
    ----------
    config : MatchConfig, optional
        Default: 50 episodes of 120 s of the default conditions, 2 worker processes.
    quiet : bool
        No progress bar.
    """
    config = config or MatchConfig()
    results = play_study(config, quiet)
    records = [r for result in results for r in summarise_episodes(result, config.seed)]
    return MatchStudy(config=config, results=results, records=records)


def _finite_or_none(value: float) -> float | None:
    return None if not math.isfinite(value) else value


def summarise_episodes(result: EpisodeResults, seed: int | None = None) -> list[Record]:
    """The summary records of one condition.

    Shares (``scoring_share``, ``own_goal_share``) are percent with Wilson intervals; means
    (``goals``, ``conceded``, ``collisions``, ``stuck_time``, ``search_time``) carry their sd and a
    bootstrap interval of the mean; medians (``first_goal``, ``time_to_ball``, seconds) an
    order-statistic interval (None for an infinite bound: more than half the episodes never
    reached it). ``goals_total`` and ``own_goals_total`` are counts.
    """
    cond = result.condition
    method = cond.method
    dataset = f"match-{cond.name}"
    n = len(result)
    records: list[Record] = []

    def add(
        metric: str, value: float, low: float | None, high: float | None, **more: float
    ) -> None:
        records.append(Record(method, metric, dataset, seed, value, low, high, **more))

    def share(metric: str, hits: np.ndarray) -> None:
        k = int(np.count_nonzero(hits))
        low, high = wilson_interval(k, n)
        add(metric, 100.0 * k / n, 100 * float(low), 100 * float(high), n=n)

    def mean(metric: str, values: np.ndarray) -> None:
        stats = mean_sd(values)
        low, high = bootstrap_mean_interval(values)
        add(metric, stats.mean, low, high, sd=stats.sd, n=stats.n)

    def median(metric: str, values: np.ndarray) -> None:
        centre, low, high = median_with_exact_interval(values)
        value = centre if math.isfinite(centre) else math.nan
        add(metric, value, _finite_or_none(low), _finite_or_none(high), n=n)

    mean("goals", result.goals)
    share("scoring_share", result.goals > 0)
    share("own_goal_share", result.own_goals > 0)
    add("goals_total", float(result.goals.sum()), None, None, n=n)
    add("own_goals_total", float(result.own_goals.sum()), None, None, n=n)
    median("first_goal", result.first_goal)
    if cond.opponent:
        mean("conceded", result.conceded)
    mean("collisions", result.collisions)
    mean("stuck_time", result.stuck_time)
    median("time_to_ball", result.time_to_ball)
    mean("search_time", result.search_time)
    for k, name in enumerate(BEHAVIOURS):
        mean(f"time_in_{name}", 100.0 * result.behaviour_share[:, k])
    return records
