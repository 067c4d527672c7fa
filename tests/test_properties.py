"""Hypothesis properties of every public entry point: valid input gives a well-formed answer,
the same seed the same bytes, and any input at all gives an answer or a linescan error.
"""

from __future__ import annotations

import json
import math
import tempfile
from functools import cache
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from linescan.data import FrameSet, load_frames, save_csv, save_npz
from linescan.errors import DataFileError, LinescanError
from linescan.evaluation.metrics import score_frames, summarise
from linescan.perception import RECOGNISERS, Recogniser, load_recogniser, make_recogniser
from linescan.play.datasets import generate
from linescan.representations.percept import Percept
from linescan.validation import as_scanlines
from linescan.world import render, sample_robot_poses
from recogniser_scenes import BALL_BEFORE_WALL, GOAL_BETWEEN_WALLS

FAST = settings(max_examples=15, deadline=None, suppress_health_check=[HealthCheck.too_slow])

frames_u8 = st.integers(1, 4).flatmap(
    lambda n: arrays(np.uint8, (n, 64), elements=st.integers(0, 255))
)
label_rows = st.integers(1, 4).flatmap(
    lambda n: arrays(np.int8, (n, 64), elements=st.integers(0, 3))
)
seeds = st.integers(0, 2**32)


@cache
def fitted(name: str) -> Recogniser:
    """Each recogniser fitted once on two hand-made frames (kept small for speed)."""
    small = {"neural": {"n_epochs": 20}, "neuro-fuzzy": {"n_steps": 20}}.get(name, {})
    scanlines = np.stack([BALL_BEFORE_WALL[0], GOAL_BETWEEN_WALLS[0]])
    labels = np.stack([BALL_BEFORE_WALL[1], GOAL_BETWEEN_WALLS[1]])
    return make_recogniser(name, **small).fit(scanlines, labels)


def _check_percept(percept: Percept, n: int) -> None:
    assert len(percept) == n
    seen = percept.ball_seen
    centre = percept.ball_centre
    assert np.all(np.isnan(centre[~seen]))
    assert np.all((centre[seen] >= 0) & (centre[seen] <= 63))
    if percept.labels is not None:
        assert percept.labels.shape == (n, 64)
        assert percept.labels.min() >= 0 and percept.labels.max() <= 3


@FAST
@given(seed=seeds, n=st.integers(1, 3), noise=seeds)
def test_render_is_well_formed_and_reproducible(seed: int, n: int, noise: int) -> None:
    pose = sample_robot_poses(n, seed)
    first, second = render(pose, rng=noise), render(pose, rng=noise)
    assert first.scanlines.shape == (n, 64) and first.scanlines.dtype == np.uint8
    assert first.scanlines.tobytes() == second.scanlines.tobytes()
    assert np.array_equal(first.labels, second.labels)


@settings(max_examples=4, deadline=None)
@given(seed=seeds, n=st.integers(1, 4))
def test_generate_gives_n_frames_and_the_same_bytes(seed: int, n: int) -> None:
    first, second = generate("paper-test", seed, n=n), generate("paper-test", seed, n=n)
    assert len(first) == n
    for name, array in first.arrays().items():
        assert array.tobytes() == getattr(second, name).tobytes(), name


@FAST
@given(scanlines=frames_u8, data=st.data())
def test_frame_files_round_trip(scanlines: np.ndarray, data: st.DataObject) -> None:
    labels = data.draw(arrays(np.int8, scanlines.shape, elements=st.integers(0, 3)))
    frames = FrameSet(scanlines, labels=labels)
    with tempfile.TemporaryDirectory() as folder:
        npz, csv, lab = (Path(folder) / n for n in ("a.npz", "a.csv", "a.labels.csv"))
        save_npz(frames, npz)
        save_csv(frames, csv, labels_path=lab)
        for loaded in (load_frames(npz), load_frames(csv, labels_path=lab)):
            np.testing.assert_array_equal(loaded.scanlines, scanlines)
            np.testing.assert_array_equal(loaded.labels, labels)


@FAST
@given(content=st.binary(max_size=300), suffix=st.sampled_from([".npz", ".csv"]))
def test_any_bytes_as_a_frame_file_load_or_give_a_data_file_error(
    content: bytes, suffix: str
) -> None:
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / f"x{suffix}"
        path.write_bytes(content)
        try:
            frames = load_frames(path)
        except DataFileError:
            return
        assert len(frames) >= 1


json_values = st.recursive(
    st.none() | st.booleans() | st.integers() | st.floats() | st.text(max_size=8),
    lambda inner: st.lists(inner, max_size=4) | st.dictionaries(st.text(max_size=8), inner),
    max_leaves=20,
)


@FAST
@given(
    method=st.sampled_from(list(RECOGNISERS)),
    params=st.dictionaries(st.text(max_size=12), json_values, max_size=3),
    state=st.dictionaries(st.text(max_size=12), json_values, max_size=3),
)
def test_any_model_json_loads_or_gives_a_data_file_error(
    method: str, params: dict, state: dict
) -> None:
    text = json.dumps(
        {"format": "linescan-recogniser/2", "method": method, "params": params, "state": state}
    )
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "m.json"
        path.write_text(text)
        try:
            recogniser = load_recogniser(path)
        except DataFileError:
            return
        assert recogniser.name == method


@FAST
@given(mutation=st.sampled_from(["drop", "scale", "nan", "reshape"]), key=st.integers(0, 10))
def test_a_mutated_learned_state_loads_or_gives_a_data_file_error(mutation: str, key: int) -> None:
    for name in ("neural", "neuro-fuzzy"):
        data = fitted(name).to_dict()
        keys = sorted(data["state"])
        target = keys[key % len(keys)]
        value = data["state"][target]
        if mutation == "drop":
            del data["state"][target]
        elif isinstance(value, dict):
            arr = np.asarray(value["ndarray"], dtype=float)
            arr = {"scale": arr * 1e12, "nan": arr * np.nan, "reshape": arr.reshape(-1)}[mutation]
            value["ndarray"] = arr.tolist()
        else:
            data["state"][target] = {"scale": value * 1e12, "nan": math.nan, "reshape": [value]}[
                mutation
            ]
        cls = type(fitted(name))
        try:
            loaded = cls.from_dict(data)
        except DataFileError:
            continue
        assert loaded.is_fitted()


@pytest.mark.parametrize("name", list(RECOGNISERS))
@FAST
@given(scanlines=frames_u8)
def test_every_recogniser_predicts_well_formed_and_survives_a_file(
    name: str, scanlines: np.ndarray
) -> None:
    recogniser = fitted(name)
    percept = recogniser.predict(scanlines)
    _check_percept(percept, scanlines.shape[0])
    with tempfile.TemporaryDirectory() as folder:
        recogniser.save(Path(folder) / "m.json")
        again = load_recogniser(Path(folder) / "m.json").predict(scanlines)
    np.testing.assert_array_equal(again.ball_seen, percept.ball_seen)
    np.testing.assert_array_equal(again.ball_centre, percept.ball_centre)


@pytest.mark.parametrize("name", list(RECOGNISERS))
@FAST
@given(scanlines=frames_u8)
def test_float_forms_of_the_grey_levels_give_the_same_answer(
    name: str, scanlines: np.ndarray
) -> None:
    recogniser = fitted(name)
    reference = recogniser.predict(scanlines)
    for form in ((scanlines / np.float32(255)).astype(np.float32), scanlines * (1 / 255)):
        percept = recogniser.predict(form)
        np.testing.assert_array_equal(percept.ball_seen, reference.ball_seen)
        if reference.labels is not None:
            np.testing.assert_array_equal(percept.labels, reference.labels)


@FAST
@given(truth=label_rows, data=st.data())
def test_metrics_lie_in_their_intervals(truth: np.ndarray, data: st.DataObject) -> None:
    answer = data.draw(arrays(np.int8, truth.shape, elements=st.integers(0, 3)))
    for metric in summarise(score_frames(truth, Percept.from_labels(answer))):
        assert 0 <= metric.k <= metric.n
        if metric.n == 0:
            assert math.isnan(metric.value)
        else:
            assert metric.low <= metric.value <= metric.high
            assert 0.0 <= metric.value <= 100.0


nested_numbers = st.recursive(
    st.integers(-300, 300) | st.floats(allow_nan=True) | st.booleans() | st.text(max_size=2),
    lambda inner: st.lists(inner, max_size=66),
    max_leaves=200,
)


@FAST
@given(value=nested_numbers)
def test_any_nesting_as_scanlines_gives_an_array_or_a_linescan_error(value: object) -> None:
    try:
        out = as_scanlines(value)
    except LinescanError:
        return
    assert out.ndim == 2 and out.shape[1] == 64
    assert out.min() >= 0.0 and out.max() <= 1.0


@pytest.mark.parametrize("name", ["neural", "neuro-fuzzy"])
@settings(max_examples=8, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(scanlines=frames_u8, data=st.data())
def test_fit_on_any_labelled_frames_fits_or_refuses_whole(
    name: str, scanlines: np.ndarray, data: st.DataObject
) -> None:
    labels = data.draw(arrays(np.int8, scanlines.shape, elements=st.integers(0, 3)))
    small = {"neural": {"n_epochs": 5}, "neuro-fuzzy": {"n_steps": 5}}[name]
    recogniser = make_recogniser(name, **small)
    try:
        recogniser.fit(scanlines, labels)
    except LinescanError:
        assert recogniser.learned_state() == {}
        return
    recogniser.check_state()
    _check_percept(recogniser.predict(scanlines), scanlines.shape[0])
