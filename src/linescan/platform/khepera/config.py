"""Every number of the Khepera's serial link and of its units, one frozen dataclass per concern.

The values and where each comes from (K-Team's documentation, the Player driver, KiKS, Webots)
are listed in ``docs/khepera.md``; where sources disagree, the choice is a setting here, a
:func:`dataclasses.replace` away, e.g.
``replace(DEFAULT_KHEPERA, units=replace(DEFAULT_KHEPERA.units, wheel_base=0.053))`` for KiKS'
wheel base.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from dataclasses import field as _field

from linescan.cameras import K213, LineCameraSpec, as_camera

__all__ = [
    "DEFAULT_KHEPERA",
    "ROBOTS",
    "KheperaSpec",
    "LinkSpec",
    "SensorRangeSpec",
    "SerialSpec",
    "UnitSpec",
    "robot_spec",
]


@dataclass(frozen=True)
class SerialSpec:
    """The serial line: speed, framing and line ends.

    Attributes
    ----------
    baud_rate : int
        Default speed (9600: what K-Team's FAQ, KiKS and kMatlab's examples use; the Player
        driver and the K6300 manual's "sercom" mode use 38400).
    baud_rates : tuple of int
        Speeds a Khepera can be set to by its mode jumpers.
    data_bits, stop_bits : int
        Framing: 8 data bits, no parity, 2 stop bits, no flow control.
    parity : str
        ``"N"``: no parity bit.
    command_end : bytes
        What the host ends a command with (``\\r``); the robot accepts ``\\n`` too.
    answer_end : bytes
        What the robot ends an answer with (``\\r\\n``).
    """

    baud_rate: int = 9600
    baud_rates: tuple[int, ...] = (9600, 19200, 38400, 57600, 115200)
    data_bits: int = 8
    parity: str = "N"
    stop_bits: int = 2
    command_end: bytes = b"\r"
    answer_end: bytes = b"\r\n"

    @property
    def bits_per_character(self) -> int:
        """Bits on the wire per character: one start bit, the data bits, the stop bits."""
        return 1 + self.data_bits + (0 if self.parity == "N" else 1) + self.stop_bits

    def transfer_time(self, n_characters: int | float, baud_rate: int | None = None) -> float:
        """Seconds that ``n_characters`` take on the line at ``baud_rate`` (default: ours)."""
        baud = self.baud_rate if baud_rate is None else baud_rate
        return n_characters * self.bits_per_character / baud


@dataclass(frozen=True)
class UnitSpec:
    """The robot's units and nominal geometry.

    Attributes
    ----------
    pulse_length : float
        Wheel travel of one encoder pulse, metres (1/12 mm on a Khepera I; 0.08 mm on a Khepera II).
    speed_period : float
        The speed unit of ``D`` and ``E`` is one pulse per this many seconds (10 ms), so one unit
        is ``pulse_length / speed_period`` ≈ 8.3 mm/s.
    max_speed_units : int
        Largest speed command, pulses per 10 ms (about 1 m/s).
    counter_limit : int
        Position counters are signed 32-bit, wrapping: ``-2³¹ <= value < 2³¹``.
    wheel_base : float
        Distance between the wheels' contact points, metres (Webots 0.052; KiKS 0.053).
    body_radius : float
        Radius of the round body, metres (0.0275: Ø 55 mm; Webots' bounding cylinder is Ø 57 mm,
        KiKS' Ø 58 mm).
    max_wheel_speed : float
        Fastest wheel speed a controller may ask for, m/s (0.30: what soccer controllers use; the
        protocol allows ``max_speed_units`` units).
    control_period : float
        Seconds a control step aims at (0.05: 20 Hz, as the simulator steps).
    """

    pulse_length: float = 1.0e-3 / 12.0
    speed_period: float = 0.010
    max_speed_units: int = 127
    counter_limit: int = 2**31
    wheel_base: float = 0.052
    body_radius: float = 0.0275
    max_wheel_speed: float = 0.30
    control_period: float = 0.05

    @property
    def speed_unit(self) -> float:
        """m/s of one speed unit (one pulse per ``speed_period``)."""
        return self.pulse_length / self.speed_period


@dataclass(frozen=True)
class SensorRangeSpec:
    """The sensors' value ranges and mounting as the protocol reports them, and the camera.

    Attributes
    ----------
    n_proximity : int
        Infra-red sensors answered by ``N`` (and ``O``).
    proximity_max : int
        10-bit readings: 1023 at contact, 0 when nothing is in range.
    proximity_angles_deg : tuple of float
        Direction of each sensor from the heading, degrees, counter-clockwise positive.
    light_max : int
        10-bit ambient light readings (``O``): 0 is brightest.
    camera : LineCameraSpec
        The line camera ``T,2,N`` reads: its pixels are the answer's values, its grey levels
        their range. The K213 (64 pixels of 256 grey levels, 36°: Webots' ``k213`` has a field
        of view of 0.6283 rad); :meth:`KheperaSpec.with_camera` sets another.
    light_level_max : int
        The K213 light level ``hi·256 + lo`` of ``T,2,L`` (two bytes).
    """

    n_proximity: int = 8
    proximity_max: int = 1023
    proximity_angles_deg: tuple[float, ...] = (85.0, 45.0, 0.0, 0.0, -45.0, -85.0, 180.0, 180.0)
    light_max: int = 1023
    camera: LineCameraSpec = K213
    light_level_max: int = 65535


@dataclass(frozen=True)
class LinkSpec:
    """How the client waits for answers and recovers from a bad one.

    Attributes
    ----------
    answer_timeout : float
        Seconds to wait for the rest of an answer beyond its time on the line.
    retries : int
        Times a command is sent again after a bad or missing answer before the error is raised.
    quiet_time : float
        Resynchronising: the line must stay silent this long (seconds) before a command is sent
        again, so that the rest of a late answer is not taken for the next one.
    max_line : int
        Longest answer accepted, or the longest answer of the table if that is longer (a
        ``T,2,N`` answer of the K213 is at most 263 characters; one of 128 pixels, 519).
    """

    answer_timeout: float = 0.25
    retries: int = 3
    quiet_time: float = 0.02
    max_line: int = 512


@dataclass(frozen=True)
class KheperaSpec:
    """All the Khepera's settings, gathered."""

    serial: SerialSpec = _field(default_factory=SerialSpec)
    units: UnitSpec = _field(default_factory=UnitSpec)
    sensors: SensorRangeSpec = _field(default_factory=SensorRangeSpec)
    link: LinkSpec = _field(default_factory=LinkSpec)

    def with_answer_timeout(self, seconds: float | None) -> KheperaSpec:
        """This spec with another :attr:`LinkSpec.answer_timeout` (None: unchanged)."""
        if seconds is None:
            return self
        from linescan.validation import as_number

        seconds = as_number(seconds, "answer timeout", minimum=0, strict=True)
        return replace(self, link=replace(self.link, answer_timeout=seconds))

    def with_camera(self, camera: object) -> KheperaSpec:
        """This spec with another camera behind ``T,2,N`` (:attr:`SensorRangeSpec.camera`).

        Parameters
        ----------
        camera : LineCameraSpec, str or RobotDescription
            As :func:`linescan.cameras.as_camera` reads it: a camera, a preset's name
            (``"tsl1401"``) or anything with ``n_pixels``, ``fov`` and ``grey_levels`` (a
            platform's description); None is the K213.

        Returns
        -------
        KheperaSpec
            ``self`` when its camera is that camera already.

        Raises
        ------
        InputError
            On an unknown name or numbers no camera may have.
        """
        camera = as_camera(camera)
        if camera == self.sensors.camera:
            return self
        return replace(self, sensors=replace(self.sensors, camera=camera))


#: The Khepera I with a K213 turret, as the sources in ``docs/khepera.md`` describe it.
DEFAULT_KHEPERA = KheperaSpec()

#: The robots ``--robot`` names: the Khepera I (1/12 mm a pulse, about 8.3 mm/s a speed unit)
#: and the Khepera II (0.08 mm a pulse, 8 mm/s a speed unit, K-Team's Khepera II manual), both
#: with signed 32-bit counters, the same serial protocol and a K213.
ROBOTS = {
    "khepera1": DEFAULT_KHEPERA,
    "khepera2": replace(
        DEFAULT_KHEPERA, units=replace(DEFAULT_KHEPERA.units, pulse_length=0.08e-3)
    ),
}


def robot_spec(name: str) -> KheperaSpec:
    """The spec of a robot of :data:`ROBOTS` by name (``"khepera1"``, ``"khepera2"``).

    Raises
    ------
    InputError
        On an unknown name.
    """
    if name not in ROBOTS:
        from linescan.errors import InputError

        raise InputError(f"unknown robot {name!r}; known: {', '.join(ROBOTS)}")
    return ROBOTS[name]
