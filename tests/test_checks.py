"""The declared checks of :mod:`linescan.validation`: each kind, its message, and the configs
that declare them beside their fields."""

from __future__ import annotations

import math
from dataclasses import dataclass

import pytest

from linescan.errors import InputError
from linescan.validation import (
    Count,
    Instance,
    Interval,
    Number,
    OneOf,
    Seed,
    check_fields,
    checked,
)


@dataclass(frozen=True)
class Tunables:
    rate: float = checked(1.5, Number(0.0, above=True))
    share: float = checked(0.5, Number(0.0, 1.0, meaning="a share"))
    frames: int = checked(3, Count(2, maximum=10))
    seed: int = checked(0, Seed())
    mode: str = checked("rules", OneOf(("rules", "random")))
    pair: tuple[float, float] = checked((0.1, 0.2), Interval(0.0, 1.0))
    free_pair: tuple[float, float] = checked((0.3, 0.1), Interval(0.0, ordered=False))
    open_pair: tuple[float, float] = checked((0.1, 0.2), Interval(0.0, above=True, strict=True))
    inner: object = checked(None, Instance(type(None)))
    unchecked: object = "anything"

    def __post_init__(self) -> None:
        check_fields(self)


def test_the_defaults_pass():
    assert Tunables().rate == 1.5


@pytest.mark.parametrize(
    ("change", "message"),
    [
        ({"rate": 0.0}, "Tunables.rate must be > 0.0; got 0.0"),
        ({"rate": True}, "Tunables.rate must be a number; got True"),
        ({"rate": math.inf}, "Tunables.rate must be finite; got inf"),
        ({"share": -0.5}, "Tunables.share must be >= 0.0; got -0.5"),
        ({"share": 1.5}, "Tunables.share must be <= 1.0 (a share); got 1.5"),
        ({"frames": 1}, "Tunables.frames must be an integer ≥ 2; got 1"),
        ({"frames": 11}, "Tunables.frames must be at most 10 (linescan.limits.LIMITS); got 11"),
        ({"seed": -1}, "Tunables.seed must be an integer in 0.."),
        ({"mode": "sideways"}, "Tunables.mode must be one of rules, random; got 'sideways'"),
        ({"pair": (0.2,)}, "Tunables.pair must be a pair of numbers; got (0.2,)"),
        (
            {"pair": (0.3, 0.2)},
            "Tunables.pair must be (low, high) with low <= high; got (0.3, 0.2)",
        ),
        ({"pair": (0.3, 2.0)}, "Tunables.pair must lie in [0.0, 1.0]; got (0.3, 2.0)"),
        ({"pair": (-0.1, 0.2)}, "Tunables.pair must be >= 0.0; got -0.1"),
        ({"open_pair": (0.0, 0.2)}, "Tunables.open_pair must be > 0.0; got 0.0"),
        (
            {"open_pair": (0.2, 0.2)},
            "Tunables.open_pair must be (low, high) with low < high; got (0.2, 0.2)",
        ),
        ({"inner": 3}, "Tunables.inner must be a NoneType; got int"),
    ],
)
def test_each_check_names_the_field_and_the_value(change, message):
    with pytest.raises(InputError) as caught:
        Tunables(**change)
    assert str(caught.value).startswith(message)


def test_an_unordered_pair_and_an_unchecked_field_pass():
    assert Tunables(free_pair=(0.9, 0.1), unchecked=object()).free_pair == (0.9, 0.1)


def test_a_closed_interval_takes_its_bounds_and_an_open_one_values_inside():
    assert Tunables(pair=(0.0, 0.0), open_pair=(1e-9, 2e-9)).pair == (0.0, 0.0)


def test_the_first_failing_field_in_declaration_order_is_named():
    with pytest.raises(InputError, match=r"^Tunables\.rate "):
        Tunables(rate=-1.0, share=9.0)


def test_configs_declare_their_checks_beside_their_fields():
    from dataclasses import fields

    from linescan.behaviour.config import BehaviourConfig
    from linescan.perception.pixelnet.splice import SpliceSpec
    from linescan.play.episodes import EpisodeSpec
    from linescan.play.match import MatchConfig
    from linescan.play.search import SearchTrialConfig

    for config in (BehaviourConfig, EpisodeSpec, SearchTrialConfig, SpliceSpec):
        assert all("check" in item.metadata for item in fields(config)), config
    declared = {item.name for item in fields(MatchConfig) if item.metadata.get("check")}
    assert declared == {
        "episodes",
        "duration",
        "seed",
        "kickoff",
        "camera_seed",
        "chunk",
        "workers",
        "behaviour",
    }
