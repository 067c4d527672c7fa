"""The walls as constraints (``modeling.walls``) and the player's use of them and of the goals."""

from __future__ import annotations

import numpy as np
import pytest

from khepera import KHEPERA, PITCH, observation
from linescan.behaviour import Player
from linescan.labels import Label
from linescan.modeling.walls import into_pitch, off_pitch, on_pitch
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
