"""The fuzzy expert systems (Figures 8 and 9), checked against simpful and on known scenes."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import oracles
from linescan.errors import InputError
from linescan.labels import Label
from linescan.perception.edges import Regions
from linescan.perception.fuzzy import (
    NO_RULE_LABEL,
    PAPER_MAX,
    RULE_OUTPUTS,
    FuzzyRecogniser,
    defuzzify_strengths,
    rule_strengths,
    sugeno_output,
)
from linescan.perception.membership import (
    fuzzy_and,
    fuzzy_not,
    fuzzy_or,
    left_shoulder,
    right_shoulder,
    small_medium_big,
    triangle,
)
from linescan.perception.registry import make_recogniser
from recogniser_scenes import FLAT_WALL, SCENES, SPLIT_BALL

simpful = pytest.importorskip("simpful")

W, B, G = Label.WALL, Label.BALL, Label.GOAL
FUZZY_METHODS = [f"fuzzy-v{v}{s}" for v in (1, 2, 3) for s in ("", "-argmax")]

#: Figure 8's rules in simpful's syntax (version 1's STDEV BIG is NOT SMALL). simpful's parser
#: rejects a rule that opens with a NOT clause, so version 1's wall rule lists its clauses the
#: other way round and its ball rule is written by De Morgan, exact with min, max and 1 - x.
SIMPFUL_RULES = {
    1: [
        "IF (MEAN IS SMALL) AND (STDEV IS SMALL) THEN (OBJECT IS GOAL)",
        "IF (STDEV IS SMALL) AND (NOT (MEAN IS SMALL)) THEN (OBJECT IS WALL)",
        "IF (NOT ((MEAN IS SMALL) OR (STDEV IS SMALL))) THEN (OBJECT IS BALL)",
    ],
    2: [
        "IF (MEAN IS SMALL) THEN (OBJECT IS GOAL)",
        "IF (MEAN IS BIG) AND (STDEV IS MEDIUM) THEN (OBJECT IS WALL)",
        "IF (MEAN IS MEDIUM) AND (STDEV IS BIG) THEN (OBJECT IS BALL)",
    ],
    3: [
        "IF (MEAN IS SMALL) THEN (OBJECT IS GOAL)",
        "IF (MEAN IS BIG) AND (STDEV IS MEDIUM) THEN (OBJECT IS WALL)",
        "IF (MEAN IS MEDIUM) AND ((STDEV IS BIG) OR (STDEV IS MEDIUM)) THEN (OBJECT IS BALL)",
    ],
}


def _variable(max_value: float) -> object:
    half = max_value / 2
    return simpful.LinguisticVariable(
        [
            simpful.FuzzySet(points=[[0.0, 1.0], [half, 0.0]], term="SMALL"),
            simpful.FuzzySet(points=[[0.0, 0.0], [half, 1.0], [max_value, 0.0]], term="MEDIUM"),
            simpful.FuzzySet(points=[[half, 0.0], [max_value, 1.0]], term="BIG"),
        ],
        universe_of_discourse=[0.0, max_value],
    )


def simpful_system(version: int) -> object:
    """The same zero-order Takagi-Sugeno system, built in simpful (AND min, OR max)."""
    mean_max, std_max = PAPER_MAX[version]
    system = simpful.FuzzySystem(show_banner=False, verbose=False)
    system.add_linguistic_variable("MEAN", _variable(mean_max), verbose=False)
    system.add_linguistic_variable("STDEV", _variable(std_max), verbose=False)
    for label in (W, B, G):
        system.set_crisp_output_value(label.name, float(label), verbose=False)
    system.add_rules(SIMPFUL_RULES[version], verbose=False)
    return system


def simpful_output(system: object, mean: float, std: float) -> float:
    system.set_variable("MEAN", mean, verbose=False)
    system.set_variable("STDEV", std, verbose=False)
    return float(system.Sugeno_inference(["OBJECT"], ignore_warnings=True)["OBJECT"])


@pytest.mark.parametrize("version", [1, 2, 3])
def test_inference_matches_simpful(version: int) -> None:
    rng = np.random.default_rng(version)
    n = 400
    mean = rng.uniform(0.0, 1.0, n)
    std = rng.uniform(0.0, 1.5 * PAPER_MAX[version][1], n)  # beyond Max too
    mean[:20] = np.linspace(0, 1, 20)  # breakpoints and ends exactly
    std[20:40] = np.linspace(0, PAPER_MAX[version][1], 20)
    strengths = rule_strengths(mean, std, version, *PAPER_MAX[version])
    ours = sugeno_output(strengths)
    system = simpful_system(version)
    theirs = np.array([simpful_output(system, m, s) for m, s in zip(mean, std, strict=True)])
    fired = strengths.sum(axis=1) > 0
    assert fired.sum() > 300
    np.testing.assert_allclose(ours[fired], theirs[fired], rtol=0, atol=1e-9)
    assert np.isnan(ours[~fired]).all()


def test_membership_functions() -> None:
    small, medium, big = small_medium_big(np.array([-0.1, 0.0, 0.035, 0.0525, 0.07, 0.2]), 0.07)
    np.testing.assert_allclose(small, [1, 1, 0, 0, 0, 0], atol=1e-12)
    np.testing.assert_allclose(medium, [0, 0, 1, 0.5, 0, 0], atol=1e-12)
    np.testing.assert_allclose(big, [0, 0, 0, 0.5, 1, 1], atol=1e-12)
    x = np.linspace(-1, 2, 301)
    np.testing.assert_allclose(sum(small_medium_big(x, 1.0)), 1.0)  # a Ruspini partition
    assert float(left_shoulder(0.125, 0.0, 0.5)) == 0.75
    assert float(right_shoulder(0.125, 0.0, 0.5)) == 0.25
    assert float(triangle(0.75, 0.0, 0.5, 1.0)) == 0.5
    assert float(fuzzy_and(0.2, np.array([0.1, 0.5]))[1]) == 0.2
    assert float(fuzzy_or(0.2, 0.7)) == 0.7 and float(fuzzy_not(0.25)) == 0.75
    with pytest.raises(InputError):
        triangle(0.5, 0.0, 0.0, 1.0)
    with pytest.raises(InputError):
        small_medium_big(0.5, 0.0)


@settings(max_examples=200, deadline=None)
@given(st.floats(0, 1), st.floats(0, 0.2), st.sampled_from([1, 2, 3]))
def test_strengths_on_unit_interval_and_weighted_in_code_range(mean, std, version) -> None:
    strengths = rule_strengths(np.array([mean]), np.array([std]), version, *PAPER_MAX[version])
    assert ((strengths >= 0) & (strengths <= 1)).all()
    for method in ("weighted", "argmax"):
        assert defuzzify_strengths(strengths, method)[0] in (W, B, G)


def test_defuzzification_rules() -> None:
    assert RULE_OUTPUTS.tolist() == [G, W, B]
    strengths = np.array(
        [
            [0.0, 0.0, 0.0],  # no rule fires
            [0.5, 0.5, 0.0],  # goal and wall equally: average 1 is the ball (the paper's way)
            [0.0, 0.5, 0.5],  # wall and ball equally: 0.5 rounds half up to the ball
            [0.0, 0.6, 0.4],
            [0.2, 0.2, 0.1],  # argmax tie: the first rule in Figure 8's order
        ]
    )
    assert defuzzify_strengths(strengths, "weighted").tolist() == [NO_RULE_LABEL, B, B, W, B]
    assert defuzzify_strengths(strengths, "argmax").tolist() == [NO_RULE_LABEL, G, W, W, G]
    with pytest.raises(InputError, match="defuzzify"):
        defuzzify_strengths(strengths, "centroid")


def test_names_and_paper_defaults() -> None:
    assert [make_recogniser(m).name for m in FUZZY_METHODS] == FUZZY_METHODS
    assert FuzzyRecogniser(version=1).max_values() == (1.0, 0.1)
    assert FuzzyRecogniser(version=3).max_values() == (1.0, 0.07)
    assert FuzzyRecogniser(version=2, std_max=0.05).max_values() == (1.0, 0.05)
    with pytest.raises(InputError, match="version"):
        FuzzyRecogniser(version=4).predict(FLAT_WALL[0])


@pytest.mark.parametrize("method", FUZZY_METHODS)
@pytest.mark.parametrize("scene", list(SCENES))
def test_known_scenes(method: str, scene: str) -> None:
    scanline, truth = SCENES[scene]
    percept = make_recogniser(method).predict(scanline)
    np.testing.assert_array_equal(percept.labels[0], truth)


def test_split_ball_is_one_ball_in_the_percept() -> None:
    percept = make_recogniser("fuzzy-v2").predict(SPLIT_BALL[0])
    assert percept.ball_extent[0].tolist() == [20, 43]
    assert percept.ball_centre[0] == 31.5


def test_version3_takes_a_medium_stdev_region_as_ball() -> None:
    # MEAN medium (0.6) and STDEV medium (0.035): version 2 fires no ball rule, version 3 does.
    mean, std = np.array([0.6]), np.array([0.035])
    v2 = rule_strengths(mean, std, 2, *PAPER_MAX[2])
    v3 = rule_strengths(mean, std, 3, *PAPER_MAX[3])
    assert v2[0, 2] == 0.0 and v3[0, 2] == pytest.approx(0.8)


@pytest.mark.parametrize("version", [1, 2, 3])
@pytest.mark.parametrize("defuzzify", ["weighted", "argmax"])
def test_rule_kernel_equals_the_numpy_oracle(version: int, defuzzify: str) -> None:
    rng = np.random.default_rng(version)
    grid = np.array([0.0, 0.025, 0.035, 0.05, 0.07, 0.1, 0.25, 0.5, 0.75, 1.0])
    mean = np.r_[rng.uniform(0, 1, 5000), np.repeat(grid, grid.size), 1.3]
    std = np.r_[rng.uniform(0, 0.12, 5000), np.tile(grid / 5, grid.size), 0.2]
    regions = Regions(
        frame_start=np.array([0, mean.size]),
        frame=np.zeros(mean.size, dtype=np.int64),
        first=np.zeros(mean.size, dtype=np.int64),
        last=np.zeros(mean.size, dtype=np.int64),
        mean=mean,
        std=std,
        n_rising=np.zeros(1, dtype=np.int64),
        n_falling=np.zeros(1, dtype=np.int64),
    )
    max_values = PAPER_MAX[version]
    strengths = oracles.rule_strengths(mean, std, version, *max_values)
    reference = oracles.defuzzify(strengths, defuzzify)
    for backend in ("auto", "python"):
        recogniser = FuzzyRecogniser(version, defuzzify, backend=backend)
        np.testing.assert_array_equal(recogniser.strengths(regions), strengths)
        np.testing.assert_array_equal(recogniser.label_regions(regions), reference)
