"""The regime-2 training set: what it covers (fast turns, near balls, occluders, episodes)."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from linescan.cli import main
from linescan.data.protocols import PAPER_TEST_MIX, large_test
from linescan.perception.registry import load_recogniser
from linescan.training import (
    DEFAULT_WORLD_TRAINING,
    FAST_TURNS,
    MOTION_TRAINING,
    NEAR_BALLS,
    PLAYING_TRAINING,
    PRIOR_TRAINING,
    TRAINING,
    TRAINING_SETS,
    WorldVariation,
    opponents_in_view,
    random_world,
    simulated_training_set,
)
from linescan.world import DEFAULT_WORLD, camera_position


def test_the_training_spec_is_pinned() -> None:
    # the robot's fastest turn on the spot: 2 · 0.30 m/s / 0.052 m
    assert FAST_TURNS.turn_rate == (0.5, pytest.approx(11.538461538))
    assert NEAR_BALLS.turn_rate == FAST_TURNS.turn_rate and NEAR_BALLS.max_ball_distance == 0.25
    # the shipped model's set: the large-test mix alone, 30 % opponents, no occluders or episodes
    assert TRAINING.mixes == ((1.0, PAPER_TEST_MIX),)
    assert (TRAINING.episode_share, TRAINING.opponents, TRAINING.occluding) == (0.0, 0.3, 0.0)
    assert TRAINING.opponent_distance == (0.08, 0.8) and TRAINING.n_frames == 100_000
    # every chunk of it in a varied world
    assert TRAINING.variation.default_share == 0.0
    assert TRAINING.variation.read_noise == (0.5, 3.0)
    assert TRAINING.variation.ball_reflectance == (0.8, 1.2)
    # the default-world set: the same scenes, every chunk in the default world
    assert DEFAULT_WORLD_TRAINING == replace(TRAINING, variation=WorldVariation(default_share=1.0))
    motion = MOTION_TRAINING
    assert [share for share, _ in motion.mixes] == [0.4, 0.3, 0.3]
    assert motion.mixes[0][1] == PAPER_TEST_MIX
    assert (motion.episode_share, motion.opponents, motion.occluding) == (0.2, 0.4, 0.3)
    assert motion.opponent_distance == (0.06, 0.8)
    assert (TRAINING.first_seed, TRAINING.episode_seed_base) == (1_000_000, 3_000_000)
    # the playing set (pixelnet-motion): half of the chunks episodes, 150,000 frames
    assert PLAYING_TRAINING == replace(MOTION_TRAINING, n_frames=150_000, episode_share=0.5)
    assert TRAINING_SETS == {
        "shipped": TRAINING,
        "motion": MOTION_TRAINING,
        "playing": PLAYING_TRAINING,
        "default-world": DEFAULT_WORLD_TRAINING,
        "prior": PRIOR_TRAINING,
    }
    assert PRIOR_TRAINING == replace(TRAINING, variation=WorldVariation(default_share=0.25))


def test_the_default_share_draws_the_default_world_and_keeps_the_other_draws() -> None:
    assert (
        random_world(np.random.default_rng(5), WorldVariation(default_share=1.0)) == DEFAULT_WORLD
    )
    never, some = WorldVariation(), WorldVariation(default_share=0.25)
    picks = 0
    for k in range(200):
        plain = random_world(np.random.default_rng(k), never)
        shared = random_world(np.random.default_rng(k), some)
        assert plain != DEFAULT_WORLD
        # the varied draws come first: a chunk not in the default world is the share-0 one
        assert shared in (plain, DEFAULT_WORLD)
        picks += shared == DEFAULT_WORLD
    assert picks == GOLDEN_DEFAULT_PICKS
    # a share of 0 draws nothing more: the first shipped set keeps its stream
    a, b = np.random.default_rng(5), np.random.default_rng(5)
    random_world(a, never)
    random_world(b, some)
    assert b.random() != a.random()


GOLDEN_DEFAULT_PICKS = 54


#: Two chunks of 100 frames: chunk 0 (seed 1,000,000) draws an episode chunk when every chunk
#: may be one, the other draws still scenes.
SMALL = replace(MOTION_TRAINING, chunk=100, episode_share=0.5)


def test_a_small_training_set_is_seeded_and_golden() -> None:
    a = simulated_training_set(300, seed=3, spec=SMALL)
    b = simulated_training_set(300, seed=3, spec=SMALL)
    assert a.scanlines.tobytes() == b.scanlines.tobytes()
    assert a.labels.tobytes() == b.labels.tobytes()
    counts = np.bincount(a.labels.ravel(), minlength=4).tolist()
    assert counts == GOLDEN_COUNTS
    assert round(float(np.abs(a.turn_rate).max()), 3) == GOLDEN_FASTEST


GOLDEN_COUNTS = [10586, 3253, 4782, 579]
GOLDEN_FASTEST = 11.029


def test_episode_chunks_reach_the_fastest_turns() -> None:
    # one chunk of two episodes (one sweep, one play) of consecutive frames
    frames = simulated_training_set(
        200, seed=0, spec=replace(TRAINING, chunk=200, episode_share=1.0)
    )
    assert frames.scanlines.shape == (200, 64)
    # the sweep turns past the test sets' 4 rad/s
    assert round(float(np.abs(frames.turn_rate).max()), 3) == GOLDEN_SWEEP


GOLDEN_SWEEP = 9.363


def test_occluding_opponents_stand_between_the_camera_and_the_ball() -> None:
    scenes = large_test(77, n=200)
    rng = np.random.default_rng(77)
    opponent = opponents_in_view(
        rng, scenes.robot_pose, scenes.ball_xy, MOTION_TRAINING, DEFAULT_WORLD, occluding=1.0
    )
    has_ball = np.isfinite(scenes.ball_xy[:, 0]) & np.isfinite(opponent[:, 0])
    cam = camera_position(scenes.robot_pose[has_ball], DEFAULT_WORLD)
    to_ball = scenes.ball_xy[has_ball] - cam
    distance = np.hypot(*to_ball.T)
    # how far along the camera-to-ball line each opponent stands: short of the ball
    along = np.sum((opponent[has_ball, :2] - cam) * to_ball, axis=1) / distance
    assert has_ball.sum() == GOLDEN_OCCLUDERS
    assert np.all(along < distance) and np.all(along > 0.0)


GOLDEN_OCCLUDERS = 200


def _trained_by_cli(path, *options: str):
    """``linescan train`` of 30 frames and one epoch with ``options``, to ``path``, loaded."""
    args = ["train", "--frames", "30", "--epochs", "1", *options, "--quiet"]
    assert main([*args, "--out", str(path)]) == 0
    return load_recogniser(path)


def test_train_cli_takes_the_motion_set(tmp_path) -> None:
    out = tmp_path / "motion.json"
    model = _trained_by_cli(out, "--set", "motion")
    assert model.training_loss_ == pytest.approx(GOLDEN_MOTION_LOSS, abs=1e-6)
    with pytest.raises(SystemExit):
        main(["train", "--out", str(out), "--set", "sepia"])


GOLDEN_MOTION_LOSS = 1.4015700


def test_train_cli_takes_the_default_world_set(tmp_path) -> None:
    model = _trained_by_cli(tmp_path / "default.json", "--set", "default-world")
    assert model.training_loss_ == pytest.approx(GOLDEN_DEFAULT_LOSS, abs=1e-6)
    options = ("--set", "prior", "--channels", "8", "--mirror-average")
    model = _trained_by_cli(tmp_path / "wide.json", *options)
    assert model.channels == 8 and model.mirror_average is True


GOLDEN_DEFAULT_LOSS = 1.4881256


def test_the_package_gathers_its_modules_public_names() -> None:
    import linescan.training as training
    from linescan.training import pixelnet, sets, simulated

    modules = (sets, simulated, pixelnet)
    assert sorted(training.__all__) == sorted(n for m in modules for n in m.__all__)
    for module in modules:
        for name in module.__all__:
            assert getattr(training, name) is getattr(module, name), name
