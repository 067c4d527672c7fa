"""A ball held against the body: the sightings the flank sensors say fill the view."""

from __future__ import annotations

import numpy as np
import pytest

from khepera import KHEPERA, PITCH, observation
from linescan.behaviour import DEFAULT_BEHAVIOUR, Player
from linescan.behaviour.features import ball_memory_for
from linescan.behaviour.situation import flank_contact
from linescan.labels import Label
from linescan.modeling import filling_the_view
from linescan.representations.percept import Percept

RADIUS = 0.033  # the rules' ball, 66 mm
CONTACT = 0.0275 + RADIUS  # body radius plus ball radius: the ball's centre when touching
# asin(r / (R + r)) − fov / 2: within it of the heading, a touching ball fills the view.
LIMIT = 0.26277


def _fills(first, last, bearing, touching=True, flank=(False, False)) -> bool:
    got = filling_the_view(
        np.array([[first, last]]),
        np.array([bearing]),
        np.array([touching]),
        np.array([flank]),
        KHEPERA,
        RADIUS,
    )
    assert got.shape == (1,)
    return bool(got[0])


@pytest.mark.parametrize(
    ("first", "last", "bearing", "touching", "flank", "fills"),
    [
        (0, 40, 0.45, True, (False, False), True),  # cut left, no flank sensor: fills the view
        (0, 40, 0.45, True, (True, False), False),  # the left flank sensor reads it: believed
        (0, 40, 0.45, True, (False, True), True),  # the right one reads: not the ball's side
        (20, 63, -0.45, True, (False, False), True),  # cut right, the same on the right
        (20, 63, -0.45, True, (False, True), False),
        (0, 63, 0.0, True, (False, False), False),  # filling the view already
        (0, 40, 0.45, False, (False, False), False),  # not touching: the camera is believed
        (-1, -1, np.nan, True, (False, False), False),  # unseen
        (0, 40, LIMIT - 0.001, True, (False, False), False),  # within the limit
        (0, 40, LIMIT + 0.001, True, (False, False), True),  # just beyond it
        (10, 30, 0.30, True, (False, False), True),  # not cut at all, off to the left
    ],
)
def test_filling_the_view_rules(first, last, bearing, touching, flank, fills):
    assert _fills(first, last, bearing, touching, flank) is fills


def test_filling_the_view_is_batched():
    got = filling_the_view(
        np.array([[0, 40], [0, 40], [0, 63]]),
        np.array([0.45, 0.45, 0.0]),
        np.array([True, False, True]),
        np.zeros((3, 2), dtype=bool),
        KHEPERA,
        RADIUS,
    )
    np.testing.assert_array_equal(got, [True, False, False])


@pytest.mark.parametrize(
    ("sensor", "expected"),
    [
        (None, (False, False)),
        (1, (True, False)),  # 45° left
        (4, (False, True)),  # 45° right
        (0, (False, False)),  # 85° left: beside, not in front
        (2, (False, False)),  # straight ahead: neither flank
    ],
)
def test_flank_contact_reads_the_sensors_beside_the_view(sensor, expected):
    readings = np.zeros(8, dtype=np.int16)
    if sensor is not None:
        readings[sensor] = 1000
    got = flank_contact(observation(proximity=readings), KHEPERA, DEFAULT_BEHAVIOUR)
    assert got.shape == (1, 2)
    assert tuple(got[0]) == expected
    # Below avoid_reading (0.45 of 1023) nothing reads.
    readings[readings > 0] = 400
    assert not flank_contact(observation(proximity=readings), KHEPERA, DEFAULT_BEHAVIOUR).any()


def _pushing_memory():
    """The player's ball memory with a ball believed touching the front of a robot at the
    centre facing +x (seen twice filling the view)."""
    memory = ball_memory_for(KHEPERA, PITCH)
    pose, no = np.array([[0.0, 0.0, 0.0]]), np.array([False])
    full = np.full((1, 64), Label.BALL, dtype=np.int8)
    memory.update(0.0, Percept.from_labels(full), pose, no)
    memory.update(0.05, Percept.from_labels(full), pose, no)
    return memory, pose, no


@pytest.mark.parametrize(
    ("flank", "expected_y"),
    [
        ((False, False), 0.0),  # the half-labelled ball fills the view: straight ahead
        ((True, False), None),  # the left sensor reads the ball: where the camera says, left
    ],
)
def test_a_half_labelled_pushed_ball_stays_ahead_unless_the_flank_reads_it(flank, expected_y):
    memory, pose, no = _pushing_memory()
    labels = np.zeros((1, 64), dtype=np.int8)
    labels[0, :30] = Label.BALL  # cut on the left, its right "edge" at pixel 29
    belief = memory.update(
        0.1,
        Percept.from_labels(labels),
        pose,
        no,
        touching=np.array([True]),
        flank=np.array([flank]),
    )
    assert belief.seen[0]
    if expected_y is None:
        assert belief.position[0, 1] > 0.02
        assert belief.bearing[0] > LIMIT
    else:
        np.testing.assert_allclose(belief.position[0], [CONTACT, expected_y], atol=1e-9)


@pytest.mark.parametrize(("flank_check", "told"), [(True, (True, False)), (False, None)])
def test_the_player_tells_its_ball_memory_the_flank_sensors(flank_check, told):
    # The episodes protocol's players (flank_check=False) tell it nothing.
    player = Player(KHEPERA, PITCH, flank_check=flank_check)
    calls = []
    update = player.ball_memory.update

    def recording(*args, **kwargs):
        calls.append(kwargs.get("flank"))
        return update(*args, **kwargs)

    player.ball_memory.update = recording
    readings = np.zeros(8, dtype=np.int16)
    readings[1] = 900  # the left flank, 45°
    blind = Percept.from_labels(np.zeros((1, 64), dtype=np.int8))
    player.step(observation(1, placement=[[0.0, 0.0, 0.0]], proximity=readings), blind)
    assert len(calls) == 1
    if told is None:
        assert calls[0] is None
    else:
        assert tuple(calls[0][0]) == told
    assert player.pushing.shape == (1,) and not player.pushing[0]
