"""The scene a caller hands in (linescan.world.scene) and the ray caster under trace and render."""

from __future__ import annotations

import numpy as np
import pytest

from linescan.errors import InputError
from linescan.optics import pixel_angles
from linescan.world import DEFAULT_WORLD, camera_position, trace
from linescan.world.rays import cast_rays
from linescan.world.scene import as_rows, check_frames, first_frame, object_rows

W = DEFAULT_WORLD


def test_one_row_is_a_batch_of_one_and_broadcasts_to_the_frames() -> None:
    assert as_rows([0.1, 0.2, 0.3], 3, "robot_pose").shape == (1, 3)
    rows = as_rows([0.1, 0.2], 2, "ball_xy", 4)
    np.testing.assert_array_equal(rows, np.tile([0.1, 0.2], (4, 1)))
    with pytest.raises(InputError, match=r"^ball_xy has 3 rows but robot_pose has 4$"):
        as_rows(np.zeros((3, 2)), 2, "ball_xy", 4)
    with pytest.raises(InputError, match=r"^avoid has 3 rows but n is 4$"):
        as_rows(np.zeros((3, 3)), 3, "avoid", 4, against="n is {n}")
    with pytest.raises(InputError, match=r"must have shape \(2,\) or \(N, 2\); got \(3, 3\)"):
        as_rows(np.zeros((3, 3)), 2, "ball_xy")
    with pytest.raises(InputError, match="ball_xy must be numbers"):
        as_rows([["a", "b"]], 2, "ball_xy")


def test_an_object_row_is_all_numbers_or_all_nan() -> None:
    none = object_rows(None, 2, "ball_xy", 3)
    assert none.shape == (3, 2) and np.all(np.isnan(none))
    rows = object_rows([[0.1, 0.2], [np.nan, np.nan]], 2, "ball_xy", 2)
    np.testing.assert_array_equal(rows[0], [0.1, 0.2])
    with pytest.raises(InputError, match=r"^ball_xy of frame 1 mixes numbers and NaN"):
        object_rows([[0.1, 0.2], [np.nan, 0.2]], 2, "ball_xy", 2)
    with pytest.raises(InputError, match=r"^ball_xy of frame 0 holds infinity"):
        object_rows([[np.inf, 0.2], [0.1, 0.2]], 2, "ball_xy", 2)


def test_first_frame_is_the_first_row_holding_a_true() -> None:
    assert first_frame(np.array([[False, False], [False, True], [True, True]])) == 1
    assert first_frame(np.array([False, False, True])) == 2
    assert first_frame(np.zeros((3, 2), dtype=bool)) == 0


def test_check_frames_gives_the_scene_of_every_frame() -> None:
    pose, ball, opponent, omega = check_frames(
        [0.1, 0.2, 0.5], [0.3, 0.1], None, 3.0, W, clamp=False
    )
    assert (pose.shape, ball.shape, opponent.shape, omega.shape) == ((1, 3), (1, 2), (1, 3), (1,))
    assert np.all(np.isnan(opponent)) and omega[0] == 3.0
    with pytest.raises(InputError, match="overlaps the robot"):
        check_frames([0.1, 0.2, 0.5], [0.12, 0.2], None, None, W)
    with pytest.raises(InputError, match="faster than the motion blur"):
        check_frames([0.1, 0.2, 0.5], None, None, 50.0, W)


def test_cast_rays_is_what_trace_casts_and_nan_rows_are_no_object() -> None:
    pose = np.array([[0.1, 0.2, 0.5], [-0.3, -0.1, 2.5]])
    ball = np.array([[0.3, 0.1], [np.nan, np.nan]])
    seen = trace(pose, ball)
    angles = pixel_angles(W.camera)
    distance, labels, cos_inc = cast_rays(
        camera_position(pose), pose[:, 2:3], angles, ball, None, W
    )
    np.testing.assert_array_equal(distance, seen.distance)
    np.testing.assert_array_equal(labels, seen.labels)
    np.testing.assert_array_equal(cos_inc, seen.cos_incidence)
    alone = cast_rays(camera_position(pose[1:]), pose[1:, 2:3], angles, None, None, W)
    for part, whole in zip(alone, (distance, labels, cos_inc), strict=True):
        np.testing.assert_array_equal(part, whole[1:])
