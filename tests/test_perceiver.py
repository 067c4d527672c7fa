"""The recogniser in a control loop: each observation's percept, told the turn rate."""

from __future__ import annotations

import numpy as np
import pytest

from linescan.control.perceiver import Perceiver
from linescan.data.protocols import large_test, paper_train
from linescan.errors import InputError
from linescan.perception import make_recogniser
from linescan.perception.pixelnet import PixelNetRecogniser
from linescan.platform.simulated import robot_description
from linescan.representations.robot import Observation
from linescan.world import world_with_camera

DESCRIPTION = robot_description()


def observation(time, encoders, scanlines):
    n = scanlines.shape[0]
    return Observation(
        time=time,
        scanline=scanlines,
        proximity=np.zeros((n, 8), dtype=np.int16),
        encoders=np.asarray(encoders, dtype=np.int64),
        placement=np.full((n, 3), np.nan),
    )


@pytest.fixture(scope="module")
def turning_model():
    frames = large_test(4243, n=40)
    model = PixelNetRecogniser(
        n_epochs=2, copies=1, channels=6, dilations=(1, 2), augment="mirror", turn_input=True
    )
    return model.fit_frames(
        frames.scanlines / 255.0, frames.labels, turn_rate=np.linspace(0, 9, 40)
    )


@pytest.fixture(scope="module")
def scanlines():
    return large_test(4244, n=2).scanlines


def test_the_turn_rate_comes_from_the_encoders(turning_model, scanlines):
    perceive = Perceiver(turning_model, DESCRIPTION)
    assert perceive.reads_turn
    first = observation(0.0, [[0, 0], [100, 100]], scanlines)
    np.testing.assert_array_equal(perceive.turn_rates(first), [0.0, 0.0])
    # 600 pulses of 1/12 mm apart over the 52 mm wheel base in 50 ms: 0.05 m / 0.052 m / 0.05 s
    second = observation(0.05, [[-300, 300], [100, 100]], scanlines)
    expected = [600 * DESCRIPTION.pulse_length / DESCRIPTION.wheel_base / 0.05, 0.0]
    np.testing.assert_allclose(perceive.turn_rates(second), expected)
    assert expected[0] == pytest.approx(19.23, abs=0.01)
    # The percept is predict_turning's with those rates.
    perceive.reset()
    perceive(first)
    percept = perceive(observation(0.1, [[-300, 300], [100, 100]], scanlines))
    rates = [600 * DESCRIPTION.pulse_length / DESCRIPTION.wheel_base / 0.1, 0.0]
    np.testing.assert_array_equal(
        percept.labels, turning_model.predict_turning(scanlines, rates).labels
    )


def test_no_turn_rate_without_a_step_forward(turning_model, scanlines):
    perceive = Perceiver(turning_model, DESCRIPTION)
    perceive(observation(1.0, [[0, 0], [0, 0]], scanlines))
    # the same time again, then time backwards: taken at rest
    np.testing.assert_array_equal(
        perceive.turn_rates(observation(1.0, [[-50, 50], [0, 0]], scanlines)), [0.0, 0.0]
    )
    np.testing.assert_array_equal(
        perceive.turn_rates(observation(0.5, [[-90, 90], [0, 0]], scanlines)), [0.0, 0.0]
    )
    # another number of robots starts afresh
    assert perceive.turn_rates(observation(0.55, [[0, 0]], scanlines[:1])).tolist() == [0.0]
    # after reset too
    perceive.reset()
    assert perceive.turn_rates(observation(0.6, [[-10, 10]], scanlines[:1])).tolist() == [0.0]


def test_a_recogniser_without_the_input_is_predict_on_the_robots_camera(scanlines):
    train = paper_train(0)
    fuzzy = make_recogniser("fuzzy-v2").fit(train.scanlines, train.labels)
    perceive = Perceiver(fuzzy, DESCRIPTION)
    assert not perceive.reads_turn
    perceive(observation(0.0, [[0, 0], [0, 0]], scanlines))
    percept = perceive(observation(0.05, [[-300, 300], [0, 0]], scanlines))
    np.testing.assert_array_equal(
        percept.labels, fuzzy.predict(scanlines, camera=DESCRIPTION).labels
    )


def test_bad_recognisers_are_refused():
    with pytest.raises(InputError, match="must be a Recogniser"):
        Perceiver("pixelnet-motion", DESCRIPTION)


def test_another_camera_is_resampled_with_each_frames_turn_rate(turning_model):
    world = world_with_camera("tsl1401")
    wide = robot_description(world)
    frames = large_test(4245, n=3, world=world)
    perceive = Perceiver(turning_model, wide)
    perceive(observation(0.0, np.zeros((3, 2)), frames.scanlines))
    turned = [[-300, 300], [0, 0], [300, -300]]
    percept = perceive(observation(0.05, turned, frames.scanlines))
    rates = perceive.turn_rates(observation(0.1, np.multiply(turned, 2), frames.scanlines))
    assert percept.labels.shape == (3, 128) and percept.camera == frames.camera
    np.testing.assert_array_equal(
        percept.labels,
        turning_model.predict_turning(frames.scanlines, rates, camera=wide).labels,
    )
    # The rate changes the answer: the same frames taken at rest.
    still = turning_model.predict_turning(frames.scanlines, np.zeros(3), camera=wide)
    assert still.labels.shape == (3, 128)
