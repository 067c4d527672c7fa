"""Infra-red proximity sensors and wheel encoders."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from linescan.errors import InputError
from linescan.platform.simulated import SimulatedPlatform
from linescan.representations.robot import MotionRequest
from linescan.world import DEFAULT_WORLD
from linescan.world.sensors import Encoders, proximity_distance, proximity_readings

PROX = DEFAULT_WORLD.proximity


def facing_end_wall(sensor: int, distance: float, y: float = 0.25) -> np.ndarray:
    """A pose whose sensor ``sensor`` looks straight at the wall x = 0.525 from ``distance``."""
    heading = -PROX.angles[sensor]
    mx, my = PROX.mounts[sensor]
    mount = np.array([0.525 - distance, y])
    centre = mount - [
        mx * math.cos(heading) - my * math.sin(heading),
        mx * math.sin(heading) + my * math.cos(heading),
    ]
    return np.array([[centre[0], centre[1], heading]])


@pytest.mark.parametrize("sensor", range(8))
@pytest.mark.parametrize(("distance", "reading"), [(0.0, 1023), (0.02, 614), (0.045, 102)])
def test_each_sensor_reads_a_wall_at_a_known_distance(
    sensor: int, distance: float, reading: int
) -> None:
    pose = facing_end_wall(sensor, distance)
    got = proximity_readings(pose)
    assert got.dtype == np.int16 and got.shape == (1, 8)
    assert got[0, sensor] == reading  # 1023 · (1 − d / 0.05), rounded
    assert proximity_distance(pose)[0, sensor] == pytest.approx(distance, abs=1e-12)


@pytest.mark.parametrize("sensor", range(8))
def test_nothing_in_range_reads_zero(sensor: int) -> None:
    assert proximity_readings(facing_end_wall(sensor, 0.0501))[0, sensor] == 0
    assert np.all(proximity_readings(np.array([[0.0, 0.0, 0.7]])) == 0)


def test_ball_and_robots_are_seen_like_walls() -> None:
    pose = np.array([[0.0, 0.0, 0.0]])
    # Sensor 2 at (0.027, 0.0075) looks along +x: a ball whose near side is 0.01 m ahead.
    ball = np.array([[0.027 + 0.01 + 0.033, 0.0075]])
    assert proximity_readings(pose, ball)[0, 2] == 818
    other = np.array([[[0.027 + 0.02 + 0.0275, 0.0075]]])
    assert proximity_readings(pose, None, other)[0, 2] == 614
    # The back sensors see a robot right behind.
    behind = np.array([[[-0.026 - 0.0275, 0.0]]])
    assert np.all(proximity_readings(pose, None, behind)[0, 6:] > 900)


def test_a_mount_inside_a_wall_or_the_ball_reads_contact() -> None:
    # A body 1 mm inside the wall (more than the solver leaves) puts the front mounts in it.
    pose = np.array([[0.525 - 0.0265, 0.25, 0.0]])
    assert np.all(proximity_readings(pose)[0, 2:4] == 1023)
    ball = np.array([[0.0275 + 0.033 - 0.0015, 0.0]])  # 1.5 mm into the body: mounts inside
    assert np.all(proximity_readings(np.zeros((1, 3)), ball)[0, 2:4] == 1023)


def test_proximity_noise_is_seeded_and_one_percent_of_the_reading() -> None:
    pose = np.repeat(facing_end_wall(2, 0.02), 4000, axis=0)
    a = proximity_readings(pose, rng=np.random.default_rng(5))
    b = proximity_readings(pose, rng=np.random.default_rng(5))
    np.testing.assert_array_equal(a, b)
    assert not np.array_equal(a, proximity_readings(pose, rng=np.random.default_rng(6)))
    assert a[:, 2].std() == pytest.approx(0.01 * 613.8, rel=0.1)
    assert a[:, 2].mean() == pytest.approx(613.8, abs=1.0)


def test_encoders_carry_the_rounding() -> None:
    enc = Encoders(1)
    pulse = DEFAULT_WORLD.odometry.pulse_length
    for _ in range(1000):
        counts = enc.advance(np.array([[0.4 * pulse, -0.7 * pulse]]))
    np.testing.assert_array_equal(counts, [[400, -700]])
    assert counts.dtype == np.int64
    with pytest.raises(InputError, match="shape"):
        enc.advance(np.zeros((2, 2)))
    with pytest.raises(InputError, match="finite"):
        enc.advance(np.array([[np.nan, 0.0]]))


def run(speeds: tuple[float, float], seed: int, world=DEFAULT_WORLD) -> SimulatedPlatform:
    platform = SimulatedPlatform(seed=seed, world=world)
    platform.place([[-0.2, -0.1, 0.0]], [0.3, 0.25])
    request = MotionRequest([list(speeds)])
    for _ in range(20):
        platform.step(request)
    return platform


def test_encoder_counts_of_a_straight_drive_and_a_turn() -> None:
    # Ramp at 2 m/s² in 10 ms sub-steps: 0.003 + 0.008 + 0.013 m, then 17 × 0.015 m.
    straight = run((0.3, 0.3), seed=0)
    np.testing.assert_array_equal(straight.observe().encoders, [[3348, 3348]])
    turn = run((-0.3, 0.3), seed=0)
    np.testing.assert_array_equal(turn.observe().encoders, [[-3348, 3348]])


def dead_reckoning(encoders: np.ndarray, start: np.ndarray) -> np.ndarray:
    """Odometry of the counts of one step at a time (the test's own oracle)."""
    pulse = DEFAULT_WORLD.odometry.pulse_length
    x, y, theta = start
    for left, right in np.diff(encoders, axis=0) * pulse:
        theta_mid = theta + (right - left) / DEFAULT_WORLD.robot.wheel_base / 2
        x += (left + right) / 2 * math.cos(theta_mid)
        y += (left + right) / 2 * math.sin(theta_mid)
        theta += (right - left) / DEFAULT_WORLD.robot.wheel_base
    return np.array([x, y, theta])


@pytest.mark.parametrize("slip_std", [0.0, 0.02])
def test_odometry_drifts_with_slip_only(slip_std: float) -> None:
    world = replace(DEFAULT_WORLD, odometry=replace(DEFAULT_WORLD.odometry, slip_std=slip_std))
    platform = SimulatedPlatform(seed=4, world=world)
    platform.place([[-0.3, -0.1, 0.0]], [0.3, 0.25])
    counts = [platform.observe().encoders[0]]
    for _ in range(40):
        counts.append(platform.step(MotionRequest([[0.2, 0.25]])).encoders[0])
    est = dead_reckoning(np.array(counts), np.array([-0.3, -0.1, 0.0]))
    true = platform.truth.robot_pose[0]
    error = np.hypot(*(est[:2] - true[:2]))
    if slip_std == 0.0:
        assert error < 2e-3  # pulses' rounding and the chord only
    else:
        assert error > 2e-3
    # The encoders count the command, so they do not depend on the slip.
    # 0.003 + 0.008 + 38 × 0.01 m and 0.003 + 0.008 + 0.0121 + 37 × 0.0125 m.
    np.testing.assert_array_equal(counts[-1], [4692, 5827])


def brute_force_distance(pose: np.ndarray, ball: np.ndarray, other: np.ndarray) -> np.ndarray:
    """Reference: every sensor's ray against every wall segment and circle, one at a time."""
    from linescan.world.geometry import field_contains, goal_box_contains, wall_segments

    start, end = wall_segments(DEFAULT_WORLD.field)
    out = np.full((len(pose), 8), np.inf)
    for b, (x, y, theta) in enumerate(pose):
        for s, ((mx, my), angle) in enumerate(zip(PROX.mounts, PROX.angles, strict=True)):
            o = np.array(
                [
                    x + mx * math.cos(theta) - my * math.sin(theta),
                    y + mx * math.sin(theta) + my * math.cos(theta),
                ]
            )
            u = np.array([math.cos(theta + angle), math.sin(theta + angle)])
            if not (field_contains(o, 0.0) or goal_box_contains(o, 0.0)):
                out[b, s] = 0.0  # the mount is in a wall
                continue
            best = np.inf
            for a, e in zip(start, end, strict=True):
                edge = e - a
                det = u[0] * -edge[1] + u[1] * edge[0]
                if abs(det) < 1e-15:
                    continue
                rel = a - o
                t = (rel[0] * -edge[1] + rel[1] * edge[0]) / det
                v = (u[0] * rel[1] - u[1] * rel[0]) / det
                if t >= 0 and 0 <= v <= 1:
                    best = min(best, t)
            for centre, radius in ((ball[b], 0.033), (other[b], 0.0275)):
                if np.isnan(centre[0]):
                    continue
                off = o - centre
                if off @ off <= radius**2:
                    best = 0.0
                    continue
                along = off @ u
                disc = along**2 - (off @ off - radius**2)
                if disc >= 0 and along < 0:
                    best = min(best, -along - math.sqrt(disc))
            out[b, s] = best
    return out


def test_proximity_distance_matches_a_brute_force_caster() -> None:
    rng = np.random.default_rng(2)
    n = 300
    # Poses crowded near walls, corners and each other, so that most sensors see something.
    pose = np.column_stack(
        [rng.uniform(-0.5, 0.5, n), rng.uniform(-0.315, 0.315, n), rng.uniform(-4, 4, n)]
    )
    pose = pose[field_contains_body(pose)]
    near = pose[:, :2] + rng.uniform(-0.09, 0.09, (len(pose), 2))
    ball = np.where(rng.random((len(pose), 1)) < 0.8, near, np.nan)
    other = pose[:, :2] + rng.uniform(-0.1, 0.1, (len(pose), 2))
    got = proximity_distance(pose, ball, other[:, np.newaxis, :])
    want = brute_force_distance(pose, ball, other)
    reach = PROX.range
    np.testing.assert_allclose(np.minimum(got, reach), np.minimum(want, reach), atol=1e-9)
    assert np.mean(want < reach) > 0.2


def test_proximity_in_and_across_a_goal_box_matches_the_brute_force_caster() -> None:
    from linescan.world.geometry import disc_fits, field_contains

    rng = np.random.default_rng(8)
    cand = np.column_stack(
        [
            rng.choice([-1.0, 1.0], 4000) * rng.uniform(0.47, 0.57, 4000),
            rng.uniform(-0.15, 0.15, 4000),
            rng.uniform(-4, 4, 4000),
        ]
    )
    # Bodies a robot may reach beyond the playing area: in a box, across a mouth.
    pose = cand[disc_fits(cand[:, :2], 0.0275) & ~field_contains(cand[:, :2], 0.0275)][:300]
    assert len(pose) == 300
    ball = np.where(
        rng.random((300, 1)) < 0.5, pose[:, :2] + rng.uniform(-0.09, 0.09, (300, 2)), np.nan
    )
    other = np.full((300, 2), np.nan)
    got = proximity_distance(pose, ball, other[:, np.newaxis, :])
    want = brute_force_distance(pose, ball, other)
    np.testing.assert_allclose(np.minimum(got, 1.0), np.minimum(want, 1.0), atol=1e-9)
    assert np.mean(want < PROX.range) > 0.25


def test_readings_inside_a_goal_box() -> None:
    # Centred in the box, its body 10 mm from the back wall, facing it.
    pose = np.array([[0.595 - 0.0275 - 0.01, 0.0, 0.0]])
    dist = proximity_distance(pose)[0]
    np.testing.assert_allclose(dist[2:4], 0.0375 - 0.027)
    # Sensors 0 and 5 (85° left and right) from (0.012, ±0.0245): the sides at y = ±0.15.
    np.testing.assert_allclose(dist[[0, 5]], (0.15 - 0.0245) / math.sin(math.radians(85.0)))
    # 1023 · (1 - d / 0.05): the front pair at 10.5 mm, the 45° pair at 16.5 mm · √2 from the
    # back; the 85° pair's sides are out of range, and the rear pair looks out through the mouth.
    np.testing.assert_allclose(dist[[1, 4]], 0.0165 * math.sqrt(2.0))
    assert np.all(dist[6:] > 1.0)
    np.testing.assert_array_equal(proximity_readings(pose)[0], [0, 546, 808, 808, 546, 0, 0, 0])


def field_contains_body(pose: np.ndarray) -> np.ndarray:
    from linescan.world.geometry import field_contains

    return field_contains(pose[:, :2], DEFAULT_WORLD.robot.radius)
