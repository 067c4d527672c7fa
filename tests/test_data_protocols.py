"""The data-set protocols: each frame holds what its cell claims; the same seed, the same bytes."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from linescan.cli import main
from linescan.data import load_npz
from linescan.data.protocols import (
    PaperTestMix,
    PaperTrainSpec,
    large_test,
    paper_test,
    paper_train,
)
from linescan.errors import InputError
from linescan.labels import DistanceClass, Label, Third, distance_class, image_third
from linescan.play.datasets import generate
from linescan.world import field_contains


@pytest.fixture(scope="module")
def train():
    return paper_train(seed=3)


@pytest.fixture(scope="module")
def test_set():
    return paper_test(seed=3)


def _seen(frames, label):
    return (frames.labels == label).any(axis=1)


def test_paper_train_cells(train) -> None:
    cats = np.array(train.meta["categories"])
    assert len(train) == 110
    assert (cats == "wall-ball").sum() == 10 and (cats == "wall-goal").sum() == 10
    ball, goal = _seen(train, Label.BALL), _seen(train, Label.GOAL)
    wall_ball, wall_goal = cats == "wall-ball", cats == "wall-goal"
    assert ball[wall_ball].all() and not goal[wall_ball].any()
    assert goal[wall_goal].all() and not ball[wall_goal].any()
    cell = ~(wall_ball | wall_goal)
    assert cell.sum() == 90 and ball[cell].all() and goal[cell].all()
    dist = distance_class(train.ball_distance)
    third = image_third(train.ball_extent.sum(axis=1) / 2.0)
    for d in (DistanceClass.NEAR, DistanceClass.MIDDLE, DistanceClass.FAR):
        for t in (Third.LEFT, Third.CENTRE, Third.RIGHT):
            name = f"{d.name.lower()}-{t.name.lower()}"
            here = cats == name
            assert here.sum() == 10, name
            assert (dist[here] == d).all() and (third[here] == t).all(), name
    assert np.all(train.turn_rate == 0)  # stationary
    assert not _seen(train, Label.ROBOT).any()


def test_truth_arrays_agree_with_labels(train, test_set) -> None:
    for frames in (train, test_set):
        ball = _seen(frames, Label.BALL)
        assert np.array_equal(frames.ball_extent[:, 0] >= 0, ball)
        assert np.array_equal(np.isfinite(frames.ball_distance), ball)
        assert np.array_equal(frames.goal_extent[:, 0] >= 0, _seen(frames, Label.GOAL))
        rows = np.flatnonzero(ball)
        assert np.all(frames.labels[rows, frames.ball_extent[rows, 0]] == Label.BALL)
        assert np.all(frames.labels[rows, frames.ball_extent[rows, 1]] == Label.BALL)


def test_paper_test_mix(test_set) -> None:
    cats = np.array(test_set.meta["categories"])
    assert len(test_set) == 100
    counts = {k: int((cats == k).sum()) for k in ("in-view", "no-ball", "border", "goal-mouth")}
    assert counts == {"in-view": 50, "no-ball": 25, "border": 10, "goal-mouth": 15}
    ball = _seen(test_set, Label.BALL)
    assert ball.sum() == 75 and not ball[cats == "no-ball"].any()
    extent = test_set.ball_extent
    border = cats == "border"
    assert np.all((extent[border, 0] == 0) | (extent[border, 1] == 63))
    mouth = np.flatnonzero(cats == "goal-mouth")
    for i in mouth:
        goal = np.flatnonzero(test_set.labels[i] == Label.GOAL)
        assert goal.min() < extent[i, 0] and goal.max() > extent[i, 1]
    assert np.count_nonzero(test_set.turn_rate) == 40
    assert np.all(np.abs(test_set.turn_rate[test_set.turn_rate != 0]) >= 0.5)
    # Robot bodies at least 0.03 m from every wall, the cut corners included.
    for frames in (test_set, paper_train(seed=3)):
        assert np.all(field_contains(frames.robot_pose[:, :2], 0.0275 + 0.03 - 1e-12))


def test_same_seed_same_bytes(tmp_path: Path) -> None:
    a, b = paper_test(seed=11, n=30), paper_test(seed=11, n=30)
    for name, array in a.arrays().items():
        assert np.array_equal(getattr(b, name), array, equal_nan=True), name
    c = paper_test(seed=12, n=30)
    assert not np.array_equal(a.scanlines, c.scanlines)
    assert (
        main(["generate", "paper-test", "--seed", "5", "--out", str(tmp_path / "x.npz"), "-q"]) == 0
    )
    assert (
        main(["generate", "paper-test", "--seed", "5", "--out", str(tmp_path / "y.npz"), "-q"]) == 0
    )
    assert (tmp_path / "x.npz").read_bytes() == (tmp_path / "y.npz").read_bytes()


def test_large_test_is_the_paper_test_mix() -> None:
    frames = large_test(seed=1, n=400)
    cats = np.array(frames.meta["categories"])
    assert (cats == "no-ball").sum() == 100 and np.count_nonzero(frames.turn_rate) == 160
    assert frames.meta["generator"] == "large-test"


def test_generate_cli_writes_a_loadable_file(tmp_path: Path, capsys) -> None:
    out = tmp_path / "train.npz"
    assert main(["generate", "paper-train", "--seed", "2", "--out", str(out)]) == 0
    assert "110 frames" in capsys.readouterr().out
    frames = load_npz(out)
    assert len(frames) == 110 and frames.meta["seed"] == 2
    assert main(["generate", "paper-test", "--out", str(tmp_path / "t.csv"), "-n", "7", "-q"]) == 0
    assert len((tmp_path / "t.csv").read_text().splitlines()) == 7
    assert (tmp_path / "t.labels.csv").exists()


def test_bad_arguments() -> None:
    with pytest.raises(InputError, match="unknown protocol"):
        generate("paper-exam")
    with pytest.raises(InputError, match="seed"):
        paper_test(seed=-1)
    with pytest.raises(InputError, match="frames n must be an integer ≥ 1"):
        paper_test(n=0)


def test_cli_user_error_is_one_line(tmp_path: Path, capsys) -> None:
    status = main(["generate", "paper-test", "--out", str(tmp_path / "x.txt")])
    err = capsys.readouterr().err
    assert status == 2 and err.count("\n") == 1 and "must end in .npz or .csv" in err


@pytest.mark.parametrize("n", [1, 2, 3, 4, 5, 6])
def test_small_test_sets(n: int) -> None:
    # Kinds that round to 0 frames are drawn as empty, not as an error.
    frames = paper_test(seed=2, n=n)
    assert len(frames) == n and len(frames.meta["categories"]) == n


def test_small_test_set_from_the_cli(tmp_path: Path, capsys) -> None:
    out = tmp_path / "t.npz"
    assert main(["generate", "paper-test", "--frames", "3", "--out", str(out), "-q"]) == 0
    assert len(load_npz(out)) == 3


def test_train_spec_with_an_empty_kind() -> None:
    frames = paper_train(seed=1, spec=PaperTrainSpec(n_wall_ball=0, n_wall_goal=1, n_per_cell=1))
    assert len(frames) == 10 and "wall-ball" not in frames.meta["categories"]


def test_last_round_filling_the_quota_is_not_a_failure(monkeypatch) -> None:
    # One round of rejection sampling may fill the quota: it must be accepted, not refused.
    import linescan.data.scenes as scenes

    monkeypatch.setattr(scenes, "_MAX_ROUNDS", 1)
    frames = paper_train(seed=0, spec=PaperTrainSpec(n_wall_ball=1, n_wall_goal=1, n_per_cell=0))
    assert len(frames) == 2


@pytest.mark.parametrize(
    ("kwargs", "words"),
    [
        ({"n_wall_ball": -1}, "n_wall_ball"),
        ({"n_per_cell": 1.5}, "n_per_cell"),
        ({"n_wall_goal": True}, "n_wall_goal"),
        ({"n_wall_ball": 0, "n_wall_goal": 0, "n_per_cell": 0}, "no frames"),
        ({"max_ball_distance": 0.39}, "far class"),
        ({"min_ball_distance": 0.2}, "near class"),
        ({"min_ball_distance": 0.0}, "near class"),
        ({"max_ball_distance": float("nan")}, "finite"),
        ({"min_ball_distance": "0.1"}, "number"),
    ],
)
def test_train_spec_is_validated(kwargs: dict, words: str) -> None:
    with pytest.raises(InputError, match=words):
        PaperTrainSpec(**kwargs)


@pytest.mark.parametrize(
    ("kwargs", "words"),
    [
        ({"turning": 1.5}, r"PaperTestMix\.turning must be <= 1\.0 \(a fraction\); got 1\.5"),
        ({"no_ball": -0.1}, r"PaperTestMix\.no_ball must be >= 0\.0; got -0\.1"),
        ({"border": float("inf")}, "finite"),
        ({"no_ball": 0.5, "border": 0.3, "goal_mouth": 0.3}, "at most 1"),
        ({"turn_rate": (4.0, 0.5)}, "turn_rate"),
        ({"turn_rate": (0.0, 1.0)}, "turn_rate"),
        ({"turn_rate": 3.0}, "turn_rate"),
        ({"min_ball_distance": 0.5, "max_ball_distance": 0.4}, "min_ball_distance"),
    ],
)
def test_test_mix_is_validated(kwargs: dict, words: str) -> None:
    with pytest.raises(InputError, match=words):
        PaperTestMix(**kwargs)


def test_test_mix_turn_rate_within_the_blur_bound() -> None:
    with pytest.raises(InputError, match="max_blur_turn_rate"):
        paper_test(n=4, mix=PaperTestMix(turn_rate=(1.0, 60.0)))


@pytest.mark.parametrize("camera_seed", [-3, 1.5, True])
def test_camera_seed_is_checked_before_drawing(
    camera_seed: object, monkeypatch, tmp_path: Path
) -> None:
    import linescan.data.protocols as protocols

    def no_drawing(*args: object, **kwargs: object) -> None:
        raise AssertionError("scenes drawn before the camera seed was checked")

    monkeypatch.setattr(protocols, "draw_scenes", no_drawing)
    for make in (paper_train, paper_test, large_test):
        with pytest.raises(InputError, match="camera_seed"):
            make(0, camera_seed=camera_seed)
    out = tmp_path / "x.npz"
    assert main(["generate", "paper-test", "--camera-seed", "-3", "--out", str(out)]) == 2
    assert not out.exists()
