"""The threshold methods (Figures 6 and 7) on hand-made scanlines and their rules one by one."""

from __future__ import annotations

import numpy as np
import pytest

from linescan.errors import InputError
from linescan.labels import Label
from linescan.perception.edges import find_regions
from linescan.perception.registry import make_recogniser
from linescan.perception.threshold import (
    DEFAULT_STD_SCALE,
    ThresholdRecogniser,
    ThresholdStdRecogniser,
    label_regions_threshold,
)
from linescan.validation import as_scanlines
from recogniser_scenes import BALL_BEFORE_WALL, FLAT_WALL, SCENES, SPLIT_BALL, scene

W, B, G = Label.WALL, Label.BALL, Label.GOAL
METHODS = ("threshold", "threshold-std")


def test_defaults_are_the_papers() -> None:
    assert ThresholdRecogniser().get_params()["threshold1"] == 0.4
    assert ThresholdRecogniser().get_params()["threshold2"] == 0.7
    params = ThresholdStdRecogniser().get_params()
    assert (params["threshold1"], params["std_threshold"]) == (0.4, 0.3)
    assert params["std_scale"] == DEFAULT_STD_SCALE
    assert make_recogniser("threshold").name == "threshold"
    assert make_recogniser("threshold-std").name == "threshold-std"


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("name", [name for name in SCENES if name != "split ball"])
def test_known_scenes(method: str, name: str) -> None:
    scanline, truth = SCENES[name]  # the split ball fails as the pseudo-code says (below)
    percept = make_recogniser(method).predict(scanline)
    np.testing.assert_array_equal(percept.labels[0], truth)


@pytest.mark.parametrize("method", METHODS)
def test_split_ball_fails_as_the_pseudo_code_says(method: str) -> None:
    # A false middle edge makes three objects; the brightest region (a wall) becomes the wall,
    # every other region the ball, and with more than one ball the labels swap: the left wall
    # ends up as the ball. This is Figure 6 as written (docs/paper.md).
    percept = make_recogniser(method).predict(SPLIT_BALL[0])
    expected = np.r_[np.full(20, B), np.full(44, W)]
    np.testing.assert_array_equal(percept.labels[0], expected)


def _labels(scanline: np.ndarray, **kwargs) -> list[int]:
    regions = find_regions(as_scanlines(scanline))
    return label_regions_threshold(regions, **kwargs).tolist()


def test_more_than_one_ball_swaps_ball_and_wall() -> None:
    bright_ball, _ = scene((160, 3, 24, W), (200, 20, 16, B), (160, 3, 24, W))
    # Walls at 0.63 < threshold2 are called ball (2 regions), the ball at 0.78 wall: swap.
    assert _labels(bright_ball) == [W, B, W]
    # Figure 7: the std decides; the textured ball is the ball, the walls are walls.
    assert _labels(bright_ball, std_threshold=0.3) == [W, B, W]


def test_three_objects_brightest_non_goal_is_the_wall_then_swap() -> None:
    # wall | near bright ball | wall | goal | wall: five regions, three objects. The goal goes
    # by threshold1; the brightest other region (the ball) is called the wall and the rest
    # ball; three balls swap back, which gives the truth.
    frame, truth = scene(
        (204, 5, 14, W), (230, 15, 12, B), (204, 5, 14, W), (20, 2, 12, G), (204, 5, 12, W)
    )
    regions = find_regions(as_scanlines(frame))
    assert regions.n_regions.tolist() == [3]
    assert label_regions_threshold(regions).tolist() == [W, B, W, G, W]
    np.testing.assert_array_equal(make_recogniser("threshold").predict(frame).labels[0], truth)


def test_goal_then_ball_is_two_objects_by_the_edge_count() -> None:
    # wall | goal | ball: one falling and one rising edge, so "two objects" although three
    # regions; the two-object rule still labels them right.
    frame, _ = scene((204, 5, 20, W), (20, 2, 20, G), (140, 15, 24, B))
    regions = find_regions(as_scanlines(frame))
    assert regions.n_regions.tolist() == [2]
    assert label_regions_threshold(regions).tolist() == [W, G, B]
    assert label_regions_threshold(regions, std_threshold=0.3).tolist() == [W, G, B]


def test_one_object_above_threshold1_is_a_wall() -> None:
    frame = np.full(64, 120, dtype=np.uint8)  # 0.47: neither goal nor bright
    assert _labels(frame) == [W]
    assert _labels(np.full(64, 90, dtype=np.uint8)) == [G]  # 0.35 < threshold1


def test_std_scale_moves_the_std_cut() -> None:
    frame = BALL_BEFORE_WALL[0]  # ball std 15/255 = 0.059
    assert _labels(frame, std_threshold=0.3, std_scale=6.0) == [W, B, W]
    assert _labels(frame, std_threshold=0.3, std_scale=4.0) == [W, W, W]  # 0.235 < 0.3


@pytest.mark.parametrize("param", ["threshold1", "threshold2"])
def test_bad_hyper_parameters(param: str) -> None:
    with pytest.raises(InputError, match=param):
        ThresholdRecogniser(**{param: "high"}).predict(FLAT_WALL[0])
    with pytest.raises(InputError, match="std_threshold"):
        ThresholdStdRecogniser(std_threshold=float("nan")).predict(FLAT_WALL[0])
