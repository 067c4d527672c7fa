"""The robustness study (its table of worlds, a tiny seeded run, the CLI) and the metrics it and
the opponent and distance figures rest on (robot presence, distance error); their intervals are
in tests/test_stats.py."""

from __future__ import annotations

import io
import json
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from linescan.cli import main
from linescan.errors import InputError
from linescan.evaluation import score_frames, summarise
from linescan.evaluation.benchmark import BenchmarkConfig, run_benchmark
from linescan.evaluation.report import print_benchmark, print_robustness
from linescan.evaluation.robustness import (
    WORLD_CHANGES,
    RobustnessConfig,
    distinct_methods,
    run_robustness,
)
from linescan.labels import Label
from linescan.perception import registry
from linescan.representations.percept import Percept
from linescan.world import DEFAULT_WORLD

TINY = (WORLD_CHANGES[0], WORLD_CHANGES[1], WORLD_CHANGES[-1])


@pytest.fixture(scope="module")
def tiny():
    config = RobustnessConfig(n_frames=40, methods=("threshold", "neural"), changes=TINY)
    return run_robustness(config, quiet=True)


def test_the_table_of_worlds() -> None:
    names = [c.name for c in WORLD_CHANGES]
    assert names == [
        "standard",
        "read-noise-x2",
        "decay-x0.5",
        "decay-x2",
        "exposure-off",
        "ball-brighter",
        "ball-darker",
        "walls-darker",
        "unseen-camera",
        "opponent",
    ]
    by_name = {c.name: c for c in WORLD_CHANGES}
    w = DEFAULT_WORLD
    assert by_name["standard"].world == w and by_name["standard"].camera_seed == 0
    assert by_name["read-noise-x2"].world.sensor.read_noise_std == 8.0 / 255.0
    assert by_name["decay-x0.5"].world.shading.illumination_decay == 0.175
    assert by_name["decay-x2"].world.shading.illumination_decay == 0.70
    assert by_name["exposure-off"].world.sensor.gain_exponent == 0.0
    assert by_name["ball-brighter"].world.ball.reflectance == pytest.approx(0.85)
    assert by_name["ball-darker"].world.ball.reflectance == pytest.approx(0.65)
    assert by_name["walls-darker"].world.field.wall_reflectance == pytest.approx(0.81)
    assert by_name["unseen-camera"].camera_seed == 1 and by_name["unseen-camera"].world == w
    assert by_name["opponent"].mix.opponents == 1.0
    # each change differs from the standard in its one concern only
    assert by_name["walls-darker"].world.sensor == w.sensor
    assert by_name["exposure-off"].world.field == w.field


def test_tiny_run_records_and_pinned_counts(tiny) -> None:
    assert len(tiny.records) == 25  # 5 standard figures, and 5 figures + 5 losses per change
    figures = {(r.method, r.metric, r.dataset): r for r in tiny.records}
    standard = figures["threshold", "ball_location", "robustness:standard"]
    assert (standard.value, standard.n) == (60.0, 40)
    assert figures["neural", "ball_location", "robustness:standard"].value == 27.5
    noisy = figures["threshold", "ball_presence", "robustness:read-noise-x2"]
    loss = figures["threshold", "ball_presence_loss", "robustness:read-noise-x2"]
    assert noisy.value == 82.5 and loss.value == pytest.approx(-7.5)
    assert loss.low <= loss.value <= loss.high
    pixels = figures["threshold", "pixel_accuracy", "robustness:opponent"]
    assert pixels.n == 40 * 64
    lost = figures["threshold", "pixel_accuracy_loss", "robustness:opponent"]
    base = figures["threshold", "pixel_accuracy", "robustness:standard"]
    assert lost.value == pytest.approx(base.value - pixels.value)  # 64 pixels every frame
    assert ("neural", "pixel_accuracy", "robustness:standard") not in figures
    assert tiny.find("neural", "ball_location_loss", "opponent").value == pytest.approx(2.5)


def test_printed_tables(tiny) -> None:
    out = io.StringIO()
    print_robustness(tiny, out)
    text = out.getvalue()
    assert "read noise ×2 (σ 8/255)" in text and "an opponent robot ahead" in text
    assert "Ball location (percent) when the world changes" in text
    assert "+7.5 ±" in text  # threshold's presence under doubled noise: 7.5 points better


def test_an_alias_appears_once(monkeypatch) -> None:
    table = dict(registry.RECOGNISERS)
    table["best"] = table["neuro-fuzzy"]
    monkeypatch.setattr(registry, "RECOGNISERS", table)
    from linescan.evaluation import robustness

    monkeypatch.setattr(robustness, "RECOGNISERS", table)
    names = distinct_methods()
    assert names.count("neuro-fuzzy") == 1 and "best" not in names
    assert distinct_methods(["best", "threshold"]) == ("best", "threshold")


def test_bad_configs_are_refused() -> None:
    with pytest.raises(InputError, match="at least 1 frame"):
        RobustnessConfig(n_frames=0)
    with pytest.raises(InputError, match="unknown method"):
        RobustnessConfig(methods=("magic",))
    with pytest.raises(InputError, match="standard world and a change"):
        RobustnessConfig(changes=WORLD_CHANGES[:1])
    with pytest.raises(InputError, match="distinct"):
        RobustnessConfig(changes=(WORLD_CHANGES[0], WORLD_CHANGES[0]))
    with pytest.raises(InputError, match="integer"):
        RobustnessConfig(n_frames=2.5)
    with pytest.raises(InputError, match="seed"):
        RobustnessConfig(seed=-1)


def test_prefitted_recognisers_are_scored_as_given() -> None:
    from linescan.data.protocols import paper_train
    from linescan.perception import make_recogniser

    train = paper_train(1)
    own = make_recogniser("neuro-fuzzy").fit(train.scanlines, train.labels)
    config = RobustnessConfig(n_frames=30, methods=("neuro-fuzzy",), changes=TINY[:2])
    mine = run_robustness(config, quiet=True, fitted={"neuro-fuzzy": own})
    default = run_robustness(config, quiet=True)
    assert mine.find("neuro-fuzzy", "pixel_accuracy", "standard").value != (
        default.find("neuro-fuzzy", "pixel_accuracy", "standard").value
    )
    with pytest.raises(InputError, match="not among the methods"):
        run_robustness(config, quiet=True, fitted={"threshold": own})
    with pytest.raises(InputError, match="not fitted"):
        run_robustness(config, quiet=True, fitted={"neuro-fuzzy": make_recogniser("neuro-fuzzy")})


def test_cli_robustness(tmp_path: Path, capsys) -> None:
    args = ["benchmark", "--robustness", "--large", "12", "--methods", "threshold", "-q"]
    assert main([*args, "--json", str(tmp_path / "r.json"), "--png", str(tmp_path / "r.png")]) == 0
    out = capsys.readouterr().out
    assert "unseen-camera" in out and "Pixel accuracy" in out
    records = json.loads((tmp_path / "r.json").read_text())
    assert len(records) == 3 + 9 * 6
    assert {r["dataset"] for r in records} == {f"robustness:{c.name}" for c in WORLD_CHANGES}
    assert (tmp_path / "r.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert main(["benchmark", "--robustness", "--large", "0"]) == 2
    assert "--large must be >= 1" in capsys.readouterr().err
    assert main(["benchmark", "--robustness", "--large", "-3"]) == 2
    assert main(["benchmark", "--robustness", "--large-seed", "-3"]) == 2
    assert "seed" in capsys.readouterr().err


# -- the metrics beneath ---------------------------------------------------------------------
def _row(*segments: tuple[int, int, int]) -> np.ndarray:
    row = np.zeros(64, np.int8)
    for label, first, last in segments:
        row[first : last + 1] = label
    return row


def test_robot_presence_and_distance_error() -> None:
    truth = np.stack(
        [
            _row((Label.BALL, 10, 20), (Label.ROBOT, 40, 50)),
            _row((Label.BALL, 0, 8)),  # cut: not judged
            _row((Label.BALL, 30, 33)),  # far: not judged
            _row((Label.BALL, 5, 25)),  # whole and near, but no estimate
            _row(),
        ]
    )
    predicted = _row((Label.BALL, 10, 20))[np.newaxis].repeat(5, axis=0)
    percept = replace(
        Percept.from_labels(predicted),
        ball_distance=np.array([0.21, 0.10, 0.50, np.nan, 0.3]),
    )
    true_distance = np.array([0.20, 0.12, 0.55, 0.18, np.nan])
    scores = score_frames(truth, percept, true_ball_distance=true_distance)
    np.testing.assert_array_equal(scores.distance_judged, [True, False, False, True, False])
    np.testing.assert_array_equal(scores.robot_truth, [True, False, False, False, False])
    np.testing.assert_array_equal(scores.robot_presence_ok, [False, True, True, True, True])
    metrics = {m.name: m for m in summarise(scores)}
    error = metrics["ball_distance_error"]
    assert error.value == pytest.approx(1.0) and (error.k, error.n) == (1, 2)
    assert metrics["ball_distance_given"].value == 50.0
    robot = metrics["robot_presence"]
    assert (robot.k, robot.n) == (4, 5)
    assert metrics["recall_robot"].value == 0.0 and np.isnan(metrics["precision_robot"].value)
    no_robot_extent = Percept(ball_seen=np.ones(5, bool), ball_centre=np.full(5, 15.0))
    names = {m.name for m in summarise(score_frames(truth, no_robot_extent))}
    assert "robot_presence" not in names and "ball_distance_error" not in names
    nothing = replace(percept, ball_distance=np.full(5, np.nan))
    empty = {
        m.name: m for m in summarise(score_frames(truth, nothing, true_ball_distance=true_distance))
    }
    assert np.isnan(empty["ball_distance_error"].value) and empty["ball_distance_error"].n == 2
    with pytest.raises(InputError, match=r"percept\.robot_extent"):
        score_frames(truth, replace(percept, robot_extent=np.zeros((5, 3), int)))


def test_benchmark_carries_opponents_and_distance() -> None:
    result = run_benchmark(
        BenchmarkConfig(seeds=(0,), large_n=200, methods=("threshold", "neural")), quiet=True
    )
    lost = result.find("threshold", "ball_location_loss", "opponent-test", 1000)
    with_robot = result.find("threshold", "ball_location", "opponent-test:robot", 1000)
    assert lost is not None and lost.n == 200 and with_robot.n > 50
    assert result.find("threshold", "recall_robot", "opponent-test", 1000).value == 0.0
    assert result.find("neural", "robot_presence", "opponent-test", 1000) is None
    error = result.find("threshold", "ball_distance_error", "large-test", 1000)
    given = result.find("threshold", "ball_distance_given", "large-test", 1000)
    assert error is not None and given.n == error.n and 0 < given.value <= 100
    estimator = result.find("true-extents", "ball_distance_error", "large-test", 1000)
    assert estimator.value < 1.0 and estimator.n > 0
    assert result.find("true-extents", "ball_distance_given", "large-test", 1000).value == 100.0
    out = io.StringIO()
    print_benchmark(result, out)
    text = out.getvalue()
    assert "With an opponent" in text and "dist. err" in text
    assert f"median error {estimator.value:.2f} cm" in text
    off = run_benchmark(
        BenchmarkConfig(seeds=(0,), large_n=50, methods=("threshold",), opponents=False),
        quiet=True,
    )
    assert off.find("threshold", "ball_location", "opponent-test", 1000) is None
