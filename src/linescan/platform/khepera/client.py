"""The real Khepera over its serial line: the robot contract of :mod:`linescan.representations`.

:class:`KheperaLink` sends one command and reads its answer through
:mod:`~linescan.platform.khepera.protocol`; a missing, garbled or short answer, an answer to
another command or a lost byte is detected, counted in :class:`LinkStats` and recovered from by
waiting for the line to fall quiet (so the rest of a late answer is discarded up to its line end)
and sending the command again. Only when ``retries`` attempts in a row fail does it raise a
:class:`~linescan.errors.SerialLinkError`: a frame is either read whole and checked, or not
returned at all.

:class:`KheperaPlatform` drives one robot with it: wheel speeds in m/s become ``D`` units, the
position counters (``H``, zeroed with ``G`` at the start) are the encoders, ``N`` the proximity
sensors and ``T,2,N`` the scanline. :func:`link_timing` says what frame rate a baud rate allows.
"""

from __future__ import annotations

import math
import time
from collections import Counter
from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from linescan.errors import InputError, SerialLinkError
from linescan.platform.khepera.config import DEFAULT_KHEPERA, KheperaSpec
from linescan.platform.khepera.protocol import (
    LINE_ENDS,
    PLACEMENT_SCALE,
    answer_length,
    find_line_end,
    format_command,
    parse_answer,
)
from linescan.representations.robot import (
    MotionRequest,
    Observation,
    PitchDescription,
    Platform,
    RobotDescription,
)

__all__ = [
    "KheperaLink",
    "KheperaPlatform",
    "LinkStats",
    "LinkTiming",
    "default_start_pose",
    "khepera_description",
    "kheperasot_pitch",
    "link_timing",
    "speeds_to_units",
]

#: The commands of one control step, in the order :meth:`KheperaPlatform.step` sends them.
STEP_COMMANDS = ("D", "N", "H", "T,2,N")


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


@dataclass(frozen=True)
class LinkTiming:
    """What a baud rate allows.

    Attributes
    ----------
    baud_rate : int
    camera_time : float
        Seconds on the line of one ``T,2,N`` command and its longest answer.
    step_time : float
        Seconds on the line of one control step (``D``, ``N``, ``H`` and ``T,2,N``).
    """

    baud_rate: int
    camera_time: float
    step_time: float

    @property
    def camera_rate(self) -> float:
        """Scanlines per second that ``record`` can read, at most."""
        return 1.0 / self.camera_time

    @property
    def step_rate(self) -> float:
        """Control steps per second that ``drive`` can run, at most."""
        return 1.0 / self.step_time


def _round_trip_characters(key: str, spec: KheperaSpec) -> int:
    widest = {"D": (-spec.units.max_speed_units,) * 2}.get(key, ())
    if key == "D":
        command = format_command(key, widest, spec)
    else:
        command = format_command(key, (), spec)
    return len(command) + answer_length(key, spec)


def link_timing(baud_rate: int | None = None, spec: KheperaSpec = DEFAULT_KHEPERA) -> LinkTiming:
    """The line time of a camera frame and of a control step at ``baud_rate`` (default: spec's).

    A ``T,2,N`` round trip is 6 + 263 characters of 11 bits (8N2): 77 ms at 38400 baud, 26 ms
    at 115200. Processing time on the robot comes on top and is not modelled.
    """
    baud = spec.serial.baud_rate if baud_rate is None else int(baud_rate)
    if baud not in spec.serial.baud_rates:
        raise InputError(
            f"baud rate must be one of {', '.join(map(str, spec.serial.baud_rates))}; got {baud}"
        )
    camera = _round_trip_characters("T,2,N", spec)
    step = sum(_round_trip_characters(key, spec) for key in STEP_COMMANDS)
    return LinkTiming(
        baud_rate=baud,
        camera_time=spec.serial.transfer_time(camera, baud),
        step_time=spec.serial.transfer_time(step, baud),
    )


@dataclass
class LinkStats:
    """What the link has seen: commands answered, failures by kind, resynchronisations.

    Attributes
    ----------
    answered : int
        Commands answered correctly.
    failures : collections.Counter
        Failed attempts by :attr:`SerialLinkError.kind`.
    discarded_bytes : int
        Bytes thrown away while resynchronising.
    last_error : str
        The message of the most recent failure ('' if none).
    """

    answered: int = 0
    failures: Counter = field(default_factory=Counter)
    discarded_bytes: int = 0
    last_error: str = ""

    @property
    def n_failures(self) -> int:
        """Failed attempts of every kind."""
        return sum(self.failures.values())


class KheperaLink:
    """Commands and checked answers over one serial port, with recovery.

    Parameters
    ----------
    port : str
        A device (``/dev/ttyUSB0``, ``COM3``, a pseudo-terminal) or a pyserial URL.
    baud_rate : int, optional
        Default: the spec's (38400).
    spec : KheperaSpec
        Framing, limits, time-outs and retries.
    on_failure : callable, optional
        Called with each :class:`~linescan.errors.SerialLinkError` that a retry recovers from
        (for a log); the last one of a run of failures is raised instead.

    Raises
    ------
    SerialLinkError
        ``port`` when the port cannot be opened.
    """

    def __init__(
        self,
        port: str,
        *,
        baud_rate: int | None = None,
        spec: KheperaSpec = DEFAULT_KHEPERA,
        on_failure: Callable[[SerialLinkError], None] | None = None,
    ) -> None:
        import serial

        self.spec = spec
        self.timing = link_timing(baud_rate, spec)
        self.stats = LinkStats()
        self.on_failure = on_failure
        serial_spec = spec.serial
        longest = max(answer_length(key, spec) for key in ("T,2,N", "N", "H"))
        # Room for the camera's whole frame, however many pixels it has.
        self._max_line = max(spec.link.max_line, longest)
        self._timeout = spec.link.answer_timeout + serial_spec.transfer_time(
            longest, self.timing.baud_rate
        )
        try:
            self._port = serial.serial_for_url(
                port,
                baudrate=self.timing.baud_rate,
                bytesize=serial_spec.data_bits,
                parity=serial_spec.parity,
                stopbits=serial_spec.stop_bits,
                xonxoff=False,
                rtscts=False,
                timeout=self._timeout,
                write_timeout=self._timeout,
            )
        except (serial.SerialException, ValueError) as exc:
            raise SerialLinkError("port", f"cannot open {port}: {exc}") from None
        self.port_name = port
        self._pending = b""
        self._port.reset_input_buffer()

    def close(self) -> None:
        """Close the port."""
        self._port.close()

    def __enter__(self) -> KheperaLink:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def _read_line(self, key: str, deadline: float) -> bytes:
        """One answer line without its end (``\\r\\n``, ``\\n`` or ``\\r``); a timeout is an error.

        Empty lines (the rest of a ``\\r\\n`` whose ``\\r`` ended the line before) are skipped.
        Reads whatever has arrived at once rather than a byte a call (pyserial's ``read_until``
        costs a system call per byte: about 1 ms for a frame).
        """
        import serial

        while True:
            self._pending = self._pending.lstrip(LINE_ENDS)
            cut = find_line_end(self._pending)
            if cut >= 0:
                break
            if len(self._pending) >= self._max_line:
                raise SerialLinkError(
                    "garbled", f"answer to {key} has no line end in {len(self._pending)} bytes"
                )
            remaining = deadline - time.monotonic()
            if remaining <= 0:
                got = f"after {self._pending[:40]!r}" if self._pending else "nothing"
                raise SerialLinkError(
                    "timeout", f"no answer to {key} within {self._timeout:.3f} s ({got})"
                )
            try:
                waiting = self._port.in_waiting
                self._pending += self._port.read(max(waiting, 1))
            except serial.SerialException as exc:
                raise SerialLinkError("port", f"reading {self.port_name}: {exc}") from None
        line, self._pending = self._pending[:cut], self._pending[cut + 1 :]
        return line

    def _read_answer(self, key: str, command: bytes) -> bytes:
        """The answer line to ``command``, an echo of the command itself skipped."""
        deadline = time.monotonic() + self._timeout
        echo = command.strip(LINE_ENDS + b" ")
        while True:
            line = self._read_line(key, deadline)
            if line.strip(b" ") != echo:
                return line

    def _unasked_bytes(self) -> int:
        """Bytes received that no answer has claimed (line ends alone do not count)."""
        waiting = self._port.in_waiting
        if waiting:
            self._pending += self._port.read(waiting)
        self._pending = self._pending.lstrip(LINE_ENDS)
        return len(self._pending)

    def _resynchronise(self) -> None:
        """Discard input until the line has been quiet for ``quiet_time``."""
        quiet = self.spec.link.quiet_time
        self.stats.discarded_bytes += len(self._pending)
        self._pending = b""
        deadline = time.monotonic() + self._timeout
        last_byte = time.monotonic()
        while time.monotonic() < deadline:
            waiting = self._port.in_waiting
            if waiting:
                self.stats.discarded_bytes += len(self._port.read(waiting))
                last_byte = time.monotonic()
            elif time.monotonic() - last_byte >= quiet:
                return
            else:
                time.sleep(quiet / 4.0)

    def query(self, key: str, args: tuple[int, ...] = ()) -> np.ndarray:
        """Send one command and return the values of its checked answer.

        Parameters
        ----------
        key : str
            One of :data:`~linescan.platform.khepera.protocol.COMMANDS`.
        args : tuple of int
            Its arguments.

        Returns
        -------
        numpy.ndarray of int64, shape (n_values,)
            See :func:`~linescan.platform.khepera.protocol.parse_answer`.

        Raises
        ------
        SerialLinkError
            After ``retries`` further attempts have failed too (the last failure).
        InputError
            On an unknown command or bad arguments.
        """
        import serial

        command = format_command(key, args, self.spec)
        attempts = self.spec.link.retries + 1
        for attempt in range(attempts):
            try:
                stray = self._unasked_bytes()
                if stray:
                    # Bytes nobody asked for: the tail of an answer given up on.
                    raise SerialLinkError("garbled", f"{stray} stray bytes before {key}")
                self._port.write(command)
                values = parse_answer(key, self._read_answer(key, command), self.spec)
                if self._unasked_bytes():
                    # More came than one answer: the line above may be a late answer to an
                    # earlier command, so trust neither.
                    raise SerialLinkError("garbled", f"bytes beyond the answer to {key}")
            except serial.SerialTimeoutException:
                error = SerialLinkError("timeout", f"writing {key} to {self.port_name} timed out")
            except SerialLinkError as exc:
                error = exc
            else:
                self.stats.answered += 1
                return values
            self.stats.failures[error.kind] += 1
            self.stats.last_error = str(error)
            if error.kind == "port":
                raise error
            # Clean the line even before giving up, so the next command starts afresh.
            self._resynchronise()
            if attempt == attempts - 1:
                raise error
            if self.on_failure is not None:
                self.on_failure(error)
        raise AssertionError("unreachable")  # pragma: no cover

    def scanline(self) -> np.ndarray:
        """One camera frame (``T,2,N``), uint8 of shape (n_pixels,) of the spec's camera."""
        return self.query("T,2,N").astype(np.uint8)


class KheperaPlatform(Platform):
    """One real (or virtual) Khepera at the other end of a serial line.

    Parameters
    ----------
    port : str
        The robot's serial port or a pyserial URL.
    baud_rate : int, optional
        Default: the spec's (38400).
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
    on_failure : callable, optional
        See :class:`KheperaLink`.

    Raises
    ------
    SerialLinkError
        When the port cannot be opened or the robot does not answer ``B``.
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
        self.link = KheperaLink(port, baud_rate=baud_rate, spec=spec, on_failure=on_failure)
        try:
            self.version = tuple(self.link.query("B").tolist())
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
