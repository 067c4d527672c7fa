"""The match study's table: its targets and the verdicts printed on them."""

from __future__ import annotations

import io

import pytest

from linescan.evaluation.benchmark import Record
from linescan.evaluation.match import MatchStudy
from linescan.evaluation.match_report import TARGETS, Target, print_match_study
from linescan.play.match import MatchConfig


def test_targets_are_the_projects() -> None:
    assert {name: (t.bound, t.at_least) for name, t in TARGETS.items()} == {
        "scoring_share": (60.0, True),
        "own_goal_share": (5.0, False),
        "goals_vs_truth": (80.0, True),
    }
    assert [str(t) for t in TARGETS.values()] == [
        "target ≥ 60 %",
        "target ≤ 5 %",
        "target ≥ 80 %",
    ]


@pytest.mark.parametrize(
    ("target", "value", "met"),
    [
        (Target(60.0, True, "at least"), 60.0, True),
        (Target(60.0, True, "at least"), 59.9, False),
        (Target(5.0, False, "at most"), 5.0, True),
        (Target(5.0, False, "at most"), 5.1, False),
    ],
)
def test_a_bound_itself_meets_its_target(target: Target, value: float, met: bool) -> None:
    assert target.met(value) is met


def _study(share: float, own: float, goals: dict[str, float]) -> MatchStudy:
    records = [
        Record("m", "scoring_share", "match-percept", 0, share, None, None),
        Record("m", "own_goal_share", "match-percept", 0, own, None, None),
    ]
    records += [Record("m", "goals", f"match-{c}", 0, v, None, None) for c, v in goals.items()]
    return MatchStudy(config=MatchConfig(episodes=4), results=(), records=records)


def _verdicts(study: MatchStudy) -> list[str]:
    out = io.StringIO()
    print_match_study(study, out)
    return out.getvalue().splitlines()[3:]


def test_verdicts_on_the_targets() -> None:
    assert _verdicts(_study(75.0, 0.0, {"percept": 1.6, "truth": 2.0, "fuzzy-v2": 0.5})) == [
        "percept scores in 75 % of episodes (target ≥ 60 %), own goals in 0 % (target ≤ 5 %): met",
        "percept scores 80 % of truth's goals (target ≥ 80 %): met",
        "percept 1.60 goals/episode vs fuzzy-v2 0.50: met",
    ]
    assert _verdicts(_study(50.0, 25.0, {"percept": 0.5, "truth": 2.0, "fuzzy-v2": 0.5})) == [
        "percept scores in 50 % of episodes (target ≥ 60 %), own goals in 25 % (target ≤ 5 %):"
        " MISSED",
        "percept scores 25 % of truth's goals (target ≥ 80 %): MISSED",
        "percept 0.50 goals/episode vs fuzzy-v2 0.50: MISSED",
    ]
