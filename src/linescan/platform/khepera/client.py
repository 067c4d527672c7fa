"""The real Khepera over its serial line: the robot contract of :mod:`linescan.representations`.

:class:`KheperaPlatform` drives one robot over a
:class:`~linescan.platform.khepera.link.KheperaLink`: wheel speeds in m/s become ``D`` units,
the position counters (``H``, zeroed with ``G`` at the start) are the encoders, ``N`` the
proximity sensors and ``T,2,N`` the scanline; at connecting it probes the camera (``T,2,B``)
and sets its scan period (``T,2,U``) to the control period.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable

import numpy as np

from linescan.errors import InputError, SerialLinkError
from linescan.platform.khepera.config import DEFAULT_KHEPERA, KheperaSpec
from linescan.platform.khepera.link import KheperaLink, LinkTiming
from linescan.platform.khepera.protocol import PLACEMENT_SCALE
from linescan.representations.robot import (
    MotionRequest,
    Observation,
    PitchDescription,
    Platform,
    RobotDescription,
)

__all__ = [
    "KheperaPlatform",
    "default_start_pose",
    "khepera_description",
    "kheperasot_pitch",
    "speeds_to_units",
]


def khepera_description(spec: KheperaSpec = DEFAULT_KHEPERA) -> RobotDescription:
    """The nominal numbers of a Khepera I with the spec's camera (a K213), as a controller
    sees them."""
    units, sensors = spec.units, spec.sensors
    return RobotDescription(
        body_radius=units.body_radius,
        wheel_base=units.wheel_base,
        max_wheel_speed=units.max_wheel_speed,
        pulse_length=units.pulse_length,
        control_period=units.control_period,
        proximity_angles=tuple(math.radians(a) for a in sensors.proximity_angles_deg),
        proximity_max=sensors.proximity_max,
        camera=sensors.camera,
    )


def kheperasot_pitch() -> PitchDescription:
    """The FIRA KheperaSot pitch (Law 1), from the simulator's field numbers."""
    from linescan.world.config import DEFAULT_WORLD

    pitch = DEFAULT_WORLD.field
    return PitchDescription(
        length=pitch.length,
        width=pitch.width,
        goal_width=pitch.goal_width,
        corner_cut=pitch.corner_cut,
        goal_depth=pitch.goal_depth,
    )


def default_start_pose(pitch: PitchDescription) -> np.ndarray:
    """Own half, facing the attacked goal: ``(-length/4, 0, 0)`` in the attack frame, shape (3,)."""
    return np.array([-pitch.length / 4.0, 0.0, 0.0])


def speeds_to_units(speeds: np.ndarray, spec: KheperaSpec = DEFAULT_KHEPERA) -> np.ndarray:
    """Wheel speeds in m/s as ``D`` units (pulses per 10 ms), rounded and clipped.

    Parameters
    ----------
    speeds : numpy.ndarray of float, shape (..., 2)

    Returns
    -------
    numpy.ndarray of int64, same shape
    """
    units = np.rint(np.asarray(speeds, dtype=np.float64) / spec.units.speed_unit)
    limit = spec.units.max_speed_units
    return np.clip(units, -limit, limit).astype(np.int64)


class KheperaPlatform(Platform):
    """One real (or virtual) Khepera at the other end of a serial line.

    Parameters
    ----------
    port : str
        The robot's serial port or a pyserial URL.
    baud_rate : int, optional
        Default: the spec's (9600); the other rates are tried when nothing answers at it.
    start_pose : array_like, shape (3,), optional
        ``(x, y, θ)`` where the robot stands at the start, in its attack frame; default: own half,
        facing the attacked goal (:func:`default_start_pose`). It is the first observation's
        placement.
    pace : bool
        Make each :meth:`step` last at least ``control_period`` (what controllers assume), and
        report wall time as :attr:`Observation.time`. Off, steps run as fast as the link allows
        and the clock is the steps' nominal time, ``steps · control_period`` (a virtual Khepera
        in simulated time steps once per step, so the two clocks agree).
    virtual_placement : bool
        Ask the robot after each step where it was placed (linescan's ``Y`` extension): only a
        virtual Khepera answers it, with the simulator's kick-offs; then its start placement
        replaces ``start_pose``. Never for a real robot (it answers ``z,Protocol error``).
    spec : KheperaSpec
        Units, limits and link settings.
    on_failure, on_note : callable, optional
        See :class:`KheperaLink` (``on_note`` hears of a baud rate found by probing).

    Raises
    ------
    SerialLinkError
        When the port cannot be opened, the robot does not answer ``B`` at any rate
        (:meth:`KheperaLink.hello`) or no camera answers ``T,2,B``.

    At connecting it reads the versions (``B``, :attr:`version`; ``T,2,B``,
    :attr:`camera_version`), sets the scan period to the control period (``T,2,U``), stops the
    wheels and zeroes the counters.
    """

    def __init__(
        self,
        port: str,
        *,
        baud_rate: int | None = None,
        start_pose: object = None,
        pace: bool = True,
        virtual_placement: bool = False,
        spec: KheperaSpec = DEFAULT_KHEPERA,
        on_failure: Callable[[SerialLinkError], None] | None = None,
        on_note: Callable[[str], None] | None = None,
    ) -> None:
        self.spec = spec
        self.virtual_placement = virtual_placement
        self._steps = 0
        self.description = khepera_description(spec)
        self.pitch = kheperasot_pitch()
        pose = default_start_pose(self.pitch) if start_pose is None else start_pose
        pose = np.asarray(pose, dtype=np.float64)
        if pose.shape != (3,) or not np.all(np.isfinite(pose)):
            raise InputError(f"start_pose must be three finite numbers x, y, θ; got {start_pose!r}")
        self.pace = pace
        self.link = KheperaLink(
            port, baud_rate=baud_rate, spec=spec, on_failure=on_failure, on_note=on_note
        )
        try:
            self.version = self.link.hello()
            self.camera_version = self.link.probe_camera()
            # A new scan each control step (the virtual robot steps a control period a step).
            self.link.set_scan_period(self.description.control_period)
            self.link.query("D", (0, 0))
            self.link.query("G", (0, 0))
            self._start = time.monotonic()
            self._observation = self._read_observation(pose[np.newaxis, :])
        except BaseException:
            self.link.close()
            raise
        self._step_started = self._start

    @property
    def n_robots(self) -> int:
        return 1

    @property
    def timing(self) -> LinkTiming:
        """The frame rate the baud rate allows."""
        return self.link.timing

    def _placement(self, default: np.ndarray) -> np.ndarray:
        """The virtual robot's placement since the last step, or ``default``; shape (1, 3)."""
        if self.virtual_placement:
            placed, *pose = self.link.query("Y").tolist()
            if placed:
                return np.asarray(pose, dtype=np.float64)[np.newaxis, :] / PLACEMENT_SCALE
        return default

    def _read_observation(self, placement: np.ndarray) -> Observation:
        proximity = self.link.query("N").astype(np.int16)
        encoders = self.link.query("H")
        scanline = self.link.scanline()
        placement = self._placement(placement)
        if self.pace:
            clock = time.monotonic() - self._start
        else:
            clock = self._steps * self.description.control_period
        return Observation(
            time=clock,
            scanline=scanline[np.newaxis, :],
            proximity=proximity[np.newaxis, :],
            encoders=encoders[np.newaxis, :],
            placement=placement,
        )

    def observe(self) -> Observation:
        return self._observation

    def step(self, request: MotionRequest) -> Observation:
        speeds = request.checked(1, self.description.max_wheel_speed)
        left, right = speeds_to_units(speeds[0], self.spec).tolist()
        if self.pace:
            wait = self._step_started + self.description.control_period - time.monotonic()
            if wait > 0:
                time.sleep(wait)
        self._step_started = time.monotonic()
        self.link.query("D", (left, right))
        self._steps += 1
        self._observation = self._read_observation(np.full((1, 3), np.nan))
        return self._observation

    def close(self) -> None:
        """Stop the wheels (best effort: the robot's end may be gone already) and close the port."""
        try:
            self.link.query("D", (0, 0))
        except (SerialLinkError, OSError):  # pyserial's errors are OSErrors (a closed pty: EIO)
            pass
        finally:
            self.link.close()
