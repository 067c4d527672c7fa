"""The physics of a match: ball rolling and bouncing, wheels, pushing, goals, kick-offs, events."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from linescan.errors import InputError
from linescan.labels import Label
from linescan.platform.simulated import SimulatedPlatform
from linescan.representations.robot import MotionRequest
from linescan.world import DEFAULT_WORLD, disc_fits, field_contains, goal_box_contains, render
from linescan.world.physics import PhysicsBatch
from linescan.world.rules import goal_side

STOP = MotionRequest.stop()


def drive(platform: SimulatedPlatform, speeds: tuple[float, float], steps: int) -> None:
    request = MotionRequest(np.tile(np.asarray(speeds, dtype=float), (platform.n_robots, 1)))
    for _ in range(steps):
        platform.step(request)


def test_world_numbers_are_pinned() -> None:
    w = DEFAULT_WORLD
    assert (w.control.period, w.control.substeps, w.camera.exposure_time) == (0.05, 5, 0.020)
    assert (w.body.mass, w.body.max_wheel_acceleration) == (0.07, 2.0)
    assert (w.ball_dynamics.mass, w.ball_dynamics.restitution) == (0.057, 0.6)
    assert (w.ball_dynamics.rolling_deceleration, w.ball_dynamics.stop_speed) == (0.3, 0.005)
    assert w.odometry.pulse_length == pytest.approx(1 / 12000)
    assert (w.odometry.slip_std, w.odometry.pushed_travel) == (0.02, 0.30)
    prox = w.proximity
    assert prox.n_sensors == 8
    np.testing.assert_allclose(np.degrees(prox.angles), [85, 45, 0, 0, -45, -85, 180, 180])
    assert prox.mounts[0] == (0.012, 0.0245) and prox.mounts[6] == (-0.026, -0.009)
    assert (prox.max_reading, prox.range, prox.noise_std) == (1023, 0.05, 0.01)
    assert w.body.traction_force == pytest.approx(0.5 * 0.07 * 9.81)


def test_a_rolling_ball_slows_at_its_deceleration_and_stops() -> None:
    platform = SimulatedPlatform(seed=0)
    platform.place([[-0.3, -0.25, 0.0]], [-0.4, 0.2], ball_velocity=[[0.5, 0.0]])
    drive(platform, (0.0, 0.0), 10)  # 0.5 s
    assert platform.truth.ball_velocity[0, 0] == pytest.approx(0.5 - 0.3 * 0.5, abs=0.005)
    drive(platform, (0.0, 0.0), 30)  # stopped after 0.5 / 0.3 = 1.67 s
    truth = platform.truth
    np.testing.assert_array_equal(truth.ball_velocity, [[0.0, 0.0]])
    # Stopping distance v² / 2a = 0.417 m.
    assert truth.ball_xy[0, 0] == pytest.approx(-0.4 + 0.5**2 / 0.6, abs=0.01)


def test_the_ball_bounces_off_a_wall_with_its_restitution() -> None:
    platform = SimulatedPlatform(seed=0)
    platform.place([[-0.3, -0.25, 0.0]], [0.0, 0.2], ball_velocity=[[0.0, 0.6]])
    speeds = []
    for _ in range(12):
        platform.step(STOP)
        speeds.append(platform.truth.ball_velocity[0, 1])
    speeds = np.array(speeds)
    bounce = int(np.argmax(speeds < 0))
    # The rolling deceleration between the last sample before and the first after is known.
    before = speeds[bounce - 1] - 0.3 * 0.05
    after = -speeds[bounce] + 0.3 * 0.05
    assert after / before == pytest.approx(0.6, abs=0.05)


def test_wheel_speeds_are_clipped_and_acceleration_limited() -> None:
    platform = SimulatedPlatform(seed=0)
    platform.place([[-0.3, 0.0, 0.0]], [0.3, 0.2])
    got = []
    for _ in range(4):
        platform.step(MotionRequest([[5.0, -5.0]]))
        got.append(platform.truth.wheel_speeds[0].copy())
    # 2 m/s² over 50 ms is 0.1 m/s a step, up to the 0.3 m/s limit.
    np.testing.assert_allclose(got, [[0.1, -0.1], [0.2, -0.2], [0.3, -0.3], [0.3, -0.3]])


def test_a_robot_pushes_the_ball_which_rolls_on_and_slows() -> None:
    platform = SimulatedPlatform(seed=0)
    platform.place([[-0.3, 0.1, 0.0]], [-0.2, 0.1])
    drive(platform, (0.3, 0.3), 20)
    truth = platform.truth
    assert truth.last_touch[0] == 0
    assert truth.ball_xy[0, 0] > -0.2 + 0.15
    assert truth.ball_velocity[0, 0] == pytest.approx(0.3, abs=0.03)
    drive(platform, (-0.3, -0.3), 4)  # the robot backs off; the ball rolls on
    v0 = platform.truth.ball_velocity[0, 0]
    drive(platform, (0.0, 0.0), 10)
    assert platform.truth.ball_velocity[0, 0] == pytest.approx(v0 - 0.3 * 0.5, abs=0.01)


def test_pushing_a_wall_slips_and_counts_one_collision_and_stuck_time() -> None:
    platform = SimulatedPlatform(seed=0)
    platform.place([[0.4, 0.25, 0.0]], [-0.3, 0.2])
    drive(platform, (0.3, 0.3), 60)  # 3 s: reaches the end wall beside the goal, then pushes
    truth = platform.truth
    assert truth.pushed[0]
    assert truth.wall_collisions[0] == 1
    assert truth.robot_pose[0, 0] == pytest.approx(0.525 - 0.0275, abs=5e-4)
    assert 1.0 < truth.stuck_time[0] < 3.0


def test_a_robot_drives_into_the_goal_box_to_its_back_wall() -> None:
    # Nothing across the mouth: the robot crosses the goal line and stops at the box's back.
    platform = SimulatedPlatform(seed=0)
    platform.place([[0.4, 0.0, 0.0]], [-0.3, 0.2])
    drive(platform, (0.3, 0.3), 60)
    truth = platform.truth
    assert truth.pushed[0] and truth.wall_collisions[0] == 1
    assert truth.robot_pose[0, 0] == pytest.approx(0.525 + 0.07 - 0.0275, abs=5e-4)
    assert goal_box_contains(truth.robot_pose[:, :2], 0.0)[0]
    # Its camera, in the box, sees the goal; its front sensors read the back wall.
    assert np.all(truth.labels == Label.GOAL)
    observation = platform.observe()
    assert np.all(observation.proximity[0, 2:4] > 900)
    # Backing out, it leaves the box through the mouth again.
    drive(platform, (-0.3, -0.3), 20)
    assert field_contains(platform.truth.robot_pose[:, :2], 0.0275)[0]


def test_goal_detection_and_the_kick_off_after_it() -> None:
    platform = SimulatedPlatform(seed=3)
    platform.place([[0.1, -0.2, 0.0]], [0.45, 0.0], ball_velocity=[[0.6, 0.0]])
    scored_at = None
    for i in range(10):
        observation = platform.step(STOP)
        if platform.truth.scored[0]:
            scored_at = i
            break
    assert scored_at is not None
    truth = platform.truth
    np.testing.assert_array_equal(truth.score, [[1, 0]])
    np.testing.assert_array_equal(truth.own_goals, [[0, 0]])
    assert truth.first_goal_time[0, 0] == pytest.approx((scored_at + 1) * 0.05)
    np.testing.assert_array_equal(truth.ball_xy, [[0.0, 0.0]])
    # The robot is back on its own half facing the goal it attacks, and told so.
    place = observation.placement[0]
    assert np.all(np.isfinite(place))
    assert -0.30 <= place[0] <= -0.10 and abs(place[2]) <= 0.2
    np.testing.assert_allclose(place, truth.robot_pose[0])
    assert np.all(np.isnan(platform.step(STOP).placement))


@pytest.mark.parametrize(("speed", "step", "at_the_end"), [(0.3, 9, 1), (1.0, 2, 0), (2.0, 1, 0)])
def test_a_ball_that_bounces_out_of_the_goal_within_a_step_is_a_goal(
    speed: float, step: int, at_the_end: int
) -> None:
    # The whole ball is past the line only while its centre is within 4 mm of the box's back
    # (0.525 + 0.033 ≤ x ≤ 0.595 - 0.033): a fast ball is in and out again within one 50 ms
    # step, and at the step's end it is back in the mouth (at_the_end 0). The goal is seen at
    # every 10 ms sub-step and at the ball's touch of the back wall.
    batch = PhysicsBatch(1)
    start, velocity = np.array([[0.45, 0.0]]), np.array([[speed, 0.0]])
    batch.place(np.array([[[0.0, 0.25, 0.0]]]), start, ball_velocity=velocity)
    goals, ends = [], []
    for _ in range(step + 1):
        motion = batch.step(np.zeros((1, 2)), None)
        goals.append(int(motion.goal[0]))
        ends.append(int(goal_side(motion.ball_xy)[0]))
    assert goals == [0] * step + [1]
    assert ends[-1] == at_the_end


def test_a_ball_short_of_the_line_is_no_goal() -> None:
    batch = PhysicsBatch(1)
    # It rolls into the mouth and stops with its centre 1 mm short of the whole ball past the line.
    stop_at = 0.525 + 0.033 - 0.001
    speed = math.sqrt(2 * 0.3 * (stop_at - 0.45))
    start, velocity = np.array([[0.45, 0.0]]), np.array([[speed, 0.0]])
    batch.place(np.array([[[0.0, 0.25, 0.0]]]), start, ball_velocity=velocity)
    goals = [int(batch.step(np.zeros((1, 2)), None).goal[0]) for _ in range(40)]
    assert goals == [0] * 40
    assert batch.ball_xy[0, 0] == pytest.approx(stop_at, abs=0.003)


def test_an_own_goal_is_the_defenders_last_touch() -> None:
    platform = SimulatedPlatform(seed=1)
    platform.place([[-0.33, 0.0, math.pi]], [-0.40, 0.0])
    drive(platform, (0.3, 0.3), 30)
    truth = platform.truth
    np.testing.assert_array_equal(truth.score, [[0, 1]])
    np.testing.assert_array_equal(truth.own_goals, [[1, 0]])


def test_robots_collide_and_the_count_starts_once_per_contact() -> None:
    platform = SimulatedPlatform(1, 2, seed=0)
    platform.place([[-0.1, 0.2, 0.0], [0.1, 0.2, math.pi]], [0.0, -0.2])
    drive(platform, (0.2, 0.2), 20)
    truth = platform.truth
    np.testing.assert_array_equal(truth.robot_collisions, [1, 1])
    gap = np.hypot(*(truth.robot_pose[0, :2] - truth.robot_pose[1, :2]))
    assert gap == pytest.approx(0.055, abs=1e-3)
    assert np.all(truth.pushed)


def test_a_robot_pressed_into_a_corner_renders() -> None:
    # The solver leaves the body a hair inside the walls: render refuses that state unclamped.
    platform = SimulatedPlatform(seed=0)
    platform.place([[0.35, 0.2, math.pi / 4]], [-0.3, 0.0])
    drive(platform, (0.3, 0.3), 60)
    truth = platform.truth
    assert not field_contains(truth.robot_pose[:, :2], DEFAULT_WORLD.robot.radius)[0]
    with pytest.raises(InputError, match="outside the field"):
        render(truth.robot_pose, truth.ball_xy)
    assert np.all(truth.labels == Label.WALL)
    assert platform.observe().scanline.min() > 150  # a near wall: bright, not blind


def test_a_ball_pinned_at_a_wall_by_a_robot_renders() -> None:
    platform = SimulatedPlatform(seed=0)
    platform.place([[0.3, 0.2, math.pi / 2]], [0.3, 0.27])
    drive(platform, (0.3, 0.3), 40)
    truth = platform.truth
    with pytest.raises(InputError):
        render(truth.robot_pose, truth.ball_xy)
    assert np.all(truth.labels == Label.BALL)
    assert np.all(platform.observe().proximity[0, 2:4] > 900)


def test_physics_batch_refuses_bad_arguments() -> None:
    with pytest.raises(InputError, match="n_matches"):
        PhysicsBatch(0)
    with pytest.raises(InputError, match="1 or 2"):
        PhysicsBatch(1, 3)
    with pytest.raises(InputError, match="WorldSpec"):
        PhysicsBatch(1, 1, world="default")  # type: ignore[arg-type]
    odd = replace(DEFAULT_WORLD, control=replace(DEFAULT_WORLD.control, substeps=3))
    with pytest.raises(InputError, match="whole number"):
        PhysicsBatch(1, 1, odd)


def test_matches_side_by_side_are_independent() -> None:
    # Match 1 of a batch of 3 moves exactly as the same match alone.
    pose = np.array([[[-0.2, 0.0, 0.3]], [[-0.3, 0.1, 0.0]], [[0.2, -0.1, 2.0]]])
    ball = np.array([[0.1, 0.0], [-0.2, 0.1], [0.0, 0.0]])
    batch = PhysicsBatch(3)
    alone = PhysicsBatch(1)
    batch.place(pose, ball)
    alone.place(pose[1:2], ball[1:2])
    commands = np.random.default_rng(0).uniform(-0.3, 0.3, (20, 3, 2))
    for command in commands:
        batch.step(command, None)
        alone.step(command[1:2], None)
    np.testing.assert_array_equal(batch.robot_pose[1:2], alone.robot_pose)
    np.testing.assert_array_equal(batch.ball_xy[1:2], alone.ball_xy)


def test_clamp_to_contact_moves_bodies_just_to_touching() -> None:
    from linescan.world import clamp_to_contact

    r, ball_r = 0.0275, 0.033
    post = np.array([0.525, 0.15])
    into_post = post - (r - 1e-4) * np.array([1.0, 1.0]) / math.sqrt(2.0)
    pose = np.array(
        [
            [0.525 - r + 1e-4, 0.25, 0.3],  # a hair into the end wall beside the goal
            [0.0, 0.0, 0.0],
            [0.5, 0.31, 1.0],
            [0.595 - r + 1e-4, 0.0, 0.0],  # a hair into a goal box's back wall
            [0.56, -0.15 + r - 1e-4, 0.0],  # ... and into its side
            [*into_post, 2.0],  # a hair into a goal post, from the field
            [0.525 - r + 1e-4, 0.0, 0.3],  # across the mouth: in no wall, not moved
        ]
    )
    nan2, nan3 = [np.nan] * 2, [np.nan] * 3
    ball = np.array([nan2, [r + ball_r - 1e-4, 0.0], nan2, nan2, nan2, nan2, nan2])
    opponent = np.array([nan3, nan3, [0.44, 0.31, 0.0], nan3, nan3, nan3, nan3])
    p, b, o = clamp_to_contact(pose, ball, opponent)
    assert p[0, 0] == pytest.approx(0.525 - r) and p[0, 2] == 0.3
    assert p[3, 0] == pytest.approx(0.595 - r) and p[3, 1] == 0.0
    assert p[4, 1] == pytest.approx(-0.15 + r) and p[4, 0] == 0.56
    np.testing.assert_allclose(p[5, :2], post - r * np.array([1.0, 1.0]) / math.sqrt(2.0))
    np.testing.assert_array_equal(p[6], pose[6])
    assert np.all(disc_fits(p[[0, 3, 4, 5, 6], :2], r - 1e-9))  # (2: squeezed, see below)
    assert np.hypot(*(b[1] - p[1, :2])) == pytest.approx(r + ball_r)
    assert np.all(np.isnan(b[[0, 2]]))
    # A robot squeezed into a corner: on the field, and apart from the opponent.
    assert field_contains(p[2:, :2], r - 1e-12)[0] and field_contains(o[2:, :2], r - 1e-12)[0]
    assert np.hypot(*(p[2, :2] - o[2, :2])) >= 2 * r - 1e-4
    # Nothing moved that did not need to.
    np.testing.assert_array_equal(p[1], pose[1])
    out = render(pose, ball, opponent_pose=opponent, clamp=True)
    np.testing.assert_allclose(out.robot_pose, p)


def test_clamp_to_contact_parts_two_robots_in_the_open_symmetrically() -> None:
    from linescan.world import clamp_to_contact

    r = 0.0275
    pose = np.array([[0.0, 0.0, 0.5], [0.2, 0.1, 0.0]])
    opponent = np.array([[0.03, 0.0, 1.0], [0.4, 0.1, 0.0]])  # overlapping; well apart
    p, _, o = clamp_to_contact(pose, np.full((2, 2), np.nan), opponent)
    # Each moved half the overlap, straight apart, to touching; the headings kept.
    np.testing.assert_allclose(p[0], [0.015 - r, 0.0, 0.5], atol=1e-15)
    np.testing.assert_allclose(o[0], [0.015 + r, 0.0, 1.0], atol=1e-15)
    # Robots already apart are returned as they were, to the bit.
    np.testing.assert_array_equal(p[1], pose[1])
    np.testing.assert_array_equal(o[1], opponent[1])


def test_a_rough_1v1_keeps_every_body_in_the_field_and_every_frame_rendered() -> None:
    # Robots driving mostly forward into walls, corners, the ball and each other.
    platform = SimulatedPlatform(4, 2, seed=5, kickoff="random")
    rng = np.random.default_rng(1)
    in_a_box = 0
    for i in range(300):
        if i % 10 == 0:
            command = MotionRequest(np.clip(rng.normal(0.2, 0.15, (8, 2)), -0.3, 0.3))
        observation = platform.step(command)
        truth = platform.truth
        centre = truth.robot_pose[:, :2]
        # Each body in the outline, at most one sub-step's travel at top speed into a wall.
        assert np.all(disc_fits(centre, 0.0275 - 0.003)), i
        in_a_box += int(np.count_nonzero(goal_box_contains(centre, 0.0)))
        assert np.all(truth.labels >= 0) and np.all(truth.labels <= 3)
        assert np.all(np.isfinite(truth.ball_xy))
        assert np.all(np.isfinite(truth.rendering.distance))
        assert observation.scanline.shape == (8, 64)
    assert in_a_box > 0  # robots drove into the goal boxes too
    assert platform.truth.wall_collisions.sum() > 10
    assert platform.truth.robot_collisions.sum() > 0
