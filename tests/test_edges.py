"""Edges and regions (section IV.1, Figure 5): filters, peaks, regions and their statistics."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

import oracles
from linescan.errors import InputError
from linescan.perception.edges import (
    FALLING_MASK,
    HAVE_NUMBA,
    RISING_MASK,
    edge_responses,
    find_regions,
    per_frame,
    resolve_backend,
)
from linescan.perception.registry import load_recogniser, make_recogniser
from linescan.validation import as_scanlines
from recogniser_scenes import (
    BALL_AT_BORDER,
    BALL_BEFORE_WALL,
    FLAT_WALL,
    GOAL_BETWEEN_WALLS,
    REGION_METHODS,
    SPLIT_BALL,
    random_frames,
)

BACKENDS = ["python", "numba"] if HAVE_NUMBA else ["python"]
frames_strategy = arrays(np.uint8, st.tuples(st.integers(1, 6), st.just(64)))


def test_masks_are_the_texts() -> None:
    assert RISING_MASK.tolist() == [-1, -1, 1, 1]
    assert FALLING_MASK.tolist() == [1, 1, -1, -1]


@pytest.mark.parametrize("backend", BACKENDS)
def test_response_is_the_mask_over_offsets_minus1_to_2(backend: str) -> None:
    rng = np.random.default_rng(0)
    # Grey levels: floats are read as the nearest level (validation.round_to_grey_levels).
    x = rng.integers(0, 256, size=(5, 64)) / 255.0
    responses = edge_responses(x, backend=backend)
    padded = np.pad(x, ((0, 0), (1, 2)), mode="edge")
    for i in range(64):
        expected = padded[:, i : i + 4] @ RISING_MASK
        np.testing.assert_allclose(responses.rising[:, i], expected, atol=1e-15)
    np.testing.assert_array_equal(responses.falling, -responses.rising)


@pytest.mark.parametrize("backend", BACKENDS)
def test_a_step_is_one_edge_between_its_two_pixels(backend: str) -> None:
    x = np.r_[np.full(30, 0.2), np.full(34, 0.6)]  # grey levels 51 and 153
    e = edge_responses(x, backend=backend)
    assert np.flatnonzero(e.rising_edges[0]).tolist() == [29]
    assert not e.falling_edges.any()
    assert e.rising[0, 29] == pytest.approx(0.8)  # a step of h peaks at 2h
    e = edge_responses(x[::-1], backend=backend)
    assert np.flatnonzero(e.falling_edges[0]).tolist() == [33]
    assert not e.rising_edges.any()


@pytest.mark.parametrize("backend", BACKENDS)
def test_threshold_drops_small_peaks(backend: str) -> None:
    x = np.r_[np.full(20, 0.5), np.full(20, 0.55), np.full(24, 0.9)]  # steps 0.05, 0.35
    low = edge_responses(x, edge_threshold=0.0, backend=backend)
    high = edge_responses(x, edge_threshold=0.2, backend=backend)
    assert np.flatnonzero(low.rising_edges[0]).tolist() == [19, 39]
    assert np.flatnonzero(high.rising_edges[0]).tolist() == [39]


@pytest.mark.parametrize("backend", BACKENDS)
def test_regions_of_a_goal_between_walls(backend: str) -> None:
    x = as_scanlines(GOAL_BETWEEN_WALLS[0])
    regions = find_regions(x, backend=backend)
    assert regions.first.tolist() == [0, 20, 44]
    assert regions.last.tolist() == [19, 43, 63]
    assert regions.width.tolist() == [20, 24, 20]
    assert regions.centre.tolist() == [9.5, 31.5, 53.5]
    np.testing.assert_allclose(regions.mean, [204 / 255, 20 / 255, 204 / 255])
    np.testing.assert_allclose(regions.std, [5 / 255, 2 / 255, 5 / 255])
    assert (regions.n_rising.tolist(), regions.n_falling.tolist()) == ([1], [1])
    assert regions.n_regions.tolist() == [2]  # 1 + max(rising, falling): wall and goal


@pytest.mark.parametrize(
    ("scene", "n_segments", "n_regions"),
    [
        (FLAT_WALL, 1, 1),
        (GOAL_BETWEEN_WALLS, 3, 2),
        (BALL_BEFORE_WALL, 3, 2),
        (BALL_AT_BORDER, 2, 2),  # "some regions are enclosed by just one edge"
        (SPLIT_BALL, 4, 3),
    ],
)
def test_number_of_regions_is_the_greater_edge_count(scene, n_segments, n_regions) -> None:
    regions = find_regions(as_scanlines(scene[0]))
    assert regions.n_segments.tolist() == [n_segments]
    assert regions.n_regions.tolist() == [n_regions]


def test_bad_arguments() -> None:
    with pytest.raises(InputError, match="edge_threshold"):
        edge_responses(np.zeros(64), edge_threshold=-1)
    with pytest.raises(InputError, match="backend"):
        edge_responses(np.zeros(64), backend="cuda")
    with pytest.raises(InputError, match="shape"):
        edge_responses(np.zeros(63))
    with pytest.raises(InputError, match="shape"):
        find_regions(np.zeros(64))
    assert resolve_backend("python") == "python"
    with pytest.raises(InputError, match="backend"):
        resolve_backend("numpy")  # the numpy twins are gone: one kernel, compiled or not


@settings(max_examples=60, deadline=None)
@given(frames_strategy, st.floats(0.0, 1.0))
def test_regions_tile_the_image(frames: np.ndarray, threshold: float) -> None:
    regions = find_regions(as_scanlines(frames), threshold)
    starts = regions.frame_start[:-1]
    ends = regions.frame_start[1:] - 1
    assert (regions.first[starts] == 0).all() and (regions.last[ends] == 63).all()
    assert per_frame(np.add, regions.width, regions).tolist() == [64] * len(frames)
    inner = np.ones(regions.first.size, dtype=bool)
    inner[starts] = False
    assert (regions.first[inner] == regions.last[np.flatnonzero(inner) - 1] + 1).all()
    pixel = np.arange(64)
    for n in range(len(frames)):
        r = regions.pixel_region[n]
        assert ((regions.first[r] <= pixel) & (pixel <= regions.last[r])).all()
        assert (regions.frame[r] == n).all()
    assert (regions.n_segments >= 1).all()
    assert (regions.n_segments == 1 + regions.n_rising + regions.n_falling).all()


@settings(max_examples=60, deadline=None)
@given(frames_strategy)
def test_region_statistics_match_numpy(frames: np.ndarray) -> None:
    x = as_scanlines(frames)
    regions = find_regions(x)
    for k in range(regions.first.size):
        pixels = x[regions.frame[k], regions.first[k] : regions.last[k] + 1]
        assert regions.mean[k] == pytest.approx(pixels.mean(), abs=1e-12)
        assert regions.std[k] == pytest.approx(pixels.std(), abs=1e-12)


@settings(max_examples=60, deadline=None)
@given(frames_strategy, st.floats(0.0, 1.0))
def test_kernels_agree_exactly_with_the_numpy_oracle(frames: np.ndarray, threshold: float) -> None:
    x = as_scanlines(frames)
    expected = oracles.regions(x, threshold)
    for backend in BACKENDS:
        found = find_regions(x, threshold, backend)
        for field, value in expected.items():
            np.testing.assert_array_equal(getattr(found, field), value, err_msg=field)
        rising, rising_edges, falling_edges = oracles.edges(x, threshold)
        responses = edge_responses(x, threshold, backend)
        np.testing.assert_array_equal(responses.rising, rising)
        np.testing.assert_array_equal(responses.rising_edges, rising_edges)
        np.testing.assert_array_equal(responses.falling_edges, falling_edges)


@settings(max_examples=40, deadline=None)
@given(frames_strategy)
def test_batch_equals_frame_by_frame(frames: np.ndarray) -> None:
    x = as_scanlines(frames)
    batch = find_regions(x)
    for n in range(len(frames)):
        one = find_regions(x[n : n + 1])
        sl = slice(batch.frame_start[n], batch.frame_start[n + 1])
        np.testing.assert_array_equal(one.mean, batch.mean[sl])
        np.testing.assert_array_equal(one.first, batch.first[sl])


# -- the recognisers that label regions: the contract they share -----------------------------


@pytest.mark.parametrize("method", REGION_METHODS)
def test_uint8_and_float_one_frame_and_batch_agree(method: str) -> None:
    frames = random_frames(np.random.default_rng(1), 20)
    rec = make_recogniser(method)
    batch = rec.predict(frames).labels
    np.testing.assert_array_equal(rec.predict(frames / 255.0).labels, batch)
    np.testing.assert_array_equal(rec.predict(frames[3]).labels, batch[3:4])
    for n in range(len(frames)):
        np.testing.assert_array_equal(rec.predict(frames[n : n + 1]).labels, batch[n : n + 1])


@pytest.mark.parametrize("method", REGION_METHODS)
@pytest.mark.parametrize(
    ("bad", "match"),
    [
        (np.zeros(63), "shape"),
        (np.zeros((2, 3, 64)), "shape"),
        (np.full(64, "a"), "dtype"),
        (np.zeros(64, dtype=bool), "dtype"),
        (np.r_[np.nan, np.zeros(63)], "NaN"),
        (np.full(64, 1.5), r"\[0, 1\]"),
        (np.full(64, 300), "0..255"),
        (np.full(64, -1), "0..255"),
    ],
)
def test_bad_input_is_an_input_error(method: str, bad: np.ndarray, match: str) -> None:
    with pytest.raises(InputError, match=match):
        make_recogniser(method).predict(bad)


@pytest.mark.parametrize("method", REGION_METHODS)
def test_save_and_load_give_identical_predictions(method: str, tmp_path) -> None:
    frames = random_frames(np.random.default_rng(2), 50)
    rec = make_recogniser(method, edge_threshold=0.15)
    rec.save(tmp_path / "model.json")
    loaded = load_recogniser(tmp_path / "model.json")
    assert loaded.name == method and loaded.get_params() == rec.get_params()
    np.testing.assert_array_equal(loaded.predict(frames).labels, rec.predict(frames).labels)


@pytest.mark.parametrize("method", REGION_METHODS)
@settings(max_examples=30, deadline=None)
@given(frames=frames_strategy)
def test_labels_are_wall_ball_or_goal_and_backends_agree(method: str, frames) -> None:
    labels = make_recogniser(method, backend="python").predict(frames).labels
    assert labels.shape == frames.shape and labels.min() >= 0 and labels.max() <= 2
    if HAVE_NUMBA:
        other = make_recogniser(method, backend="numba").predict(frames).labels
        np.testing.assert_array_equal(other, labels)
