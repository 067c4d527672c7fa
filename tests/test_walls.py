"""The walls as constraints (``modeling.walls``) and the player's use of them and of the goals."""

from __future__ import annotations

import numpy as np
import pytest

from khepera import KHEPERA, PITCH, observation
from linescan.behaviour import Player
from linescan.errors import InputError
from linescan.labels import Label
from linescan.modeling.odometry import Odometry
from linescan.modeling.walls import into_pitch, off_pitch, on_pitch, pressing
from linescan.optics import pixel_edges
from linescan.representations.percept import Percept

R = 0.0275  # the Khepera's body radius


@pytest.mark.parametrize(
    ("point", "inside"),
    [
        ((0.1, -0.2), (0.1, -0.2)),  # on the pitch: kept
        ((0.0, 0.36), (0.0, 0.3125)),  # beyond a side wall: straight back
        ((-0.6, 0.2), (-0.4975, 0.2)),  # beyond an end wall beside the mouth
        ((0.55, 0.05), (0.55, 0.05)),  # in the goal box: kept
        ((0.62, -0.05), (0.5675, -0.05)),  # beyond the goal box's back
        ((0.62, 0.13), (0.4975, 0.13)),  # beyond the end wall, too wide for the box
        ((0.5, 0.31), (0.4818, 0.2943)),  # beyond a corner wall: back along its normal
    ],
)
def test_into_pitch_moves_a_point_onto_the_outline(point, inside):
    got = into_pitch(np.array([point]), R, PITCH)[0]
    np.testing.assert_allclose(got, inside, atol=1e-4)
    if not 0.5 * PITCH.length - R < abs(got[0]):  # the goal box is not "the pitch" there
        assert on_pitch(got, R - 1e-9, PITCH)


def test_into_pitch_keeps_shapes_and_nan():
    points = np.array([[[np.nan, np.nan], [0.0, -1.0]]])
    got = into_pitch(points, R, PITCH)
    assert got.shape == (1, 2, 2)
    assert np.isnan(got[0, 0]).all()
    np.testing.assert_allclose(got[0, 1], [0.0, -0.3125])
    # off_pitch adds the excesses: over the side wall and over the corners' line.
    assert off_pitch(np.array([0.0, -1.0]), R, PITCH) == pytest.approx(0.9114, abs=1e-4)


def _forward(metres: float) -> list[list[int]]:
    pulses = round(metres / KHEPERA.pulse_length)
    return [[pulses, pulses]]


@pytest.mark.parametrize(
    ("start", "believed_x"),
    [
        ((0.45, 0.25, 0.0), 0.4975),  # into the end wall: held at it
        ((0.45, 0.0, 0.0), 0.55),  # into the goal box: believed there
        ((0.0, 0.0, 0.0), 0.10),  # in the open: odometry alone
    ],
)
def test_the_player_keeps_its_believed_pose_on_the_pitch(start, believed_x):
    player = Player(KHEPERA, PITCH)
    player.step(observation(1, placement=[start]), _blind())
    player.step(observation(1, time=0.05, encoders=_forward(0.10)), _blind())
    assert player.pose.pose[0, 0] == pytest.approx(believed_x, abs=1e-4)
    assert player.pose.pose[0, 1] == pytest.approx(start[1], abs=1e-9)
    np.testing.assert_allclose(player.odometry.pose, player.pose.pose)


def _blind() -> Percept:
    return Percept.from_labels(np.zeros((1, 64), dtype=np.int8))


def test_a_goal_seen_whole_sets_the_heading_in_full():
    # From the centre spot the attacked goal's posts are at ±atan(0.15 / 0.525) = ±0.278 rad.
    centres = 0.5 * (pixel_edges(KHEPERA)[:-1] + pixel_edges(KHEPERA)[1:])
    labels = np.where(np.abs(centres) < np.arctan2(0.15, 0.525), Label.GOAL, Label.WALL)
    seen = Percept.from_labels(labels.astype(np.int8)[np.newaxis])
    player = Player(KHEPERA, PITCH)
    # Placed believing a heading of 0.1 rad; the goal in the middle says 0.
    player.step(observation(1, placement=[[0.0, 0.0, 0.1]]), seen)
    assert player.pose.pose[0, 2] == pytest.approx(0.0, abs=1e-9)
    # The posts' pixels fix the position too, to within the pixels' quantisation.
    np.testing.assert_allclose(player.pose.pose[0, :2], [0.0, 0.0], atol=1e-3)


def test_without_keep_on_pitch_the_belief_is_odometry_alone():
    # The episodes data protocol's players: their frames do not move with the behaviours.
    player = Player(KHEPERA, PITCH, keep_on_pitch=False)
    player.step(observation(1, placement=[[0.45, 0.25, 0.0]]), _blind())
    player.step(observation(1, time=0.05, encoders=_forward(0.10)), _blind())
    assert player.pose.pose[0, 0] == pytest.approx(0.55, abs=1e-4)


# Sensors s0 +85°, s1 +45°, s2 and s3 0°, s4 −45°, s5 −85°, s6 and s7 180°.
@pytest.mark.parametrize(
    ("sensor", "reading", "forward", "ball", "pressed"),
    [
        (2, 900, 0.01, None, True),  # a wall ahead while driving at it
        (2, 900, -0.01, None, False),  # ... while backing away from it
        (2, 900, 0.0, None, False),  # ... while turning on the spot
        (6, 900, -0.01, None, True),  # a wall behind while backing into it
        (2, 800, 0.01, None, False),  # below slip_reading: not yet touching
        (0, 1000, 0.01, None, False),  # a wall beside: driving along it
        (2, 1000, 0.01, (0.0605, 0.0, True), False),  # the ball pushed ahead in the open
        (1, 1000, 0.01, (0.0605, 0.0, True), False),  # ... read beside it: 45° < 33° + 30°
        (1, 1000, 0.01, (0.0605, 0.0, False), True),  # the wall beside a ball held by a wall
        (2, 1000, 0.01, (0.0605, 0.0, False), True),  # a ball held by a wall blocks too
        (2, 1000, 0.01, (0.20, 0.0, True), True),  # a ball too far to be what the sensor reads
        (2, 1000, 0.01, (0.0605, 1.2, True), True),  # a ball too far off: 1.2 rad > 63°
        (2, 1000, 0.01, (0.0605, 1.0, True), False),  # ... and one just within
    ],
)
def test_pressing_tells_a_pressed_obstacle_from_the_ball(sensor, reading, forward, ball, pressed):
    proximity = np.zeros((1, 8))
    proximity[0, sensor] = reading
    distance, bearing, free = (np.nan, np.nan, True) if ball is None else ball
    got = pressing(
        proximity,
        np.array([forward]),
        np.array([distance]),
        np.array([bearing]),
        KHEPERA,
        reading=0.85,
        sector=np.radians(60.0),
        ball_reach=0.14,
        ball_radius=0.033,
        ball_free=np.array([free]),
    )
    assert got.tolist() == [pressed]


def test_odometry_believes_a_share_of_the_travel():
    odometry = Odometry(KHEPERA)
    placed = observation(2, placement=[[0.0, 0.0, 0.0], [0.0, 0.1, 0.0]])
    np.testing.assert_array_equal(odometry.counted_travel(placed), np.zeros((2, 2)))
    odometry.update(placed)
    moved = observation(2, time=0.05, encoders=_forward(0.10) * 2)
    np.testing.assert_allclose(odometry.counted_travel(moved), np.full((2, 2), 0.10), atol=1e-4)
    assert odometry.pose[:, 0].tolist() == [0.0, 0.0]  # counting changed nothing
    belief = odometry.update(moved, np.array([0.5, 1.0]))
    np.testing.assert_allclose(belief.pose[:, 0], [0.05, 0.10], atol=1e-4)
    with pytest.raises(InputError, match=r"travel_share must have shape \(2,\); got \(3,\)"):
        odometry.update(moved, np.ones(3))


def test_the_player_believes_half_the_travel_while_it_presses_a_wall():
    player = Player(KHEPERA, PITCH)
    player.step(observation(1, placement=[[0.0, 0.0, 0.0]]), _blind())
    wall = [[0, 0, 1000, 1000, 0, 0, 0, 0]]
    player.step(observation(1, time=0.05, encoders=_forward(0.10), proximity=wall), _blind())
    assert player.pose.pose[0, 0] == pytest.approx(0.05, abs=1e-4)
    assert player.pose.speed[0] == pytest.approx(1.0, abs=2e-3)  # 0.05 m in 0.05 s
