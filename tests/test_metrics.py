"""Metrics of benchmark.md on hand-built truth/prediction pairs with known answers."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from linescan.errors import InputError
from linescan.evaluation import (
    METRIC_NAMES,
    FrameScores,
    Metric,
    evaluate,
    failure_modes,
    mean_sd,
    score_frames,
    summarise,
    wilson_interval,
)
from linescan.labels import DistanceClass, Label
from linescan.representations.percept import Percept

W, B, G, R = Label.WALL, Label.BALL, Label.GOAL, Label.ROBOT


def frame(*segments: tuple[int, int, int]) -> np.ndarray:
    """A 64-pixel label row: wall, with ``(label, first, last)`` segments painted in order."""
    row = np.full(64, W, dtype=np.int8)
    for label, first, last in segments:
        row[first : last + 1] = label
    return row


def frames(*rows: np.ndarray) -> np.ndarray:
    return np.stack(rows)


def ball_percept(seen: list[bool], centre: list[float]) -> Percept:
    """A percept like the neural network's: ball only, no labels, no goal."""
    return Percept(ball_seen=np.array(seen), ball_centre=np.array(centre, dtype=float))


def by_name(metrics: list[Metric]) -> dict[str, Metric]:
    return {m.name: m for m in metrics}


# -- Wilson interval ---------------------------------------------------------------------------
@pytest.mark.parametrize(
    ("k", "n", "low", "high"),
    [
        # Newcombe (1998), Statistics in Medicine 17:857, Table I, method 3 (score, no correction)
        (81, 263, 0.2553, 0.3662),
        (15, 148, 0.0624, 0.1605),
        (0, 20, 0.0, 0.1611),
        (1, 29, 0.0061, 0.1718),
    ],
)
def test_wilson_matches_newcombe(k: int, n: int, low: float, high: float) -> None:
    got_low, got_high = wilson_interval(k, n)
    assert got_low == pytest.approx(low, abs=5e-5)
    assert got_high == pytest.approx(high, abs=5e-5)


def test_wilson_by_hand_and_edges() -> None:
    z = 1.959963984540054
    # k = 0: [0, z² / (n + z²)]; k = n: [n / (n + z²), 1]
    low, high = wilson_interval(0, 10)
    assert low == 0.0 and high == pytest.approx(z * z / (10 + z * z), rel=1e-12)
    low, high = wilson_interval(10, 10)
    assert high == 1.0 and low == pytest.approx(10 / (10 + z * z), rel=1e-12)
    # p = 1/2, n = 100: centre 0.5, half-width z √(0.25/100 + z²/40000) / (1 + z²/100)
    half = z * math.sqrt(0.25 / 100 + z * z / 40000) / (1 + z * z / 100)
    low, high = wilson_interval(50, 100)
    assert (low, high) == pytest.approx((0.5 - half, 0.5 + half), rel=1e-12)
    low, high = wilson_interval(0, 0)
    assert np.isnan(low) and np.isnan(high)


def test_wilson_is_vectorised_and_checks_input() -> None:
    low, high = wilson_interval(np.array([0, 5, 10]), 10)
    assert low.shape == high.shape == (3,)
    assert np.all(low <= np.array([0, 0.5, 1])) and np.all(high >= np.array([0, 0.5, 1]))
    with pytest.raises(InputError):
        wilson_interval(11, 10)
    with pytest.raises(InputError):
        wilson_interval(-1, 10)
    with pytest.raises(InputError):
        wilson_interval(1, 10, confidence=1.5)


@given(st.integers(0, 500).flatmap(lambda n: st.tuples(st.integers(0, n), st.just(n))))
def test_wilson_contains_the_estimate(kn: tuple[int, int]) -> None:
    k, n = kn
    low, high = wilson_interval(k, n)
    if n == 0:
        assert np.isnan(low) and np.isnan(high)
    else:
        assert 0.0 <= low <= k / n <= high <= 1.0


def test_mean_sd_uses_the_sample_sd_and_skips_nan() -> None:
    result = mean_sd([1.0, 2.0, 3.0, 4.0, np.nan])
    assert result.mean == 2.5
    assert result.sd == pytest.approx(math.sqrt(5 / 3))  # Σ(x − 2.5)² = 5, over n − 1 = 3
    assert result.n == 4
    single = mean_sd([7.0])
    assert single.mean == 7.0 and np.isnan(single.sd) and single.n == 1
    empty = mean_sd([])
    assert np.isnan(empty.mean) and np.isnan(empty.sd) and empty.n == 0


# -- ball presence and location ----------------------------------------------------------------
def test_no_ball_in_truth_nor_prediction_is_correct() -> None:
    scores = score_frames(frames(frame()), ball_percept([False], [np.nan]))
    assert scores.ball_presence_ok.tolist() == [True]
    assert scores.ball_location_ok.tolist() == [True]


def test_missed_and_imagined_balls_are_wrong() -> None:
    truth = frames(frame((B, 10, 14)), frame())
    scores = score_frames(truth, ball_percept([False, True], [np.nan, 30.0]))
    assert scores.ball_presence_ok.tolist() == [False, False]
    assert scores.ball_location_ok.tolist() == [False, False]


def test_location_tolerance_is_one_pixel_each_side() -> None:
    truth = frames(*[frame((B, 10, 14))] * 7)
    centres = [9.0, 15.0, 12.0, 8.5, 8.0, 15.5, 16.0]
    scores = score_frames(truth, ball_percept([True] * 7, centres))
    assert scores.ball_presence_ok.all()
    assert scores.ball_location_ok.tolist() == [True, True, True, False, False, False, False]


def test_seen_ball_without_a_centre_is_a_wrong_location() -> None:
    scores = score_frames(frames(frame((B, 10, 14))), ball_percept([True], [np.nan]))
    assert scores.ball_presence_ok.tolist() == [True]
    assert scores.ball_location_ok.tolist() == [False]


def test_ball_at_the_image_border() -> None:
    truth = frames(frame((B, 0, 3)), frame((B, 60, 63)), frame((B, 60, 63)))
    predicted = frames(frame((B, 0, 1)), frame((B, 62, 63)), frame((B, 0, 2)))
    scores = score_frames(truth, Percept.from_labels(predicted))
    assert scores.ball_presence_ok.tolist() == [True, True, True]
    assert scores.ball_location_ok.tolist() == [True, True, False]


def test_two_predicted_ball_regions_are_judged_by_the_widest() -> None:
    predicted = frame((B, 5, 6), (B, 30, 35))  # widest run 30..35, centre 32.5
    truth = frames(frame((B, 30, 35)), frame((B, 5, 6)))
    scores = score_frames(truth, Percept.from_labels(frames(predicted, predicted)))
    assert scores.ball_location_ok.tolist() == [True, False]


def test_true_extent_is_the_span_of_ball_pixels_or_the_given_array() -> None:
    truth = frames(frame((B, 10, 11), (B, 20, 21)))  # a ball split by something in front
    percept = ball_percept([True], [15.5])
    assert score_frames(truth, percept).ball_location_ok.tolist() == [True]
    given = np.array([[19, 21]])
    assert score_frames(truth, percept, true_ball_extent=given).ball_location_ok.tolist() == [False]
    with pytest.raises(InputError, match="disagree"):
        score_frames(truth, percept, true_ball_extent=np.array([[-1, -1]]))
    with pytest.raises(InputError):
        score_frames(truth, percept, true_ball_extent=np.array([10, 21]))


def test_rate_is_location_over_presence_on_the_papers_worked_example() -> None:
    # 100 frames with a ball at 10..14: 77 found there, 13 found elsewhere, 10 missed.
    truth = np.tile(frame((B, 10, 14)), (100, 1))
    seen = [True] * 90 + [False] * 10
    centre = [12.0] * 77 + [40.0] * 13 + [np.nan] * 10
    metrics = by_name(evaluate(truth, ball_percept(seen, centre)))
    assert (metrics["ball_presence"].k, metrics["ball_presence"].n) == (90, 100)
    assert (metrics["ball_location"].k, metrics["ball_location"].n) == (77, 100)
    rate = metrics["rate"]
    assert (rate.k, rate.n) == (77, 90)
    assert rate.value == pytest.approx(100 * 77 / 90)  # 85.6, the paper's 85
    low, high = wilson_interval(77, 90)
    assert (rate.low, rate.high) == pytest.approx((100 * low, 100 * high))
    assert rate.low < rate.value < rate.high


def test_a_percept_without_labels_has_no_pixel_metrics() -> None:
    truth = frames(frame((B, 10, 14)), frame())
    metrics = evaluate(truth, ball_percept([True, False], [12.0, np.nan]))
    assert [m.name for m in metrics] == ["ball_presence", "ball_location", "rate"]
    assert all(m.value == 100.0 for m in metrics)


# -- pixel metrics -----------------------------------------------------------------------------
def test_per_class_precision_recall_f1_on_a_hand_worked_confusion() -> None:
    # truth: ball 10..14 (5 px), goal 30..39 (10 px), wall 49 px.
    # predicted: ball 12..16, goal 30..35. Ball: TP 3 (12-14), FP 2 (15, 16), FN 2 (10, 11).
    # Goal: TP 6, FP 0, FN 4. Wall: TP 47, FP 2 + 4 = 6, FN 2. No robot anywhere.
    truth = frames(frame((B, 10, 14), (G, 30, 39)))
    predicted = frames(frame((B, 12, 16), (G, 30, 35)))
    metrics = by_name(evaluate(truth, Percept.from_labels(predicted)))
    assert (metrics["pixel_accuracy"].k, metrics["pixel_accuracy"].n) == (56, 64)
    assert metrics["pixel_accuracy"].value == 87.5
    expected = {
        "precision_ball": (3, 5),
        "recall_ball": (3, 5),
        "f1_ball": (6, 10),
        "precision_goal": (6, 6),
        "recall_goal": (6, 10),
        "f1_goal": (12, 16),
        "precision_wall": (47, 53),
        "recall_wall": (47, 49),
        "f1_wall": (94, 102),
    }
    for name, (k, n) in expected.items():
        assert (metrics[name].k, metrics[name].n) == (k, n), name
        assert metrics[name].value == pytest.approx(100 * k / n), name
        assert metrics[name].low <= metrics[name].value <= metrics[name].high, name
    # F1's interval is the Jaccard index's (TP / (TP + FP + FN) = 3 / 7) mapped by 2J / (1 + J)
    jaccard_low, jaccard_high = wilson_interval(3, 7)
    assert metrics["f1_ball"].low == pytest.approx(100 * 2 * jaccard_low / (1 + jaccard_low))
    assert metrics["f1_ball"].high == pytest.approx(100 * 2 * jaccard_high / (1 + jaccard_high))


def test_a_class_absent_from_truth_and_prediction_is_nan_not_zero() -> None:
    truth = frames(frame((B, 10, 14)))
    predicted = frames(frame())  # the ball is never predicted, no robot anywhere
    metrics = by_name(evaluate(truth, Percept.from_labels(predicted)))
    for name in ("precision_robot", "recall_robot", "f1_robot"):
        assert np.isnan(metrics[name].value) and metrics[name].n == 0, name
        assert np.isnan(metrics[name].low) and np.isnan(metrics[name].high), name
    assert np.isnan(metrics["precision_ball"].value)  # nothing predicted as ball: 0 / 0
    assert metrics["recall_ball"].value == 0.0 and metrics["recall_ball"].n == 5
    assert metrics["f1_ball"].value == 0.0 and metrics["f1_ball"].n == 5


def test_confusion_is_per_frame_and_subsets_add_up() -> None:
    truth = frames(frame((B, 10, 14)), frame((R, 0, 9)))
    predicted = frames(frame((B, 10, 14)), frame((R, 0, 4)))
    scores = score_frames(truth, Percept.from_labels(predicted))
    assert scores.confusion.shape == (2, 4, 4)
    assert scores.confusion[0, B, B] == 5 and scores.confusion[0, W, W] == 59
    assert scores.confusion[1, R, R] == 5 and scores.confusion[1, R, W] == 5
    first = scores.subset(np.array([True, False]))
    assert isinstance(first, FrameScores) and len(first) == 1
    assert by_name(summarise(first))["pixel_accuracy"].value == 100.0
    assert by_name(summarise(scores))["recall_robot"].value == 50.0


# -- goal and distance ---------------------------------------------------------------------------
def test_goal_presence_and_location() -> None:
    truth = frames(frame((G, 20, 39)), frame((G, 20, 39)), frame(), frame((G, 0, 9)))
    predicted = frames(frame((G, 19, 40)), frame((G, 45, 50)), frame(), frame())
    metrics = by_name(evaluate(truth, Percept.from_labels(predicted)))
    assert (metrics["goal_presence"].k, metrics["goal_presence"].n) == (3, 4)
    assert (metrics["goal_location"].k, metrics["goal_location"].n) == (2, 4)


def test_distance_class_accuracy_counts_only_judged_frames() -> None:
    truth = frames(frame((B, 1, 3)), frame((B, 1, 3)), frame((B, 1, 3)), frame())
    near, far, unknown = DistanceClass.NEAR, DistanceClass.FAR, DistanceClass.UNKNOWN
    percept = Percept(
        ball_seen=np.array([True, True, True, False]),
        ball_centre=np.array([2.0, 2.0, 2.0, np.nan]),
        distance_class=np.array([near, far, unknown, far], dtype=np.int8),
    )
    true_class = np.array([near, near, near, unknown], dtype=np.int8)
    scores = score_frames(truth, percept, true_distance_class=true_class)
    np.testing.assert_array_equal(scores.distance_ok, [1.0, 0.0, np.nan, np.nan])
    metric = by_name(summarise(scores))["distance_class"]
    assert (metric.k, metric.n, metric.value) == (1, 2, 50.0)
    # without the truth's classes the metric is left out
    assert "distance_class" not in by_name(evaluate(truth, percept))


# -- names and input checks ----------------------------------------------------------------------
def test_summary_names_are_the_listed_ones_in_order() -> None:
    truth = frames(frame((B, 10, 14), (G, 30, 39)))
    percept = Percept.from_labels(truth, distance_class=np.array([DistanceClass.NEAR], np.int8))
    percept = replace(percept, ball_distance=np.array([0.12]))
    metrics = evaluate(
        truth, percept, true_distance_class=np.array([0]), true_ball_distance=np.array([0.1])
    )
    assert tuple(m.name for m in metrics) == METRIC_NAMES
    assert len(set(METRIC_NAMES)) == len(METRIC_NAMES)


def test_bad_input_is_one_clear_error() -> None:
    truth = frames(frame(), frame())
    with pytest.raises(InputError, match="true_labels has 2"):
        score_frames(truth, ball_percept([False], [np.nan]))
    with pytest.raises(InputError):
        score_frames(np.zeros((2, 63), dtype=int), ball_percept([False, False], [np.nan] * 2))
    with pytest.raises(InputError):
        score_frames(np.full((1, 64), 7), ball_percept([False], [np.nan]))


def test_metric_is_frozen() -> None:
    metric = Metric("rate", 50.0, 1, 2, 9.5, 90.5)
    with pytest.raises(AttributeError):
        metric.value = 0.0  # type: ignore[misc]


@given(
    st.lists(st.tuples(st.booleans(), st.booleans(), st.integers(0, 63)), min_size=1, max_size=40)
)
def test_location_correct_implies_presence_correct(cases: list[tuple[bool, bool, int]]) -> None:
    truth = np.stack([frame((B, 20, 30)) if has else frame() for has, _, _ in cases])
    percept = ball_percept(
        [seen for _, seen, _ in cases],
        [float(c) if seen else np.nan for _, seen, c in cases],
    )
    scores = score_frames(truth, percept)
    assert np.all(~scores.ball_location_ok | scores.ball_presence_ok)
    rate = by_name(summarise(scores))["rate"]
    assert rate.k <= rate.n


def test_failure_modes_count_missed_false_and_misread_ball_pixels() -> None:
    truth = frames(frame((B, 10, 19)), frame((B, 30, 39)), frame(), frame(), frame())
    predicted = frames(
        frame((G, 10, 12), (B, 13, 19)),  # 3 ball pixels read as goal, ball found
        frame(),  # missed: 10 ball pixels read as wall
        frame((B, 5, 8)),  # a ball where there is none
        frame(),
        frame(),
    )
    found = by_name(failure_modes(score_frames(truth, Percept.from_labels(predicted))))
    assert list(found) == ["ball_missed", "ball_false", "ball_as_wall", "ball_as_goal"]
    assert (found["ball_missed"].k, found["ball_missed"].n) == (1, 2)
    assert (found["ball_false"].k, found["ball_false"].n) == (1, 3)
    assert (found["ball_as_wall"].k, found["ball_as_wall"].n) == (10, 20)
    assert (found["ball_as_goal"].k, found["ball_as_goal"].n) == (3, 20)
    unlabelled = failure_modes(score_frames(truth, ball_percept([True] * 5, [15.0] * 5)))
    assert [m.name for m in unlabelled] == ["ball_missed", "ball_false"]
    assert unlabelled[1].value == 100.0
