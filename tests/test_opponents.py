"""Opponents in the protocols: shares, seeds, the scenes they leave alone, and the bytes of sets
without them."""

from __future__ import annotations

import hashlib
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from linescan.cli import main
from linescan.data import FrameSet, load_npz
from linescan.data.protocols import (
    OPPONENT_TEST_MIX,
    PAPER_TEST_MIX,
    PaperTestMix,
    large_test,
    opponent_test,
    paper_test,
    paper_train,
)
from linescan.errors import InputError
from linescan.labels import Label
from linescan.play.datasets import generate
from linescan.representations.percept import Percept
from linescan.world import field_contains, trace

HALF = replace(PAPER_TEST_MIX, opponents=0.5)


def _digest(frames: FrameSet) -> str:
    digest = hashlib.sha256()
    for array in frames.arrays().values():
        digest.update(array.tobytes())
    return digest.hexdigest()


@pytest.mark.parametrize(
    ("make", "expected"),
    [
        (
            lambda: paper_train(0),
            "261a1ace53e1211cf4cbd060fb89a56e0a80eeb76c676d04be5fa48a8de8e37e",
        ),
        (
            lambda: paper_test(0),
            "c14e099907ac33e4d81cea4cc771348cac1eda719a3d43effdfa4ff00dfb1ac0",
        ),
        (
            lambda: large_test(1000, n=300),
            "37efb95f239d2827b92071cf04d049e879db1bc8e34eb9ef1170f102ffdcf649",
        ),
    ],
)
def test_sets_without_opponents_keep_their_bytes(make, expected: str) -> None:
    # Digests taken before the opponent option existed.
    frames = make()
    assert _digest(frames) == expected
    assert frames.opponent_pose is None
    assert "opponents" not in frames.meta["protocol"]


def test_opponent_share_and_golden_counts() -> None:
    with_them, without = paper_test(3, mix=HALF), paper_test(3)
    has = np.isfinite(with_them.opponent_pose[:, 0])
    seen = (with_them.labels == Label.ROBOT).any(axis=1)
    assert int(has.sum()) == 50 and int(seen.sum()) == 39
    assert int((with_them.labels == Label.ROBOT).sum()) == 709
    assert not seen[~has].any()
    # The scenes are those of the same seed without opponents; the kinds still hold.
    assert np.array_equal(with_them.robot_pose, without.robot_pose)
    assert np.array_equal(with_them.ball_xy, without.ball_xy, equal_nan=True)
    assert np.array_equal(with_them.turn_rate, without.turn_rate)
    assert with_them.meta["categories"] == without.meta["categories"]
    assert int((with_them.labels == Label.BALL).any(axis=1).sum()) == 75
    cats = np.array(with_them.meta["categories"])
    ball = with_them.ball_extent
    border = cats == "border"
    assert np.all((ball[border, 0] == 0) | (ball[border, 1] == 63))
    assert with_them.meta["protocol"]["opponents"] == 0.5


def test_opponents_stand_legally_and_the_labels_show_them() -> None:
    frames = opponent_test(7, n=200)
    pose = frames.opponent_pose
    has = np.isfinite(pose[:, 0])
    assert int(has.sum()) == 100 and int((frames.labels == Label.ROBOT).any(axis=1).sum()) == 85
    assert np.all(field_contains(pose[has, :2], 0.0275))
    assert np.all(np.hypot(*(pose[has, :2] - frames.robot_pose[has, :2]).T) > 0.055)
    gap = np.hypot(*(pose[has, :2] - frames.ball_xy[has]).T)
    assert np.all(np.isnan(gap) | (gap > 0.0275 + 0.033))
    again = trace(frames.robot_pose, frames.ball_xy, pose)
    assert np.array_equal(again.labels, frames.labels)  # stationary frames: the same labels
    assert frames.meta["generator"] == "opponent-test"
    percept = Percept.from_labels(frames.labels)
    assert np.array_equal(percept.robot_seen, (frames.labels == Label.ROBOT).any(axis=1))


def test_opponent_test_is_large_test_with_opponents() -> None:
    a, b = opponent_test(5, n=60), large_test(5, n=60)
    assert np.array_equal(a.robot_pose, b.robot_pose)
    assert OPPONENT_TEST_MIX.opponents == 0.5
    assert np.array_equal(opponent_test(5, n=60).scanlines, a.scanlines)  # same seed, same bytes
    assert not np.array_equal(opponent_test(6, n=60).opponent_pose, a.opponent_pose, equal_nan=True)


def test_every_frame_and_none() -> None:
    frames = paper_test(2, n=40, mix=replace(PAPER_TEST_MIX, opponents=1.0))
    assert np.isfinite(frames.opponent_pose[:, 0]).all()
    assert generate("paper-test", 2, n=40, opponents=0.0).opponent_pose is None


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"opponents": 1.5}, "fraction"),
        ({"opponents": float("nan")}, "finite"),
        ({"opponents": -0.1}, r"opponents must be >= 0\.0"),
        ({"opponent_distance": (0.5, 0.2)}, "opponent_distance"),
        ({"opponent_distance": (0.5,)}, "opponent_distance"),
        (
            {"opponent_distance": (0.3, 0.3)},
            r"opponent_distance must be \(low, high\) with low < high",
        ),
        ({"opponent_distance": (0.0, 0.3)}, r"opponent_distance must be > 0\.0"),
        ({"opponent_spread": 0.0}, "opponent_spread"),
    ],
)
def test_bad_opponent_mix_is_refused(kwargs: dict, match: str) -> None:
    with pytest.raises(InputError, match=match):
        PaperTestMix(**kwargs)


def test_paper_train_takes_no_opponents() -> None:
    with pytest.raises(InputError, match="takes no opponents"):
        generate("paper-train", 0, opponents=0.2)


def test_generate_cli_opponents(tmp_path: Path, capsys) -> None:
    out = tmp_path / "o.npz"
    assert (
        main(["generate", "paper-test", "--seed", "3", "--opponents", "0.5", "--out", str(out)])
        == 0
    )
    assert "39 with an opponent in view" in capsys.readouterr().out
    frames = load_npz(out)
    assert int(np.isfinite(frames.opponent_pose[:, 0]).sum()) == 50
    for bad, message in (("1.5", "fraction"), ("nan", "finite")):
        code = main(["generate", "paper-test", "--opponents", bad, "--out", str(out)])
        assert code == 2 and message in capsys.readouterr().err
    assert main(["generate", "paper-train", "--opponents", "0.1", "--out", str(out)]) == 2
    assert "takes no opponents" in capsys.readouterr().err


def test_opponent_pose_rows_are_checked() -> None:
    with pytest.raises(InputError, match="opponent_pose mixes"):
        FrameSet(np.zeros((1, 64), np.uint8), opponent_pose=np.array([[0.1, np.nan, 0.0]]))
    with pytest.raises(InputError, match="opponent_pose holds infinity"):
        FrameSet(np.zeros((1, 64), np.uint8), opponent_pose=np.array([[0.1, np.inf, 0.0]]))


# -- neuro-fuzzy with a ROBOT class, learned from frames with opponents -----------------------
@pytest.fixture(scope="module")
def robot_fit():
    from linescan.perception.neurofuzzy import NeuroFuzzyRecogniser

    train = large_test(5000, n=300, mix=HALF)
    return NeuroFuzzyRecogniser(robots=True, n_steps=150).fit(train.scanlines, train.labels)


def test_neuro_fuzzy_learns_robots_from_opponent_frames(robot_fit, tmp_path: Path) -> None:
    from linescan.evaluation import score_set, summarise
    from linescan.perception import load_recogniser
    from linescan.perception.neurofuzzy import CLASSES_WITH_ROBOT, region_targets

    assert robot_fit.classes == CLASSES_WITH_ROBOT and robot_fit.consequent_.shape == (12, 4)
    test = opponent_test(6, n=300)
    percept = robot_fit.predict(test.scanlines)
    metrics = {m.name: m for m in summarise(score_set(test, percept))}
    assert metrics["f1_robot"].value > 85.0 and metrics["robot_presence"].value > 85.0
    robot_fit.save(tmp_path / "nf.json")
    again = load_recogniser(tmp_path / "nf.json")
    assert again.robots is True
    np.testing.assert_array_equal(again.predict(test.scanlines).labels, percept.labels)
    # the same regions map robots to WALL for the 3-class system, to ROBOT for the 4-class one
    from linescan.perception.edges import find_regions

    regions = find_regions(test.scanlines[:20] / 255.0, 0.15)
    three = region_targets(regions, test.labels[:20])
    four = region_targets(regions, test.labels[:20], CLASSES_WITH_ROBOT)
    assert 3 not in three and 3 in four and np.array_equal(three, np.where(four == 3, 0, four))


def test_robot_classes_are_checked(robot_fit, tmp_path: Path) -> None:
    from linescan.errors import DataFileError
    from linescan.perception import load_recogniser
    from linescan.perception.neurofuzzy import NeuroFuzzyRecogniser

    with pytest.raises(InputError, match="robots must be true or false"):
        NeuroFuzzyRecogniser(robots="yes").check_params()
    data = robot_fit.to_dict()
    data["params"]["robots"] = False  # a 4-column rule base claimed as 3-class
    path = tmp_path / "bad.json"
    path.write_text(__import__("json").dumps(data))
    with pytest.raises(DataFileError, match=r"consequent_ must have shape \(12, 3\)"):
        load_recogniser(path)
