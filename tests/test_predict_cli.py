"""``linescan predict``: files in, Figure 4 letters or label files out."""

from __future__ import annotations

import numpy as np
import pytest

from linescan.cli import main
from linescan.labels import labels_to_letters
from recogniser_scenes import BALL_BEFORE_WALL, GOAL_BETWEEN_WALLS


@pytest.fixture
def frames() -> np.ndarray:
    return np.stack([BALL_BEFORE_WALL[0], GOAL_BETWEEN_WALLS[0]])


@pytest.fixture
def csv_file(tmp_path, frames):
    path = tmp_path / "frames.csv"
    np.savetxt(path, frames, fmt="%d", delimiter=",")
    return path


@pytest.fixture
def npz_file(tmp_path, frames):
    path = tmp_path / "frames.npz"
    np.savez(path, scanlines=frames)
    return path


@pytest.mark.parametrize("method", ["threshold", "threshold-std", "fuzzy-v2", "fuzzy-v3-argmax"])
def test_prints_figure4_letters_and_the_ball(method, csv_file, capsys) -> None:
    assert main(["predict", str(csv_file), "--method", method]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert len(lines) == 2
    assert labels_to_letters(BALL_BEFORE_WALL[1])[0] in lines[0]
    assert "ball 31.5 centre" in lines[0]
    assert labels_to_letters(GOAL_BETWEEN_WALLS[1])[0] in lines[1]
    assert "no ball" in lines[1]


def test_npz_in_csv_out(npz_file, tmp_path, frames) -> None:
    out = tmp_path / "labels.csv"
    assert main(["predict", str(npz_file), "--method", "fuzzy-v1", "--out", str(out)]) == 0
    labels = np.loadtxt(out, delimiter=",", dtype=int)
    np.testing.assert_array_equal(labels, np.stack([BALL_BEFORE_WALL[1], GOAL_BETWEEN_WALLS[1]]))


def test_npz_out(csv_file, tmp_path) -> None:
    out = tmp_path / "percept.npz"
    assert main(["predict", str(csv_file), "--method", "threshold", "--out", str(out)]) == 0
    with np.load(out, allow_pickle=False) as data:
        assert data["labels"].shape == (2, 64)
        assert data["ball_extent"].tolist() == [[24, 39], [-1, -1]]
        assert str(data["method"]) == "threshold"


def test_model_file_is_used(csv_file, tmp_path, capsys) -> None:
    from linescan.perception.registry import make_recogniser

    model = tmp_path / "model.json"
    # threshold2 = 0.5 makes the 0.55-grey ball of the first frame a wall.
    make_recogniser("threshold", threshold2=0.5).save(model)
    assert main(["predict", str(csv_file), "--method", "threshold"]) == 0
    assert "ball 31.5" in capsys.readouterr().out.splitlines()[0]
    assert main(["predict", str(csv_file), "--model", str(model)]) == 0
    alone = capsys.readouterr().out
    assert "no ball" in alone.splitlines()[0]
    assert main(["predict", str(csv_file), "--method", "threshold", "--model", str(model)]) == 0
    assert capsys.readouterr().out == alone
    assert main(["predict", str(csv_file), "--method", "fuzzy-v2", "--model", str(model)]) == 2
    assert "holds method 'threshold'" in capsys.readouterr().err


@pytest.mark.parametrize(
    ("content", "match"),
    [("1,2,3\n", "64"), ("a" * 64 + "\n", ""), (",".join(["300"] * 64) + "\n", "")],
)
def test_bad_data_is_one_clear_error(tmp_path, content, match, capsys) -> None:
    path = tmp_path / "bad.csv"
    path.write_text(content)
    assert main(["predict", str(path), "--method", "threshold"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("linescan predict: error:") and "bad.csv" in err and match in err


def test_bad_out_suffix_and_missing_file(csv_file, tmp_path, capsys) -> None:
    out = tmp_path / "labels.txt"
    assert main(["predict", str(csv_file), "--method", "threshold", "--out", str(out)]) == 2
    assert not out.exists()
    assert main(["predict", str(tmp_path / "none.npz"), "--method", "threshold"]) == 2
    assert "error" in capsys.readouterr().err
