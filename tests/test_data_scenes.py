"""Scenes drawn by rejection and rendered into frame sets (the machinery of the protocols)."""

from __future__ import annotations

import numpy as np
import pytest

from linescan.data.scenes import (
    balls_elsewhere,
    draw_scenes,
    face_a_goal,
    place_opponents,
    render_frames,
    split_counts,
    trace_candidates,
)
from linescan.errors import InputError
from linescan.labels import Label
from linescan.world import (
    DEFAULT_WORLD,
    field_contains,
    opponent_fits,
    points_ahead,
    render,
    sample_robot_poses,
    trace,
)

WORLD = DEFAULT_WORLD


def _ball_ahead(r: np.random.Generator, m: int, w) -> tuple[np.ndarray, np.ndarray]:
    pose = sample_robot_poses(m, r, world=w)
    return pose, points_ahead(r, pose, (0.05, 0.6), w.camera.fov / 2.0, w)


def test_trace_candidates_are_the_geometry_of_the_scenes() -> None:
    rng = np.random.default_rng(0)
    pose, ball_xy = _ball_ahead(rng, 50, WORLD)
    ball_xy[::5] = np.nan  # some scenes without a ball
    seen = trace_candidates(pose, ball_xy, WORLD)
    assert np.array_equal(seen.labels, trace(pose, ball_xy, world=WORLD).labels)
    assert np.array_equal(seen.ball_seen, (seen.labels == Label.BALL).any(axis=1))
    assert np.array_equal(seen.goal_seen, (seen.labels == Label.GOAL).any(axis=1))
    assert np.all(np.isnan(seen.ball_distance[~seen.ball_seen]))
    assert np.all(seen.ball_distance[seen.ball_seen] > 0)
    assert not seen.ball_seen[::5].any()


def test_draw_scenes_keeps_what_is_accepted_and_is_seeded() -> None:
    def accept(c):
        return c.ball_seen & ~c.goal_seen

    pose, ball_xy = draw_scenes(np.random.default_rng(4), 30, _ball_ahead, accept, WORLD, "x")
    assert pose.shape == (30, 3) and ball_xy.shape == (30, 2)
    seen = trace_candidates(pose, ball_xy, WORLD)
    assert accept(seen).all()
    assert field_contains(ball_xy, clearance=WORLD.ball.radius, world=WORLD).all()
    again = draw_scenes(np.random.default_rng(4), 30, _ball_ahead, accept, WORLD, "x")
    assert np.array_equal(again[0], pose) and np.array_equal(again[1], ball_xy)
    none = draw_scenes(np.random.default_rng(4), 0, _ball_ahead, accept, WORLD, "x")
    assert none[0].shape == (0, 3) and none[1].shape == (0, 2)


def test_draw_scenes_refuses_a_kind_it_cannot_find() -> None:
    with pytest.raises(InputError, match=r"kind 'never'.*200 rounds"):
        draw_scenes(
            np.random.default_rng(0),
            1,
            _ball_ahead,
            lambda c: np.zeros(len(c.pose), dtype=bool),
            WORLD,
            "never",
        )


def test_face_a_goal_puts_a_goal_in_view() -> None:
    rng = np.random.default_rng(1)
    pose = sample_robot_poses(200, rng, world=WORLD)
    faced = face_a_goal(rng, pose, WORLD)
    assert np.array_equal(faced[:, :2], pose[:, :2])
    no_ball = np.full((200, 2), np.nan)
    assert trace_candidates(faced, no_ball, WORLD).goal_seen.all()


def test_balls_elsewhere_lie_on_the_field_clear_of_the_robots() -> None:
    rng = np.random.default_rng(2)
    pose = sample_robot_poses(300, rng, world=WORLD)
    ball_xy = balls_elsewhere(rng, pose, WORLD)
    assert ball_xy.shape == (300, 2)
    assert field_contains(ball_xy, clearance=WORLD.ball.radius, world=WORLD).all()
    gap = np.hypot(*(ball_xy - pose[:, :2]).T)
    assert np.all(gap > WORLD.ball.radius + WORLD.robot.radius)


@pytest.mark.parametrize(
    ("n", "fractions", "expected"),
    [
        (100, {"a": 0.5, "b": 0.25, "c": 0.25}, {"a": 50, "b": 25, "c": 25}),
        (10, {"a": 0.55, "b": 0.45}, {"a": 6, "b": 4}),
        (3, {"a": 0.5, "b": 0.5}, {"a": 2, "b": 1}),  # a tie goes to the kind named first
        (7, {"a": 1 / 3, "b": 1 / 3, "c": 1 / 3}, {"a": 3, "b": 2, "c": 2}),
        (0, {"a": 0.3, "b": 0.7}, {"a": 0, "b": 0}),
    ],
)
def test_split_counts_rounds_by_largest_remainder(n: int, fractions: dict, expected: dict) -> None:
    counts = split_counts(n, fractions)
    assert counts == expected and list(counts) == list(fractions)
    assert sum(counts.values()) == n


def test_place_opponents_keeps_each_kind_and_stands_legally() -> None:
    rng = np.random.default_rng(3)
    pose, ball_xy = draw_scenes(rng, 40, _ball_ahead, lambda c: c.ball_seen, WORLD, "in-view")
    kinds = np.array(["in-view"] * 40)
    accept = {"in-view": lambda c: c.ball_seen}
    opponent = place_opponents(
        np.random.default_rng(9),
        pose,
        ball_xy,
        kinds,
        accept,
        share=0.5,
        distance=(0.1, 0.6),
        spread=1.25,
        world=WORLD,
    )
    has = np.isfinite(opponent[:, 0])
    assert opponent.shape == (40, 3) and has.sum() == 20
    assert np.all(np.isnan(opponent[~has]))
    assert opponent_fits(opponent[has, :2], pose[has], ball_xy[has], WORLD).all()
    # With its opponent every frame still shows its ball.
    assert trace_candidates(pose, ball_xy, WORLD, opponent).ball_seen.all()


def test_render_frames_is_the_render_of_the_scenes_as_a_frame_set() -> None:
    rng = np.random.default_rng(5)
    pose, ball_xy = draw_scenes(rng, 12, _ball_ahead, lambda c: c.ball_seen, WORLD, "in-view")
    turn = np.linspace(-2.0, 2.0, 12)
    accept = {"in-view": lambda c: c.ball_seen}
    opponent = place_opponents(
        rng,
        pose,
        ball_xy,
        np.array(["in-view"] * 12),
        accept,
        share=0.5,
        distance=(0.1, 0.6),
        spread=1.0,
        world=WORLD,
    )
    meta = {"generator": "test"}
    frames = render_frames(pose, ball_xy, turn, np.random.default_rng(6), 2, WORLD, meta, opponent)
    shot = render(
        pose,
        ball_xy,
        opponent_pose=opponent,
        turn_rate=turn,
        rng=np.random.default_rng(6),
        camera_seed=2,
        world=WORLD,
    )
    assert len(frames) == 12 and frames.meta == meta and frames.camera == WORLD.camera.line
    for name in ("scanlines", "labels", "ball_extent", "goal_extent", "robot_pose", "turn_rate"):
        assert np.array_equal(getattr(frames, name), getattr(shot, name)), name
    for name in ("ball_distance", "ball_xy"):
        assert np.array_equal(getattr(frames, name), getattr(shot, name), equal_nan=True), name
    assert np.array_equal(frames.opponent_pose, opponent, equal_nan=True)
    without = render_frames(pose, ball_xy, turn, np.random.default_rng(6), 2, WORLD, {})
    assert without.opponent_pose is None
