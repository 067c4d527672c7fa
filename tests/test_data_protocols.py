"""The data-set protocols: each frame holds what its cell claims; the same seed, the same bytes."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from linescan.cli import main
from linescan.data import load_npz
from linescan.data.protocols import generate, large_test, paper_test, paper_train
from linescan.errors import InputError
from linescan.labels import DistanceClass, Label, Third, distance_class, image_third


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
    # Robot bodies at least 0.03 m from the walls: the pose never leaves the field.
    assert np.all(np.abs(test_set.robot_pose[:, 0]) < 0.525 - 0.0275 - 0.03 + 1e-12)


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
    with pytest.raises(InputError, match="positive"):
        paper_test(n=0)


def test_cli_user_error_is_one_line(tmp_path: Path, capsys) -> None:
    status = main(["generate", "paper-test", "--out", str(tmp_path / "x.txt")])
    err = capsys.readouterr().err
    assert status == 2 and err.count("\n") == 1 and "must end in .npz or .csv" in err
