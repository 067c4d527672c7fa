"""Odometry: exact lines, spins and arcs; resets to placements; bad input."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from khepera import KHEPERA, observation
from linescan.errors import InputError
from linescan.modeling import Odometry, integrate_arcs, wheel_turn, wrap_angle
from linescan.modeling.odometry import encoder_turn_rates

PULSE = KHEPERA.pulse_length
BASE = KHEPERA.wheel_base


def _run(steps: list[tuple[int, int]], start=(0.0, 0.0, 0.0)) -> np.ndarray:
    odometry = Odometry(KHEPERA)
    counts = np.zeros(2, dtype=np.int64)
    odometry.update(observation(encoders=counts, placement=start))
    for i, (left, right) in enumerate(steps, 1):
        counts = counts + np.array([left, right])
        belief = odometry.update(observation(time=0.05 * i, encoders=counts))
    return belief.pose[0]


def test_constants_of_the_test_robot():
    assert PULSE == pytest.approx(8.333333e-5)
    assert BASE == 0.052


def test_straight_line():
    pose = _run([(1200, 1200)] * 5, start=(0.1, -0.2, math.pi / 2))
    np.testing.assert_allclose(pose, [0.1, -0.2 + 0.5, math.pi / 2], atol=1e-12)


def test_spin_on_the_spot():
    # Each wheel 312 pulses (0.026 m) the other way: 2 * 0.026 m / 0.052 m = 1 rad.
    pose = _run([(-312, 312)])
    np.testing.assert_allclose(pose, [0.0, 0.0, 1.0], atol=1e-12)


def test_one_wheel_still_turns_about_it():
    # Right wheel drives 0.052 * pi / 2: a quarter turn about the left wheel at (0, b/2).
    pulses = round(BASE * math.pi / 2 / PULSE)
    turn = pulses * PULSE / BASE
    pose = _run([(0, pulses)])
    expected = [BASE / 2 * math.sin(turn), BASE / 2 * (1 - math.cos(turn)), turn]
    np.testing.assert_allclose(pose, expected, atol=1e-12)


@settings(max_examples=30, deadline=None)
@given(
    left=st.integers(-600, 600),
    right=st.integers(-600, 600),
    parts=st.integers(1, 7),
)
def test_an_arc_in_parts_is_the_arc_whole(left, right, parts):
    whole = integrate_arcs(np.zeros((1, 3)), np.array([[left, right]]) * PULSE * parts, BASE)
    pose = np.zeros((1, 3))
    for _ in range(parts):
        pose = integrate_arcs(pose, np.array([[left, right]]) * PULSE, BASE)
    np.testing.assert_allclose(pose[:, :2], whole[:, :2], atol=1e-12)
    np.testing.assert_allclose(wrap_angle(pose[:, 2] - whole[:, 2]), 0.0, atol=1e-12)


def test_full_circle_comes_back():
    # Left wheel still, right wheel one full circle of radius b: back to the start.
    pulses_per_step = 100
    steps = round(2 * math.pi * BASE / PULSE / pulses_per_step)
    circle = steps * pulses_per_step * PULSE
    pose = _run([(0, pulses_per_step)] * steps)
    leftover = circle / BASE - 2 * math.pi
    assert abs(pose[2] - leftover) < 1e-9
    assert math.hypot(pose[0], pose[1]) < BASE * abs(leftover) + 1e-9


def test_batched_robots_are_independent_and_reset_to_placement():
    odometry = Odometry(KHEPERA)
    odometry.update(observation(2, encoders=[[0, 0], [0, 0]], placement=[[0, 0, 0], [0.2, 0, 3]]))
    belief = odometry.update(
        observation(2, time=0.05, encoders=[[120, 120], [0, 0]], placement=[[np.nan] * 3] * 2)
    )
    np.testing.assert_allclose(belief.pose[0], [0.01, 0.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(belief.pose[1], [0.2, 0.0, wrap_angle(3.0)], atol=1e-12)
    np.testing.assert_allclose(belief.speed, [0.2, 0.0], atol=1e-9)
    assert not belief.placed.any()
    belief = odometry.update(
        observation(
            2, time=0.1, encoders=[[240, 240], [5, 5]], placement=[[np.nan] * 3, [-0.3, 0.1, 0.5]]
        )
    )
    np.testing.assert_allclose(belief.pose[0], [0.02, 0.0, 0.0], atol=1e-12)
    np.testing.assert_allclose(belief.pose[1], [-0.3, 0.1, 0.5])
    assert belief.placed.tolist() == [False, True]


def test_never_placed_robot_has_no_pose():
    odometry = Odometry(KHEPERA)
    belief = odometry.update(observation())
    assert np.isnan(belief.pose).all()


def test_robot_count_may_not_change():
    odometry = Odometry(KHEPERA)
    odometry.update(observation(2))
    with pytest.raises(InputError, match="tracks 2 robots"):
        odometry.update(observation(1))


def test_bad_shapes():
    odometry = Odometry(KHEPERA)
    bad = observation()
    bad = type(bad)(
        bad.time, bad.scanline, bad.proximity, np.zeros((1, 3), np.int64), bad.placement
    )
    with pytest.raises(InputError, match="encoders must have shape"):
        odometry.update(bad)
    bad = observation()
    bad = type(bad)(bad.time, bad.scanline, bad.proximity, bad.encoders, np.zeros((1, 2)))
    with pytest.raises(InputError, match="placement must have shape"):
        odometry.update(bad)


def test_wrap_angle():
    np.testing.assert_allclose(
        wrap_angle([math.pi, -math.pi, 3 * math.pi / 2]), [-math.pi] * 2 + [-math.pi / 2]
    )


def test_wheel_turn_is_the_arc_of_the_two_wheels():
    # the right wheel 0.052 m ahead of the left over a 0.052 m base: one radian to the left
    assert wheel_turn(0.0, 0.052, 0.052) == 1.0
    assert wheel_turn(0.01, 0.01, 0.052) == 0.0
    travel = np.array([[0.01, -0.01], [0.0, 0.026]])
    np.testing.assert_array_equal(
        wheel_turn(travel[:, 0], travel[:, 1], 0.052), (travel[:, 1] - travel[:, 0]) / 0.052
    )
    # the odometry turns by it
    pose = integrate_arcs(np.zeros((2, 3)), travel, 0.052)
    np.testing.assert_array_equal(pose[:, 2], wrap_angle(wheel_turn(*travel.T, 0.052)))


def test_encoder_turn_rates_by_hand() -> None:
    # 624 pulses of the right wheel alone: 624 · 0.0833 mm / 52 mm = 1 rad, in 50 ms
    encoders = np.array([[0, 0], [0, 624], [0, 624], [10, 10], [10, -614]])
    time = np.array([0.0, 0.05, 0.10, 0.0, 0.05])
    episode = np.array([0, 0, 0, 1, 1])
    rates = encoder_turn_rates(encoders, time, episode, KHEPERA)
    # an episode's first frame is at rest, whatever the counters read
    np.testing.assert_allclose(rates, [0.0, 20.0, 0.0, 0.0, -20.0], atol=1e-9)
    assert encoder_turn_rates(encoders[:1], time[:1], episode[:1], KHEPERA) == [0.0]


def test_wrap_counts_is_the_one_rollover_formula():
    from linescan.modeling.odometry import wrap_counts

    half = 2.0**31
    assert wrap_counts(5.0, half) == 5.0
    assert wrap_counts(-7.0, half) == -7.0
    # 2**31 - 10 to -2**31 + 20: 30 pulses forward across the rollover.
    assert wrap_counts(float(-(2**31) + 20 - (2**31 - 10)), half) == 30.0
    assert np.isnan(wrap_counts(np.nan, half))


def test_the_ball_filter_takes_counts_across_the_rollover():
    """A filter whose counters wrap between two frames keeps its track (no turn no wheel can
    make), as when they do not wrap."""
    from khepera import KHEPERA
    from linescan.modeling.ball_track import BallTracker

    def run(offset):
        tracker = BallTracker(KHEPERA)
        labels = np.zeros((1, 64), dtype=np.int8)
        labels[0, 30:36] = 1
        from linescan.representations.percept import Percept
        from linescan.representations.robot import Observation

        tracks = []
        for k in range(4):
            counts = np.array([[offset + 3 * k, offset + 3 * k]], dtype=np.int64)
            counts = (counts + 2**31) % 2**32 - 2**31
            observation = Observation(
                time=0.05 * k,
                scanline=np.zeros((1, 64), dtype=np.uint8),
                proximity=np.zeros((1, 8), dtype=np.int16),
                encoders=counts,
                placement=np.full((1, 3), np.nan),
            )
            tracks.append(tracker.update(observation, Percept.from_labels(labels)))
        return [t.status.tolist() for t in tracks], [
            np.round(t.bearing, 9).tolist() for t in tracks
        ]

    assert run(2**31 - 4) == run(0)
