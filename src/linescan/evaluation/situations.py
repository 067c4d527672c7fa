"""Situation trials summarised: per kind, the share of trials that score within the cap.

:func:`run_situations` plays the same seeded scenes
(:func:`linescan.play.situations.situation_scenes`: the ball against a side wall, in a
corner, in the goal mouth off-centre, in the open) with the behaviours on each condition's
percept, and :func:`situations_table` lists per kind and
condition the share that scored within the cap and the share of own goals, each with its 95 %
Wilson interval (:func:`linescan.evaluation.stats.wilson_interval`).
"""

from __future__ import annotations

from dataclasses import dataclass

from linescan.behaviour import DEFAULT_BEHAVIOUR, BehaviourConfig
from linescan.errors import InputError
from linescan.evaluation.benchmark import Record
from linescan.evaluation.stats import wilson_interval
from linescan.limits import LIMITS
from linescan.perception.registry import resolve_method
from linescan.play.match import TRUTH, conditions_for, fitted_recogniser
from linescan.play.situations import (
    DEFAULT_SITUATIONS,
    SITUATION_KINDS,
    SituationConfig,
    SituationResults,
    play_situations,
    situation_scenes,
)
from linescan.progress import Progress
from linescan.validation import as_count, as_seed

__all__ = [
    "SITUATION_METHODS",
    "SituationStudy",
    "print_situations",
    "run_situations",
    "situations_table",
]

#: The conditions the trials are played with: the best recogniser, the true labels, the paper's.
SITUATION_METHODS = ("best", TRUTH, "fuzzy-v2")


@dataclass(frozen=True)
class SituationStudy:
    """Every condition's situation trials.

    Attributes
    ----------
    results : dict of str to SituationResults
        By method (``best`` resolved to its recogniser's name).
    cap : float
        Seconds a trial had to score.
    records : list of Record
        ``dataset`` ``"situations:KIND"``, ``method`` the method: ``scored`` and ``own_goal``,
        percent of the ``n`` trials with their 95 % Wilson interval.
    """

    results: dict[str, SituationResults]
    cap: float
    records: list[Record]


def run_situations(
    n_per_kind: int,
    seed: int = 11,
    methods: tuple[str, ...] = SITUATION_METHODS,
    config: SituationConfig = DEFAULT_SITUATIONS,
    behaviour: BehaviourConfig = DEFAULT_BEHAVIOUR,
    quiet: bool = False,
) -> SituationStudy:
    """Play ``n_per_kind`` seeded scenes of every kind with each method's player.

    Parameters
    ----------
    n_per_kind : int
        Scenes per kind (at most ``LIMITS.max_episodes``).
    seed : int
        Seed of the scenes and of the platform's slip and noise (shared by the methods).
    methods : tuple of str
        Recognisers (``best`` resolves through the registry; ``truth``: the true labels).
    config : SituationConfig
    behaviour : BehaviourConfig
    quiet : bool
        No progress bar.

    Returns
    -------
    SituationStudy
    """
    n = as_count(n_per_kind, "n_per_kind", minimum=1, maximum=LIMITS.max_episodes)
    seed = as_seed(seed)
    if not isinstance(config, SituationConfig):
        raise InputError(f"config must be a SituationConfig; got {type(config).__name__}")
    if isinstance(methods, str) or not methods:
        raise InputError(f"methods must be a non-empty tuple of names; got {methods!r}")
    scenes = situation_scenes(n, seed, config=config)
    names = [method if method == TRUTH else resolve_method(method) for method in methods]
    results: dict[str, SituationResults] = {}
    with Progress(quiet=quiet) as progress:
        bar = progress.add_task("situation trials (a batch per condition)", total=len(names))
        for name in names:
            condition = conditions_for(name)["truth" if name == TRUTH else "percept"]
            results[name], _ = play_situations(
                condition,
                scenes,
                seed,
                recogniser=fitted_recogniser(name),
                config=config,
                behaviour=behaviour,
            )
            progress.advance(bar)
    records = [
        record for name, result in results.items() for record in _records(name, result, seed)
    ]
    return SituationStudy(results=results, cap=config.cap, records=records)


def _records(method: str, result: SituationResults, seed: int) -> list[Record]:
    records = []
    for code, kind in enumerate(SITUATION_KINDS):
        rows = result.kind == code
        n = int(rows.sum())
        if n == 0:
            continue
        for metric, hits in (("scored", result.scored), ("own_goal", result.own_goal)):
            k = int(hits[rows].sum())
            low, high = wilson_interval(k, n)
            records.append(
                Record(
                    method,
                    metric,
                    f"situations:{kind}",
                    seed,
                    100.0 * k / n,
                    100.0 * float(low),
                    100.0 * float(high),
                    n=n,
                )
            )
    return records


def situations_table(study: SituationStudy) -> list[list[str]]:
    """Rows: a header, then per kind each method's scored and own-goal shares (95 % CI)."""
    methods = list(study.results)

    def cell(method: str, kind: str, metric: str) -> str:
        record = next(
            (
                r
                for r in study.records
                if r.method == method and r.metric == metric and r.dataset == f"situations:{kind}"
            ),
            None,
        )
        if record is None:
            return "–"
        k = round(record.value * record.n / 100.0)
        return f"{k}/{record.n} = {record.value:.0f} % [{record.low:.0f}, {record.high:.0f}]"

    header = ["kind", *(f"{m}: scored in {study.cap:g} s" for m in methods), "own goals"]
    rows = [header]
    for kind in SITUATION_KINDS:
        if not any(r.dataset == f"situations:{kind}" for r in study.records):
            continue
        own = ", ".join(
            f"{m} {round(r.value * r.n / 100.0)}"
            for m in methods
            for r in study.records
            if r.method == m and r.metric == "own_goal" and r.dataset == f"situations:{kind}"
        )
        rows.append([kind, *(cell(m, kind, "scored") for m in methods), own])
    return rows


def print_situations(study: SituationStudy, stream=None) -> None:
    """Print :func:`situations_table`."""
    from linescan.evaluation.report import print_rows

    title = "situation trials: the same seeded scenes for each condition"
    print_rows(situations_table(study), title, stream)
