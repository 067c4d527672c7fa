"""Ray casting, the pinhole camera and pose sampling, on hand-computed scenes."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

import oracles
from linescan.errors import InputError
from linescan.labels import Label
from linescan.optics import angle_to_pixel, pixel_angles, pixel_edges
from linescan.world import (
    DEFAULT_WORLD,
    camera_position,
    disc_fits,
    field_contains,
    goal_box_contains,
    outline_contains,
    sample_ball_positions,
    sample_robot_poses,
    trace,
)

W = DEFAULT_WORLD
CAM = W.camera  # the K213 as mounted
HALF_FOV = math.radians(18.0)
OFFSET = 0.013  # camera ahead of the robot's centre
SLICE_R = math.sqrt(0.033**2 - 0.007**2)


def spec_angles() -> np.ndarray:
    i = np.arange(64)
    return np.arctan((31.5 - i) / 32.0 * math.tan(HALF_FOV))


# --- the camera -------------------------------------------------------------------------------


def test_pixel_angles_follow_the_pinhole_formula() -> None:
    angles = pixel_angles(CAM)
    np.testing.assert_allclose(angles, spec_angles(), rtol=0, atol=1e-15)
    assert angles[0] > 0 > angles[63]  # pixel 0 is the left end
    assert np.all(np.diff(angles) < 0)
    np.testing.assert_allclose(angles, -angles[::-1])


def test_pixel_edges_span_the_field_of_view() -> None:
    edges = pixel_edges(CAM)
    assert edges.shape == (65,)
    np.testing.assert_allclose([edges[0], edges[-1]], [HALF_FOV, -HALF_FOV])
    # Pixels are narrower towards the borders: pinhole, not evenly spaced.
    widths = -np.diff(edges)
    assert widths[0] < widths[31]


def test_angle_to_pixel_inverts_the_pinhole_map() -> None:
    np.testing.assert_allclose(angle_to_pixel(pixel_angles(CAM), CAM), np.arange(64) + 0.5)
    np.testing.assert_allclose(angle_to_pixel(pixel_edges(CAM), CAM), np.arange(65), atol=1e-12)


def test_guard_pixels_continue_the_grid() -> None:
    guarded = pixel_angles(CAM, guard=3)
    assert guarded.shape == (70,)
    np.testing.assert_allclose(guarded[3:67], pixel_angles(CAM))


def test_camera_sits_ahead_of_the_centre() -> None:
    cam = camera_position(np.array([[0.1, -0.2, math.pi / 2]]))
    np.testing.assert_allclose(cam, [[0.1, -0.2 + OFFSET]], atol=1e-15)


# --- the goal ---------------------------------------------------------------------------------


@pytest.mark.parametrize("heading", [0.0, math.pi])
def test_centre_spot_facing_a_goal_sees_exactly_the_mouth(heading: float) -> None:
    # From the centre spot, ray i meets the end wall at |y| = (0.525 - 0.013)·|tan φ_i|; it enters
    # the 0.30 m mouth when that is ≤ 0.15.
    tan_phi = np.tan(spec_angles())
    expected_goal = np.abs((0.525 - OFFSET) * tan_phi) <= 0.15
    assert 0 < expected_goal.sum() < 64
    out = trace([0.0, 0.0, heading])
    np.testing.assert_array_equal(out.labels[0] == Label.GOAL, expected_goal)
    assert np.all(out.labels[0][~expected_goal] == Label.WALL)
    # Inside the box the ray ends on the back wall (x = 0.595) or a side wall (|y| = 0.15).
    to_back = (0.525 + 0.07 - OFFSET) / np.cos(spec_angles())
    to_side = 0.15 / np.abs(np.sin(spec_angles()))
    np.testing.assert_allclose(
        out.distance[0][expected_goal], np.minimum(to_back, to_side)[expected_goal]
    )
    np.testing.assert_allclose(
        out.distance[0][~expected_goal], ((0.525 - OFFSET) / np.cos(spec_angles()))[~expected_goal]
    )


def test_end_wall_incidence_is_the_ray_angle() -> None:
    out = trace([0.0, 0.0, 0.0])
    wall = out.labels[0] == Label.WALL
    np.testing.assert_allclose(out.cos_incidence[0][wall], np.cos(spec_angles())[wall])


# --- the ball ---------------------------------------------------------------------------------


@pytest.mark.parametrize("distance", [0.08, 0.15, 0.3, 0.45])
def test_ball_straight_ahead_covers_its_angular_width(distance: float) -> None:
    half_width = math.asin(SLICE_R / distance)
    phi = spec_angles()
    assert np.min(np.abs(np.abs(phi) - half_width)) > 1e-6  # no ray grazes the edge
    out = trace([0.0, 0.0, 0.0], [OFFSET + distance, 0.0])
    expected = np.abs(phi) < half_width
    np.testing.assert_array_equal(out.labels[0] == Label.BALL, expected)
    # Entry distance along each ray, and the sphere's normal against the ray.
    root = np.sqrt(SLICE_R**2 - (distance * np.sin(phi[expected])) ** 2)
    np.testing.assert_allclose(out.distance[0][expected], distance * np.cos(phi[expected]) - root)
    np.testing.assert_allclose(out.cos_incidence[0][expected], root / 0.033)


def test_ball_in_front_of_the_goal_occludes_it() -> None:
    out = trace([0.0, 0.0, 0.0], [0.3, 0.0])
    labels = out.labels[0]
    ball = np.flatnonzero(labels == Label.BALL)
    goal = np.flatnonzero(labels == Label.GOAL)
    assert ball.size > 0 and goal.size > 0
    # The goal shows on both sides of the ball and nowhere behind it.
    assert goal.min() < ball.min() and goal.max() > ball.max()
    assert not np.any(labels[ball.min() : ball.max() + 1] != Label.BALL)
    assert np.all(out.distance[0][ball] < 0.3)


def test_ball_beside_the_robot_is_not_seen() -> None:
    out = trace([0.0, 0.0, 0.0], [0.0, 0.1])
    assert not np.any(out.labels == Label.BALL)


def test_ball_behind_the_robot_is_not_seen() -> None:
    out = trace([0.1, 0.0, 0.0], [-0.1, 0.0])
    assert not np.any(out.labels == Label.BALL)


# --- the cut corners --------------------------------------------------------------------------


def test_robot_facing_a_cut_corner_sees_the_corner_wall() -> None:
    pose = np.array([0.45, 0.27, math.pi / 4])
    assert field_contains(pose[:2], 0.0275 + 0.03)  # a valid sampled pose
    out = trace(pose)
    cam = camera_position(pose)
    ray = pose[2] + spec_angles()
    # The corner wall is x + y = 0.525 + 0.340 - 0.050.
    expected = (0.815 - cam[0] - cam[1]) / (np.cos(ray) + np.sin(ray))
    hit = cam + expected[:, None] * np.column_stack([np.cos(ray), np.sin(ray)])
    assert np.all(hit[:, 0] >= 0.475) and np.all(hit[:, 1] >= 0.29)  # on the cut segment
    assert np.all(out.labels == Label.WALL)
    np.testing.assert_allclose(out.distance[0], expected)
    np.testing.assert_allclose(out.cos_incidence[0], (np.cos(ray) + np.sin(ray)) / math.sqrt(2))


def test_walls_match_a_brute_force_segment_caster() -> None:
    # Bodies anywhere on the field, many just touching a wall (a cut corner included), and the
    # reviewer's pose whose rays leave through the corner wall beside the end wall they head for.
    rng = np.random.default_rng(7)
    radius = 0.0275
    cand = rng.uniform([-0.525, -0.34], [0.525, 0.34], size=(400_000, 2))
    on_field = field_contains(cand, radius)
    touching = on_field & ~field_contains(cand, radius + 0.001)
    near_corner = on_field & (np.abs(cand).sum(axis=1) > 0.815 - 0.15)
    centres = np.concatenate(
        [cand[on_field][:1000], cand[touching][:1500], cand[near_corner][:1500]]
    )
    poses = np.column_stack([centres, rng.uniform(-math.pi, math.pi, len(centres))])
    poses = np.concatenate([poses, [[0.45, -0.305, 0.3], [-0.45, 0.305, math.pi + 0.3]]])
    out = trace(poses)
    cam = camera_position(poses)
    dist, labels, cos_inc = oracles.brute_force_walls(cam, poses[:, 2:3] + spec_angles())
    np.testing.assert_array_equal(out.labels, labels)
    np.testing.assert_allclose(out.distance, dist, rtol=0, atol=1e-9)
    np.testing.assert_allclose(out.cos_incidence, cos_inc, rtol=0, atol=1e-9)


# --- a camera in a goal box --------------------------------------------------------------------

# Robots where a robot may drive beyond the playing area (Law 1(c): a 55 mm Khepera fits the
# 300 × 70 mm box): against the box's back wall facing each way, in its corner, across the
# mouth, and beside a post.
IN_THE_BOX = np.array(
    [
        [0.5675, 0.0, 0.0],  # against the back wall, facing it
        [0.5675, 0.0, math.pi / 2],  # against the back wall, facing a side
        [0.5675, 0.0, math.pi],  # against the back wall, facing the field
        [0.5675, 0.1225, 0.3],  # in the box's corner
        [0.53, -0.1, math.pi - 0.4],  # across the mouth, camera in the box
        [0.54, 0.05, -2.9],  # across the mouth, camera on the playing area
        [0.50, 0.13, 0.5],  # beside a post, camera beside the box's side
        [-0.5675, 0.0, math.pi],  # the other goal: facing its back
        [-0.5675, -0.05, 0.2],  # the other goal: facing across to the far one
    ]
)


def test_the_outline_is_the_playing_area_and_both_goal_boxes() -> None:
    pts = np.array(
        [
            [0.0, 0.0],
            [0.525, 0.15],  # a post
            [0.56, -0.15],  # a box's side
            [-0.595, 0.0],  # a box's back
            [-0.596, 0.0],  # behind it
            [0.55, 0.16],  # behind the end wall, beside the box
            [0.51, 0.32],  # beyond a cut corner
            [np.nan, 0.0],
        ]
    )
    np.testing.assert_array_equal(
        outline_contains(pts), [True, True, True, True, False, False, False, False]
    )


def test_walls_seen_from_a_goal_box_match_the_brute_force_caster() -> None:
    rng = np.random.default_rng(11)
    radius = 0.0275
    cand = rng.uniform([-0.6, -0.16], [0.6, 0.16], size=(200_000, 2))
    beyond = disc_fits(cand, radius) & ~field_contains(cand, radius)
    centres = cand[beyond][:3000]
    poses = np.column_stack([centres, rng.uniform(-math.pi, math.pi, len(centres))])
    poses = np.concatenate([poses, IN_THE_BOX])
    cam = camera_position(poses)
    in_box = goal_box_contains(cam, 0.0)
    assert in_box.sum() > 1000 and (~in_box).sum() > 500  # both kinds of camera tried
    out = trace(poses)
    dist, labels, cos_inc = oracles.brute_force_walls(cam, poses[:, 2:3] + spec_angles())
    np.testing.assert_array_equal(out.labels, labels)
    np.testing.assert_allclose(out.distance, dist, rtol=0, atol=1e-9)
    np.testing.assert_allclose(out.cos_incidence, cos_inc, rtol=0, atol=1e-9)


def test_camera_against_the_back_wall_sees_only_the_goal() -> None:
    out = trace(IN_THE_BOX[0])  # camera at x = 0.5675 + 0.013, 14.5 mm from the back
    ray = spec_angles()
    np.testing.assert_array_equal(out.labels[0], np.full(64, Label.GOAL))
    np.testing.assert_allclose(out.distance[0], (0.595 - 0.5805) / np.cos(ray))
    np.testing.assert_allclose(out.cos_incidence[0], np.cos(ray))


def test_camera_in_a_goal_box_looks_out_across_the_field() -> None:
    out = trace(IN_THE_BOX[2])  # camera at x = 0.5545, facing -x
    labels = out.labels[0]
    # The centre rays cross the field into the far goal's back: 0.5545 + 0.595 m.
    assert np.all(labels[28:36] == Label.GOAL)
    np.testing.assert_allclose(out.distance[0, 31:33], 1.1495 / np.cos(spec_angles()[31:33]))
    # The outer rays leave through the mouth and meet the far end's walls and corners.
    assert np.all(labels[:6] == Label.WALL) and np.all(labels[-6:] == Label.WALL)
    assert np.all(out.distance[0] > 0.9)


def test_camera_facing_a_box_side_sees_it_and_the_field_past_the_post() -> None:
    out = trace(IN_THE_BOX[1])  # camera at (0.5675, 0.013) facing +y
    labels = out.labels[0]
    ray = math.pi / 2 + spec_angles()
    # Right of the centre the rays meet the box's side y = 0.15 (or its back); the leftmost pass
    # the post at x = 0.525 into the field and meet a wall there.
    side = np.abs(0.5675 + 0.137 / np.tan(ray) - 0.56) < 0.035
    assert np.all(labels[side] == Label.GOAL)
    np.testing.assert_allclose(out.distance[0, side], 0.137 / np.sin(ray[side]))
    assert labels[0] == Label.WALL and out.distance[0, 0] > 0.19


def test_a_ball_in_the_goal_box_is_seen_from_inside_it() -> None:
    out = trace([0.5675, -0.09, math.pi / 2], [0.562, 0.0])
    labels = out.labels[0]
    assert np.any(labels == Label.BALL) and np.all(np.isin(labels, [Label.BALL, Label.GOAL]))


# --- an opponent ------------------------------------------------------------------------------


def test_opponent_robot_is_seen_as_robot() -> None:
    d = 0.2 - OFFSET
    out = trace([0.0, 0.0, 0.0], None, opponent_pose=[0.2, 0.0, math.pi])
    expected = np.abs(spec_angles()) < math.asin(0.0275 / d)
    np.testing.assert_array_equal(out.labels[0] == Label.ROBOT, expected)


def test_ball_hides_behind_an_opponent() -> None:
    out = trace([0.0, 0.0, 0.0], [0.35, 0.0], opponent_pose=[0.2, 0.0, 0.0])
    labels = out.labels[0]
    assert np.any(labels == Label.ROBOT)
    assert not np.any(labels[28:36] == Label.BALL)


# --- batches and inputs -----------------------------------------------------------------------


def test_trace_is_batched_with_nan_rows_as_absent() -> None:
    poses = np.array([[0.0, 0.0, 0.0], [0.0, 0.0, 0.0]])
    balls = np.array([[0.3, 0.0], [np.nan, np.nan]])
    out = trace(poses, balls)
    assert out.labels.shape == out.distance.shape == out.cos_incidence.shape == (2, 64)
    assert np.any(out.labels[0] == Label.BALL) and not np.any(out.labels[1] == Label.BALL)


def test_trace_takes_custom_angles() -> None:
    out = trace([0.0, 0.0, 0.0], angles=np.array([0.0, math.pi / 2, math.pi]))
    np.testing.assert_allclose(
        out.distance[0], [0.525 + 0.07 - OFFSET, 0.34, 0.525 + 0.07 + OFFSET]
    )
    np.testing.assert_array_equal(out.labels[0], [Label.GOAL, Label.WALL, Label.GOAL])


def test_trace_rejects_bad_shapes() -> None:
    with pytest.raises(InputError):
        trace(np.zeros((2, 2)))
    with pytest.raises(ValueError, match="rows"):
        trace(np.zeros((2, 3)), np.zeros((3, 2)))


@pytest.mark.parametrize(
    ("pose", "ball", "message"),
    [
        ([np.nan, 0.0, 0.0], None, "finite"),
        ([0.0, 0.0, math.inf], None, "finite"),
        ([0.7, 0.0, 0.0], None, "camera .* outside the field"),
        ([0.59, 0.0, 0.0], None, "camera .* outside the field and its goal boxes"),  # past the back
        ([0.55, 0.16, 0.0], None, "outside the field"),  # behind the end wall, beside the box
        ([0.52, 0.33, 0.0], None, "outside the field"),  # beyond a cut corner
        ([0.0, 0.0, 0.0], [math.inf, 0.0], "infinity"),
        ([0.0, 0.0, 0.0], [0.3, math.nan], "mixes"),
    ],
)
def test_trace_rejects_poses_it_cannot_cast_from(
    pose: list, ball: list | None, message: str
) -> None:
    with pytest.raises(InputError, match=message):
        trace(pose, ball)


def test_disc_fits_on_the_field_in_the_goals_and_across_the_mouths() -> None:
    rng = np.random.default_rng(4)
    pts = rng.uniform([-0.6, -0.35], [0.6, 0.35], size=(50_000, 2))
    fits = disc_fits(pts, 0.033)
    # Everything that field_contains keeps clear of the walls fits; nothing fits off the field.
    assert np.all(fits[field_contains(pts, 0.033)])
    assert not np.any(fits[~field_contains(pts, 0.0) & ~goal_box_contains(pts, 0.0)])
    # In a goal box: only clear of its back and sides.
    assert np.array_equal(
        fits[np.abs(pts[:, 0]) > 0.525 + 0.033],
        goal_box_contains(pts[np.abs(pts[:, 0]) > 0.525 + 0.033], 0.033),
    )
    assert not disc_fits([0.525, 0.15], 0.033) and not disc_fits([np.nan, np.nan], 0.01)


def test_sampling_arguments_are_checked() -> None:
    for bad in (-1, 1.5, True):
        with pytest.raises(InputError, match="n must be"):
            sample_robot_poses(bad, 0)
        with pytest.raises(InputError, match="n must be"):
            sample_ball_positions(bad, 0)
    for rng in (-1, 2.5, "x"):
        with pytest.raises(InputError, match="rng"):
            sample_robot_poses(3, rng)
    assert sample_robot_poses(0, 1).shape == (0, 3)
    with pytest.raises(InputError, match="avoid has 2 rows but n is 3") as info:
        sample_ball_positions(3, 0, avoid=np.zeros((2, 3)))
    assert "robot_pose" not in str(info.value)


# --- the property: every ray ends on a surface ------------------------------------------------

coordinate = st.floats(-0.5, 0.5, allow_nan=False)


@settings(max_examples=60, deadline=None)
@given(
    x=coordinate,
    y=st.floats(-0.32, 0.32),
    heading=st.floats(-math.pi, math.pi),
    ball_seed=st.integers(0, 2**16),
    with_opponent=st.booleans(),
)
def test_every_ray_ends_on_a_wall_goal_ball_or_robot(
    x: float, y: float, heading: float, ball_seed: int, with_opponent: bool
) -> None:
    assume(field_contains([x, y], 0.0275 + 0.03))
    pose = np.array([[x, y, heading]])
    opponent = sample_robot_poses(1, ball_seed, avoid=pose) if with_opponent else None
    avoid = [pose] if opponent is None else [pose, opponent]
    ball = sample_ball_positions(1, ball_seed, avoid=avoid)
    out = trace(pose, ball, opponent_pose=opponent)
    assert out.labels.dtype == np.int8
    assert np.all((out.labels >= 0) & (out.labels <= 3))
    assert np.all(np.isfinite(out.distance))
    assert np.all(out.distance > 0)
    assert np.all(out.distance <= W.max_sight_distance)
    assert np.all((out.cos_incidence >= 0) & (out.cos_incidence <= 1))
    # No ray sees the floor: each hit point is on the field's or a goal box's boundary, or on
    # the ball or the opponent.
    cam = camera_position(pose)
    ray = heading + spec_angles()
    hit = cam + out.distance[0][:, None] * np.column_stack([np.cos(ray), np.sin(ray)])
    inside = field_contains(hit, -1e-9) | goal_box_contains(hit, -1e-9)
    assert np.all(inside)
    on_wall = ~field_contains(hit, 1e-9) & ~goal_box_contains(hit, 1e-9)
    labels = out.labels[0]
    assert np.all(on_wall[(labels == Label.WALL) | (labels == Label.GOAL)])
    ball_gap = np.hypot(*(hit - ball[0]).T)
    np.testing.assert_allclose(ball_gap[labels == Label.BALL], SLICE_R, atol=1e-9)


# --- sampling ---------------------------------------------------------------------------------


def test_sampled_poses_keep_clear_of_every_wall() -> None:
    poses = sample_robot_poses(20_000, 1)
    assert poses.shape == (20_000, 3)
    assert np.all(field_contains(poses[:, :2], 0.0275 + 0.03 - 1e-12))
    assert np.all((poses[:, 2] >= -math.pi) & (poses[:, 2] < math.pi))
    # Uniform: the cut corners are reached but not crossed, the mean is near the centre spot.
    assert np.abs(poses[:, :2].mean(axis=0)).max() < 0.01
    assert np.max(np.abs(poses[:, 0]) + np.abs(poses[:, 1])) > 0.815 - 0.0575 * math.sqrt(2) - 0.01


def test_sampling_is_seeded() -> None:
    np.testing.assert_array_equal(sample_robot_poses(50, 3), sample_robot_poses(50, 3))
    assert not np.array_equal(sample_robot_poses(50, 3), sample_robot_poses(50, 4))


def test_sampled_balls_avoid_walls_and_robots() -> None:
    rng = np.random.default_rng(2)
    poses = sample_robot_poses(5_000, rng)
    opponents = sample_robot_poses(5_000, rng, avoid=poses)
    assert np.all(np.hypot(*(opponents[:, :2] - poses[:, :2]).T) >= 0.055)
    balls = sample_ball_positions(5_000, rng, avoid=[poses, opponents])
    assert np.all(field_contains(balls, 0.033 - 1e-12))
    for robots in (poses, opponents):
        assert np.all(np.hypot(*(balls - robots[:, :2]).T) >= 0.033 + 0.0275)
