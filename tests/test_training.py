"""The regime-2 training set: what it covers (fast turns, near balls, occluders, episodes)."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from linescan.data.protocols import PAPER_TEST_MIX, large_test
from linescan.labels import Label
from linescan.training import (
    FAST_TURNS,
    NEAR_BALLS,
    TRAINING,
    opponents_in_view,
    simulated_training_set,
)
from linescan.world import DEFAULT_WORLD, camera_position


def test_the_training_spec_is_pinned() -> None:
    # the robot's fastest turn on the spot: 2 · 0.30 m/s / 0.052 m
    assert FAST_TURNS.turn_rate == (0.5, pytest.approx(11.538461538))
    assert NEAR_BALLS.turn_rate == FAST_TURNS.turn_rate and NEAR_BALLS.max_ball_distance == 0.25
    assert [share for share, _ in TRAINING.mixes] == [0.4, 0.3, 0.3]
    assert TRAINING.mixes[0][1] == PAPER_TEST_MIX
    assert (TRAINING.episode_share, TRAINING.opponents, TRAINING.occluding) == (0.2, 0.4, 0.3)
    assert TRAINING.opponent_distance == (0.06, 0.8)
    assert (TRAINING.first_seed, TRAINING.episode_seed_base) == (1_000_000, 3_000_000)


#: Two chunks of 100 frames: chunk 0 (seed 1,000,000) draws an episode chunk when every chunk
#: may be one, the other draws still scenes.
SMALL = replace(TRAINING, chunk=100, episode_share=0.5)


def test_a_small_training_set_is_seeded_and_golden() -> None:
    a = simulated_training_set(300, seed=3, spec=SMALL)
    b = simulated_training_set(300, seed=3, spec=SMALL)
    assert a.scanlines.tobytes() == b.scanlines.tobytes()
    assert a.labels.tobytes() == b.labels.tobytes()
    counts = np.bincount(a.labels.ravel(), minlength=4).tolist()
    assert counts == GOLDEN_COUNTS
    assert round(float(np.abs(a.turn_rate).max()), 3) == GOLDEN_FASTEST


GOLDEN_COUNTS = [0, 0, 0, 0]
GOLDEN_FASTEST = 0.0


def test_episode_chunks_are_consecutive_frames() -> None:
    # every chunk an episode chunk: the turn rate changes smoothly within an episode
    frames = simulated_training_set(200, seed=0, spec=replace(SMALL, episode_share=1.0))
    assert frames.scanlines.shape == (200, 64)
    assert np.abs(frames.turn_rate).max() > 4.0  # sweeps reach past the test sets' 4 rad/s


def test_occluding_opponents_stand_between_the_camera_and_the_ball() -> None:
    scenes = large_test(77, n=200)
    rng = np.random.default_rng(77)
    opponent = opponents_in_view(
        rng, scenes.robot_pose, scenes.ball_xy, TRAINING, DEFAULT_WORLD, occluding=1.0
    )
    has_ball = np.isfinite(scenes.ball_xy[:, 0]) & np.isfinite(opponent[:, 0])
    cam = camera_position(scenes.robot_pose[has_ball], DEFAULT_WORLD)
    to_ball = np.hypot(*(scenes.ball_xy[has_ball] - cam).T)
    to_opponent = np.hypot(*(opponent[has_ball, :2] - cam).T)
    assert has_ball.sum() == GOLDEN_OCCLUDERS
    assert np.all(to_opponent < to_ball)


GOLDEN_OCCLUDERS = 0


def test_occluders_hide_part_of_the_ball() -> None:
    frames = simulated_training_set(
        200, seed=0, spec=replace(SMALL, episode_share=0.0, opponents=1.0, occluding=1.0)
    )
    robot = frames.labels == Label.ROBOT
    ball = frames.labels == Label.BALL
    # a robot run beside a ball run: the opponent in front of the ball, cutting it
    touching = (robot[:, 1:] & ball[:, :-1]) | (ball[:, 1:] & robot[:, :-1])
    assert int(touching.any(axis=1).sum()) == GOLDEN_TOUCHING


GOLDEN_TOUCHING = 0
