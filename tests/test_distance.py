"""The ball's distance from its extent: noiseless renders at known distances, cut balls, the
percept it is attached to, and bad input."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from linescan.errors import InputError
from linescan.labels import DistanceClass
from linescan.optics import pixel_angles
from linescan.perception import make_recogniser
from linescan.perception.distance import (
    DEFAULT_BALL_DISTANCE,
    BallDistanceSpec,
    attach_ball_distance,
    estimate_ball_distance,
)
from linescan.representations.percept import Percept
from linescan.world import DEFAULT_WORLD, camera_position, render

DISTANCES = np.array([0.12, 0.15, 0.20, 0.25, 0.30, 0.35, 0.40, 0.60])


def _straight_ahead(distance: np.ndarray, bearing: float = 0.0):
    pose = np.zeros((distance.size, 3))
    pose[:, 0] = -0.4
    cam = camera_position(pose)
    offset = np.stack([np.cos(bearing) * distance, np.sin(bearing) * distance], axis=1)
    return render(pose, cam + offset, noiseless=True)


def test_the_spec_is_the_world_s_ball_and_camera() -> None:
    spec = DEFAULT_BALL_DISTANCE
    assert spec.ball_diameter == 0.066 and spec.ball_centre_height == 0.033
    assert spec.camera_height == 0.040 and spec.n_pixels == 64
    assert spec.fov == pytest.approx(math.radians(36.0))
    assert spec.slice_radius == pytest.approx(DEFAULT_WORLD.ball_slice_radius, rel=1e-12)
    assert spec.slice_radius == pytest.approx(0.032249, abs=1e-6)


def test_noiseless_balls_at_known_distances() -> None:
    shot = _straight_ahead(DISTANCES)
    found = estimate_ball_distance(shot.ball_extent)
    np.testing.assert_array_equal(
        shot.ball_extent,
        [[5, 58], [10, 53], [16, 47], [19, 44], [21, 42], [23, 40], [24, 39], [27, 36]],
    )
    np.testing.assert_allclose(
        found.distance,
        [0.12197, 0.14793, 0.20111, 0.24643, 0.29053, 0.35437, 0.39832, 0.63603],
        atol=5e-6,
    )
    np.testing.assert_array_equal(found.distance, found.upper_bound)
    assert not found.cut.any()
    # 0.15 m reads 0.148: just inside near, as a half-pixel quantisation allows
    np.testing.assert_array_equal(found.distance_class, [0, 0, 1, 1, 1, 1, 1, 2])


@pytest.mark.parametrize("bearing", [0.0, 0.12, -0.2])
def test_the_true_distance_lies_within_the_pixel_quantisation(bearing: float) -> None:
    distance = np.linspace(0.12, 0.85, 40) if bearing == 0.0 else np.linspace(0.3, 0.8, 30)
    shot = _straight_ahead(distance, bearing)
    extent = shot.ball_extent
    whole = (extent[:, 0] > 0) & (extent[:, 1] < 63)
    assert whole.sum() >= 25
    angles = pixel_angles(DEFAULT_BALL_DISTANCE)
    first, last = extent[whole, 0], extent[whole, 1]
    widest = angles[first - 1] - angles[last + 1]  # the true width is below this ...
    narrowest = angles[first] - angles[last]  # ... and above this
    r = DEFAULT_BALL_DISTANCE.slice_radius
    d = distance[whole]
    assert np.all(d >= r / np.sin(widest / 2) - 1e-12) and np.all(d <= r / np.sin(narrowest / 2))
    found = estimate_ball_distance(extent[whole]).distance
    assert np.all((found >= r / np.sin(widest / 2)) & (found <= r / np.sin(narrowest / 2)))


def test_a_ball_cut_by_the_border_gives_a_bound_not_a_distance() -> None:
    near = _straight_ahead(np.array([0.08]))  # wider than the image: cut on both sides
    found = estimate_ball_distance(near.ball_extent)
    assert near.ball_extent.tolist() == [[0, 63]]
    assert np.isnan(found.distance[0]) and found.cut[0]
    assert found.upper_bound[0] == pytest.approx(0.10436, abs=5e-6) and found.upper_bound[0] >= 0.08
    assert found.distance_class[0] == DistanceClass.NEAR  # the bound alone says near
    side = _straight_ahead(np.array([0.30]), bearing=0.30)  # half out of the left border
    found = estimate_ball_distance(side.ball_extent)
    assert side.ball_extent.tolist() == [[0, 12]]
    assert np.isnan(found.distance[0]) and found.upper_bound[0] == pytest.approx(0.52225, abs=5e-6)
    assert found.distance_class[0] == DistanceClass.UNKNOWN


def test_unseen_balls_and_one_frame() -> None:
    found = estimate_ball_distance(np.array([[-1, -1], [30, 33]]))
    assert np.isnan(found.distance[0]) and np.isnan(found.upper_bound[0]) and not found.cut[0]
    assert found.distance_class.tolist() == [DistanceClass.UNKNOWN, DistanceClass.FAR]
    assert estimate_ball_distance(np.array([30, 33])).distance.shape == (1,)


def test_a_smaller_ball_reads_nearer() -> None:
    small = BallDistanceSpec(ball_diameter=0.05, ball_centre_height=0.025, camera_height=0.03)
    extent = np.array([[20, 43]])
    assert (
        estimate_ball_distance(extent, small).distance[0]
        < (estimate_ball_distance(extent).distance[0])
    )


@pytest.mark.parametrize(
    ("extent", "match"),
    [
        (np.zeros((2, 3), int), "shape"),
        (np.array([[1.0, 2.0]]), "integers"),
        (np.array([[5, 3]]), "neither"),
        (np.array([[-1, 4]]), "neither"),
        (np.array([[0, 64]]), "neither"),
    ],
)
def test_bad_extents_are_refused(extent: np.ndarray, match: str) -> None:
    with pytest.raises(InputError, match=match):
        estimate_ball_distance(extent)


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"ball_diameter": 0.0}, "ball_diameter"),
        ({"camera_height": 0.08}, "miss the ball"),
        ({"fov": 4.0}, "fov"),
        ({"fov": float("nan")}, "fov"),
        ({"n_pixels": 0}, "n_pixels"),
    ],
)
def test_bad_specs_are_refused(kwargs: dict, match: str) -> None:
    with pytest.raises(InputError, match=match):
        BallDistanceSpec(**kwargs)


def test_attached_to_every_percept_with_a_ball_extent() -> None:
    labels = np.zeros((2, 64), np.int8)
    labels[0, 24:40] = 1
    percept = attach_ball_distance(Percept.from_labels(labels))
    assert percept.ball_distance[0] == pytest.approx(0.39832, abs=5e-6)
    assert np.isnan(percept.ball_distance[1])
    assert percept.distance_class.tolist() == [DistanceClass.MIDDLE, DistanceClass.UNKNOWN]
    given = replace(Percept.from_labels(labels), distance_class=np.array([2, -1], np.int8))
    assert attach_ball_distance(given).distance_class.tolist() == [2, -1]  # kept
    centre_only = Percept(ball_seen=np.array([True]), ball_centre=np.array([3.0]))
    assert attach_ball_distance(centre_only) is centre_only
    shot = _straight_ahead(np.array([0.25]))
    predicted = make_recogniser("threshold").predict(shot.scanlines)
    assert predicted.ball_distance is not None and predicted.ball_distance.shape == (1,)


def test_predict_prints_the_distance() -> None:
    from linescan.cli.predict import format_percept

    labels = np.zeros((3, 64), np.int8)
    labels[0, 24:40] = 1
    labels[1, 0:10] = 1
    lines = format_percept(attach_ball_distance(Percept.from_labels(labels)))
    assert lines[0].endswith("ball 31.5 centre 0.398 m")
    assert lines[1].endswith("ball  4.5 left cut") and lines[2].endswith("no ball")
