"""Saved recognisers: round trips, and one clear error for each kind of bad file or parameter."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from linescan.cli import main
from linescan.errors import DataFileError, InputError
from linescan.jit import HAVE_NUMBA
from linescan.perception import RECOGNISERS, load_recogniser, make_recogniser
from recogniser_scenes import BALL_BEFORE_WALL, GOAL_BETWEEN_WALLS

FRAMES = np.stack([BALL_BEFORE_WALL[0], GOAL_BETWEEN_WALLS[0]])
LABELS = np.stack([BALL_BEFORE_WALL[1], GOAL_BETWEEN_WALLS[1]])


def _fitted(name: str):
    params = {"n_epochs": 50} if name == "neural" else {}
    return make_recogniser(name, **params).fit(FRAMES, LABELS)


@pytest.mark.parametrize("name", list(RECOGNISERS))
def test_every_recogniser_round_trips(name: str, tmp_path: Path) -> None:
    original = _fitted(name)
    original.save(tmp_path / "m.json")
    loaded = load_recogniser(tmp_path / "m.json")
    assert loaded.name == name and loaded.get_params() == original.get_params()
    a, b = original.predict(FRAMES), loaded.predict(FRAMES)
    np.testing.assert_array_equal(a.ball_seen, b.ball_seen)
    np.testing.assert_array_equal(a.ball_centre, b.ball_centre)


def _neural_file(tmp_path: Path, edit) -> Path:
    data = _fitted("neural").to_dict()
    edit(data)
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(data))
    return path


BAD_NEURAL = {
    "wrong weight shape": (
        lambda d: d["state"]["hidden_weights_"].update(ndarray=[[0.0, 1.0]]),
        "hidden_weights_ must have shape (65, 4)",
    ),
    "unknown dtype": (lambda d: d["state"]["output_weights_"].update(dtype="bogus"), "malformed"),
    "params not an object": (lambda d: d.update(params=[1, 2]), "must be JSON objects"),
    "state not an object": (lambda d: d.update(state=[1, 2]), "must be JSON objects"),
    "no state": (lambda d: d.update(state={}), "holds no state"),
    "bad presence threshold": (
        lambda d: d["params"].update(presence_threshold="x"),
        "presence_threshold must be a number",
    ),
    "NaN weights": (
        lambda d: d["state"]["output_weights_"].update(ndarray=[[float("nan")] * 2] * 5),
        "finite",
    ),
}


@pytest.mark.parametrize("case", sorted(BAD_NEURAL))
def test_bad_neural_file_is_one_clear_error(case: str, tmp_path: Path, capsys) -> None:
    edit, words = BAD_NEURAL[case]
    path = _neural_file(tmp_path, edit)
    with pytest.raises(DataFileError, match=r"bad\.json") as info:
        load_recogniser(path)
    assert words in str(info.value)
    np.savetxt(tmp_path / "s.csv", FRAMES, fmt="%d", delimiter=",")
    assert main(["predict", str(tmp_path / "s.csv"), "--model", str(path)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and words in err


def test_bad_region_parameters_in_a_file(tmp_path: Path) -> None:
    data = make_recogniser("threshold").to_dict()
    data["params"]["edge_threshold"] = "abc"
    (tmp_path / "t.json").write_text(json.dumps(data))
    with pytest.raises(DataFileError, match="edge_threshold must be a number"):
        load_recogniser(tmp_path / "t.json")


@pytest.mark.parametrize(
    ("name", "params", "words"),
    [
        ("threshold", {"edge_threshold": "abc"}, "edge_threshold must be a number"),
        ("threshold", {"edge_threshold": -0.1}, "edge_threshold must be >= 0"),
        ("threshold", {"threshold2": float("nan")}, "threshold2 must be finite"),
        ("threshold-std", {"std_scale": 0}, "std_scale must be > 0"),
        ("fuzzy-v2", {"std_max": -1.0}, "std_max must be > 0"),
        ("fuzzy-v2", {"std_max": 0.0}, "std_max must be > 0"),
        ("fuzzy-v2", {"mean_max": float("nan")}, "mean_max must be finite"),
        ("fuzzy-v2", {"version": 4}, "version must be one of"),
        ("fuzzy-v2", {"defuzzify": "centroid"}, "defuzzify must be one of"),
        ("fuzzy-v2", {"backend": "gpu"}, "backend must be one of"),
    ],
)
@pytest.mark.parametrize("backend", ["python", "numba"] if HAVE_NUMBA else ["python"])
def test_bad_hyper_parameters_are_refused_on_every_backend(name, params, words, backend) -> None:
    params = {"backend": backend, **params}
    with pytest.raises(InputError, match=words):
        make_recogniser(name, **params).predict(FRAMES)
