"""A small deterministic Platform for the serial tests: every reading a formula of the step.

It stands in for the simulator behind the virtual Khepera, so that the protocol, the client and
the virtual robot are tested without physics: the scanline of step k is
``(7 k + 3 i) mod G`` for pixel i of a camera of G grey levels (the K213's 64 pixels of 256
levels by default), proximity sensor j reads ``(k + 100 j) mod 1024``, and the encoders
integrate the commanded wheel speeds exactly (``rint(v · period / pulse)`` a step).
"""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager

import numpy as np

from linescan.platform.khepera.client import khepera_description, kheperasot_pitch
from linescan.platform.khepera.config import DEFAULT_KHEPERA
from linescan.representations.robot import MotionRequest, Observation, Platform


class ScriptedPlatform(Platform):
    def __init__(self, n_robots: int = 1, camera: object = None) -> None:
        self.description = khepera_description(DEFAULT_KHEPERA.with_camera(camera))
        self.pitch = kheperasot_pitch()
        self._n = n_robots
        self.k = 0
        self.encoders = np.zeros((n_robots, 2), dtype=np.int64)
        self.requests: list[np.ndarray] = []
        self._observation = self._observe(placed=True)

    @property
    def n_robots(self) -> int:
        return self._n

    def scanline(self, k: int) -> np.ndarray:
        pixels = np.arange(self.description.n_pixels)
        return ((7 * k + 3 * pixels) % self.description.grey_levels).astype(np.uint8)

    def proximity(self, k: int) -> np.ndarray:
        return ((k + 100 * np.arange(8)) % 1024).astype(np.int16)

    def _observe(self, placed: bool) -> Observation:
        placement = np.full((self._n, 3), np.nan)
        if placed:
            placement[:] = [-0.2625, 0.0, 0.0]
        return Observation(
            time=self.k * self.description.control_period,
            scanline=np.tile(self.scanline(self.k), (self._n, 1)),
            proximity=np.tile(self.proximity(self.k), (self._n, 1)),
            encoders=self.encoders.copy(),
            placement=placement,
        )

    def observe(self) -> Observation:
        return self._observation

    def step(self, request: MotionRequest) -> Observation:
        speeds = request.checked(self._n, self.description.max_wheel_speed)
        self.requests.append(speeds)
        travel = speeds * self.description.control_period / self.description.pulse_length
        self.encoders += np.rint(travel).astype(np.int64)
        self.k += 1
        self._observation = self._observe(placed=False)
        return self._observation


@contextmanager
def served(platform: Platform | None = None, **options: object) -> Iterator[object]:
    """A virtual Khepera (``VirtualKhepera(platform, **options)``, by default in front of a fresh
    :class:`ScriptedPlatform`) answering on its pty in a thread for the block."""
    from linescan.platform.khepera.virtual import VirtualKhepera

    with VirtualKhepera(ScriptedPlatform() if platform is None else platform, **options) as robot:
        robot.serve_in_thread()
        yield robot
