"""The Webots example's Webots-free part, on recorded frames, and the controller on a replay."""

from __future__ import annotations

import importlib.util
import sys
import types
from pathlib import Path

import numpy as np
import pytest

from linescan.cameras import TSL1401
from linescan.data import paper_test, paper_train
from linescan.errors import InputError
from linescan.perception import make_recogniser
from linescan.platform.webots import describe_percept, scanline_from_webots_image, webots_image

CONTROLLER = (
    Path(__file__).resolve().parent.parent
    / "examples/webots/controllers/linescan_k213/linescan_k213.py"
)


@pytest.fixture(scope="module")
def frames():
    return paper_test(0).scanlines[:12]


@pytest.fixture(scope="module")
def recogniser():
    train = paper_train(0)
    return make_recogniser("fuzzy-v2").fit(train.scanlines, train.labels)


def test_bgra_bytes_become_the_scanline(frames):
    for row in frames:
        image = webots_image(row)
        assert len(image) == 256
        assert scanline_from_webots_image(image).tolist() == [row.tolist()]


def test_any_line_camera_is_as_wide_as_its_pixels(recogniser):
    row = (np.arange(TSL1401.n_pixels) * 2 % 256).astype(np.uint8)
    image = webots_image(row)
    assert len(image) == TSL1401.n_pixels * 4
    grey = scanline_from_webots_image(image, TSL1401.n_pixels, 1)
    assert grey.shape == (1, 128) and grey.tolist() == [row.tolist()]
    with pytest.raises(InputError, match="a 128x1 Webots image has 512 bytes"):
        scanline_from_webots_image(webots_image(row[:64]), TSL1401.n_pixels)
    percept = recogniser.predict(grey, camera=TSL1401)
    assert len(describe_percept(percept).split("  ")[0]) == 128


def test_grey_is_the_integer_mean_of_red_green_blue():
    # B, G, R, A of three pixels; Webots' imageGetGray is (r + g + b) / 3 in integers.
    pixels = np.zeros((64, 4), dtype=np.uint8)
    pixels[0] = (10, 20, 30, 255)
    pixels[1] = (255, 255, 254, 0)
    pixels[2] = (0, 0, 1, 255)
    grey = scanline_from_webots_image(pixels.tobytes())
    assert grey[0, :3].tolist() == [20, 254, 0]
    assert grey.shape == (1, 64) and grey.dtype == np.uint8
    two_rows = np.zeros((2, 64, 4), dtype=np.uint8)
    two_rows[1] = 200
    assert scanline_from_webots_image(two_rows.tobytes(), 64, 2).max() == 0


def test_bad_images_are_refused():
    with pytest.raises(InputError, match="a 64x1 Webots image has 256 bytes"):
        scanline_from_webots_image(b"\x00" * 64)
    with pytest.raises(InputError, match="got <class 'list'>"):
        scanline_from_webots_image([0] * 256)


def test_percept_of_recorded_frames(frames, recogniser):
    direct = recogniser.predict(frames)
    for n, row in enumerate(frames):
        via_webots = recogniser.predict(scanline_from_webots_image(webots_image(row)))
        assert describe_percept(via_webots) == describe_percept(direct, n)
    line = describe_percept(direct, 0)
    assert len(line.split("  ")[0]) == 64
    assert ("ball at pixel" in line) == bool(direct.ball_seen[0])


class ReplayRobot:
    """Webots' Robot for the controller, replaying recorded frames through the camera."""

    frames: np.ndarray = np.zeros((0, 64), dtype=np.uint8)

    def __init__(self):
        self._step = 0

    def getDevice(self, name):
        assert name == "k213"
        robot = self

        class Camera:
            def enable(self, period):
                assert period == 64

            def getWidth(self):
                return 64

            def getHeight(self):
                return 1

            def getImage(self):
                return webots_image(robot.frames[robot._step - 1])

        return Camera()

    def step(self, period):
        self._step += 1
        return -1 if self._step > len(self.frames) else 0


def test_controller_prints_one_percept_a_step(frames, recogniser, monkeypatch, capsys):
    ReplayRobot.frames = frames[:5]
    monkeypatch.setitem(sys.modules, "controller", types.SimpleNamespace(Robot=ReplayRobot))
    spec = importlib.util.spec_from_file_location("linescan_k213", CONTROLLER)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    monkeypatch.setattr(sys, "argv", ["linescan_k213", "fuzzy-v2"])
    module.main()
    printed = capsys.readouterr().out.splitlines()
    expected = recogniser.predict(frames[:5])
    assert printed == [describe_percept(expected, n) for n in range(5)]
