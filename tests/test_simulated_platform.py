"""SimulatedPlatform: the robot interface over the physics, batched over matches and robots."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from khepera import PITCH
from linescan.cameras import K213
from linescan.errors import InputError
from linescan.platform.simulated import SimulatedPlatform, pitch_description, robot_description
from linescan.representations.robot import MotionRequest, Observation, Platform
from linescan.world import DEFAULT_WORLD
from linescan.world.rules import KICKOFFS, to_attack_frame


def random_run(platform: SimulatedPlatform, steps: int, seed: int = 0) -> list[Observation]:
    rng = np.random.default_rng(seed)
    out = [platform.observe()]
    for _ in range(steps):
        out.append(platform.step(MotionRequest(rng.uniform(-0.3, 0.3, (platform.n_robots, 2)))))
    return out


def test_descriptions_come_from_the_world() -> None:
    robot = robot_description()
    assert robot.body_radius == 0.0275 and robot.wheel_base == 0.052
    assert robot.max_wheel_speed == 0.30 and robot.control_period == 0.05
    assert robot.pulse_length == pytest.approx(1 / 12000)
    assert robot.n_proximity == 8 and robot.proximity_max == 1023
    assert (robot.n_pixels, robot.grey_levels) == (64, 256) and robot.camera is K213
    assert robot.fov == pytest.approx(math.radians(36))
    assert pitch_description() == PITCH  # the KheperaSot pitch of the behaviour tests


@pytest.mark.parametrize(("n_matches", "k"), [(1, 1), (3, 2)])
def test_observation_shapes_and_types(n_matches: int, k: int) -> None:
    platform = SimulatedPlatform(n_matches, k, seed=2)
    assert isinstance(platform, Platform)
    assert platform.n_robots == n_matches * k
    b = n_matches * k
    for obs in random_run(platform, 3):
        assert len(obs) == b
        assert obs.scanline.shape == (b, 64) and obs.scanline.dtype == np.uint8
        assert obs.proximity.shape == (b, 8) and obs.proximity.dtype == np.int16
        assert obs.encoders.shape == (b, 2) and obs.encoders.dtype == np.int64
        assert obs.placement.shape == (b, 3)
    assert obs.time == pytest.approx(0.15)
    truth = platform.truth
    assert truth.robot_pose.shape == (b, 3) and truth.ball_xy.shape == (n_matches, 2)
    assert truth.labels.shape == (b, 64) and truth.score.shape == (n_matches, 2)
    assert platform.observe() is obs


@pytest.mark.parametrize("kickoff", KICKOFFS)
def test_same_seed_same_bytes(kickoff: str) -> None:
    runs = [random_run(SimulatedPlatform(2, 2, seed=9, kickoff=kickoff), 30) for _ in range(2)]
    for a, b in zip(*runs, strict=True):
        for name in ("scanline", "proximity", "encoders"):
            assert getattr(a, name).tobytes() == getattr(b, name).tobytes()
        assert a.placement.tobytes() == b.placement.tobytes()
    other = random_run(SimulatedPlatform(2, 2, seed=10, kickoff=kickoff), 30)
    assert runs[0][-1].scanline.tobytes() != other[-1].scanline.tobytes()


def test_a_seeded_run_is_pinned() -> None:
    # Golden numbers of a small seeded 1 v 1: they change only when the simulation does.
    platform = SimulatedPlatform(2, 2, seed=11, kickoff="random")
    rng = np.random.default_rng(3)
    scan = prox = 0
    for _ in range(60):
        obs = platform.step(MotionRequest(np.clip(rng.normal(0.2, 0.15, (4, 2)), -0.3, 0.3)))
        scan += int(obs.scanline.sum(dtype=np.int64))
        prox += int(obs.proximity.sum(dtype=np.int64))
    truth = platform.truth
    assert (scan, prox) == (1570165, 167016)
    assert obs.encoders.tolist() == [[6049, 6550], [7314, 7007], [6355, 7281], [6020, 6802]]
    np.testing.assert_array_equal(truth.wall_collisions, [0, 0, 0, 1])
    np.testing.assert_array_equal(truth.last_touch, [0, -1])


def test_placement_rows_are_each_robots_attack_frame() -> None:
    platform = SimulatedPlatform(2, 2, seed=5)
    first = platform.observe().placement
    assert np.all(np.isfinite(first))
    truth = platform.truth
    team = np.tile([0, 1], 2)
    np.testing.assert_allclose(first, to_attack_frame(truth.robot_pose, team), atol=1e-12)
    # Both teams start on their own half facing the goal they attack.
    assert np.all(first[:, 0] < 0) and np.all(np.abs(first[:, 2]) <= 0.2)
    assert np.all(truth.robot_pose[1::2, 0] > 0)
    assert np.all(np.isnan(platform.step(MotionRequest.stop(4)).placement))
    # Placing one match reports only its robots.
    obs = platform.place([[[-0.2, 0.1, 0.5], [0.2, -0.1, math.pi]]], [[0.0, 0.2]], matches=[1])
    assert np.all(np.isnan(obs.placement[:2]))
    np.testing.assert_allclose(obs.placement[2:], [[-0.2, 0.1, 0.5], [-0.2, 0.1, 0.0]], atol=1e-12)


def test_a_turning_robot_is_blurred_and_a_still_one_is_not() -> None:
    platform = SimulatedPlatform(2, 1, seed=0)
    platform.place([[[-0.2, 0.0, 0.0]], [[-0.2, 0.0, 0.0]]], [[0.2, 0.05], [0.2, 0.05]])
    for _ in range(6):
        platform.step(MotionRequest([[0.0, 0.0], [-0.3, 0.3]]))
    rate = platform.truth.rendering.turn_rate
    assert rate[0] == 0.0
    assert rate[1] == pytest.approx(0.6 / 0.052, rel=0.05)  # the wheels slip by ~1.4 %


def test_kick_off_restarts_matches_and_their_events() -> None:
    platform = SimulatedPlatform(2, 1, seed=0)
    platform.place([[[0.4, 0.2, 0.0]], [[0.4, 0.2, 0.0]]], [[0.44, 0.0], [0.0, -0.2]])
    for _ in range(40):
        platform.step(MotionRequest(np.full((2, 2), 0.3)))
    assert np.all(platform.truth.wall_collisions == 1)
    obs = platform.kick_off([0], kickoff="random")
    truth = platform.truth
    np.testing.assert_array_equal(truth.wall_collisions, [0, 1])
    assert np.all(np.isfinite(obs.placement[0])) and np.all(np.isnan(obs.placement[1]))
    assert truth.stuck_time[0] == 0.0 and truth.stuck_time[1] > 0.0


def test_bad_requests_and_arguments_are_input_errors() -> None:
    platform = SimulatedPlatform(2, 1)
    with pytest.raises(InputError, match=r"shape \(2, 2\)"):
        platform.step(MotionRequest(np.zeros((3, 2))))
    with pytest.raises(InputError, match="NaN"):
        platform.step(MotionRequest([[np.nan, 0.0], [0.0, 0.0]]))
    with pytest.raises(InputError, match="MotionRequest"):
        platform.step(np.zeros((2, 2)))  # type: ignore[arg-type]
    with pytest.raises(InputError, match="n_matches"):
        SimulatedPlatform(0)
    with pytest.raises(InputError, match="1 or 2"):
        SimulatedPlatform(1, 3)
    with pytest.raises(InputError, match="kickoff"):
        SimulatedPlatform(kickoff="centre")
    with pytest.raises(InputError, match="seed"):
        SimulatedPlatform(seed=-1)
    with pytest.raises(InputError, match="camera_seed"):
        SimulatedPlatform(camera_seed=1.5)  # type: ignore[arg-type]
    with pytest.raises(InputError, match="WorldSpec"):
        SimulatedPlatform(world=None)  # type: ignore[arg-type]
    odd = replace(DEFAULT_WORLD, camera=replace(DEFAULT_WORLD.camera, exposure_time=0.015))
    with pytest.raises(InputError, match="whole number"):
        SimulatedPlatform(world=odd)
    with pytest.raises(InputError, match="kickoff"):
        platform.kick_off(kickoff="x")


def test_bad_placements_are_input_errors() -> None:
    platform = SimulatedPlatform(2, 1)
    good = np.array([[[-0.2, 0.0, 0.0]], [[-0.2, 0.0, 0.0]]])
    ball = np.array([[0.2, 0.0], [0.2, 0.0]])
    with pytest.raises(InputError, match="outside the playing area"):
        platform.place([[[0.6, 0.0, 0.0]], [[-0.2, 0.0, 0.0]]], ball)
    with pytest.raises(InputError, match="finite"):
        platform.place([[[np.nan, 0.0, 0.0]], [[-0.2, 0.0, 0.0]]], ball)
    with pytest.raises(InputError, match="shape"):
        platform.place(np.zeros((2, 2, 3)), ball)
    with pytest.raises(InputError, match="overlaps"):
        platform.place(good, [[-0.19, 0.0], [0.2, 0.0]])
    with pytest.raises(InputError, match="matches must be"):
        platform.place(good, ball, matches=[0, 2])
    with pytest.raises(InputError, match="matches must be"):
        platform.place(good, ball, matches=[1, 1])
    with pytest.raises(InputError, match="scene"):
        platform.place(good, ball, matches=[1])
    with pytest.raises(InputError, match="ball_velocity"):
        platform.place(good, ball, ball_velocity=[[np.inf, 0.0], [0.0, 0.0]])
    # Nothing was half-placed: the kick-off stands.
    assert np.all(np.isfinite(platform.observe().placement))
