"""A virtual Khepera on a pseudo-terminal: any :class:`~linescan.representations.Platform` behind
the robot's serial protocol, so that a controller written for the real robot runs unchanged.

:class:`VirtualKhepera` opens a pseudo-terminal (``os.openpty``); a client opens its slave end
(:attr:`VirtualKhepera.port`, or a symlink to it) as it would open ``/dev/ttyUSB0``. The robot
is robot 0 of the platform; the others (an opponent) are driven by an ``others`` callback.

Time runs in one of two ways:

- **simulated** (default): the platform steps once per control cycle of the client. A cycle is
  marked by a ``D`` command, or by a whole-line image read (``T,2,N``, ``T,2,M``, ``T,2,S``,
  ``T,2,T``) when no ``D`` came since the previous one (so a client that only reads frames,
  such as ``linescan record``, sees time flow). A ``D`` before the first image read (a client
  stopping the robot as it connects) is not a step: a client that connects, stops the wheels
  and reads its sensors sees the kick-off, as a controller run on the simulator directly does.
  A client then runs as fast as it can and the match is the same whatever the machine's speed.
- **real time**: the platform steps every ``control_period`` of wall time, with the wheel
  speeds last commanded, whatever the client does.

With ``baud_rate`` set, each command is answered only after its own characters' time on the line
and the answer leaves at that line's speed (11 bits a character, 8N2), so a client meets the
real robot's frame rate before it meets the robot. The robot's own processing time is not
modelled.

The camera behaves as KiKS models the K213: it holds the image of its last scan and scans anew
only when a scan period (``T,2,U``; 200 ms at power-on) has passed on the robot's clock, so a
client reading faster than its period gets the same image again; every image command answers
from that image (:func:`image_answer`). The counters wrap as a signed 32-bit counter does.

The robot speaks in its spec's units (:class:`~linescan.platform.khepera.config.UnitSpec`; a
Khepera II's 0.08 mm pulses and 8 mm/s speed units with ``ROBOTS["khepera2"]``): ``D`` speeds
become m/s for the platform, and the platform's encoder counts, in its own pulse length, become
the robot's pulses in ``H``, ``G`` and ``E``.

What the simulator does not model is answered from settings or models: ambient light (``O``)
reads :attr:`VirtualSpec.ambient_light`; the K213 light level (``T,2,L``) is KiKS' model of it
(:func:`light_level`: larger is darker); ``E`` reports the wheel speeds the encoders measured
over the last step. The extension ``Y`` (not a Khepera command) tells a
client that asks where the simulator last placed the robot: at the start and at each kick-off.
"""

from __future__ import annotations

import contextlib
import os
import select
import threading
import time
import tty
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from linescan.errors import InputError
from linescan.platform.khepera.config import DEFAULT_KHEPERA, KheperaSpec
from linescan.platform.khepera.protocol import (
    LINE_READS,
    PLACEMENT_SCALE,
    PROTOCOL_ERROR,
    SCAN_PERIODS,
    WINDOW_READS,
    ProtocolError,
    Request,
    find_line_end,
    format_answer,
    parse_command,
)
from linescan.representations.robot import MotionRequest, Observation, Platform

__all__ = ["VirtualKhepera", "VirtualSpec", "image_answer", "light_level"]

#: The image reads that mark a client's cycle in simulated time (whole-line reads).
FRAME_READS = (*LINE_READS, "T,2,M")


def light_level(image: np.ndarray, grey_levels: int = 256) -> int:
    """The K213's light level (``T,2,L``) of an image, as KiKS models it.

    KiKS computes ``(255 − max)·7 + 175 + 50·u + (max − mean)`` of the image in 256 grey levels,
    ``u`` uniform in [0, 1): about 200 in bright light, about 2,000 in the dark, so a larger
    level is a darker scene. Here ``u`` is its mean, 1/2, so the level is a function of the image.

    Parameters
    ----------
    image : numpy.ndarray of int, shape (n_pixels,)
    grey_levels : int
        The camera's grey levels (the image is scaled to 256 first).

    Returns
    -------
    int
    """
    grey = np.asarray(image, dtype=np.float64) * (256.0 / grey_levels)
    brightest = float(grey.max())
    return round((255.0 - brightest) * 7.0 + 200.0 + (brightest - float(grey.mean())))


def image_answer(key: str, image: np.ndarray, args: tuple[int, ...], spec: KheperaSpec) -> object:
    """The values the K213 answers to an image command, from the image it holds.

    Parameters
    ----------
    key : str
        ``T,2,N``, ``T,2,M``, ``T,2,O``, ``T,2,P``, ``T,2,Q``, ``T,2,R``, ``T,2,S``, ``T,2,T``
        or ``T,2,L`` (the table in :mod:`~linescan.platform.khepera.protocol`).
    image : numpy.ndarray of int, shape (n_pixels,)
        The camera's last scan.
    args : tuple of int
        The command's arguments (``s`` of ``T,2,Q`` and ``T,2,R``, 1-based).
    spec : KheperaSpec
        The camera (grey levels, for the 4-bit read and the light level).

    Returns
    -------
    numpy.ndarray of int64 or tuple of int
    """
    pixels = np.asarray(image, dtype=np.int64)
    camera = spec.sensors.camera
    if key in LINE_READS:
        return pixels[:: LINE_READS[key]]
    if key in WINDOW_READS:
        start = args[0] - 1
        return pixels[start : start + WINDOW_READS[key]]
    if key == "T,2,M":
        nibbles = pixels * 16 // camera.grey_levels
        return 16 * nibbles[0::2][: pixels.size // 2] + nibbles[1::2][: pixels.size // 2]
    if key == "T,2,O":
        return (int(np.argmax(pixels)) + 1,)
    if key == "T,2,P":
        return (int(np.argmin(pixels)) + 1,)
    if key == "T,2,L":
        level = min(max(light_level(pixels, camera.grey_levels), 0), spec.sensors.light_level_max)
        return divmod(level, 256)
    raise InputError(f"{key} is not an image command")


class _MatchOver(Exception):
    """A command would step the platform after :meth:`VirtualKhepera.finish`."""


@dataclass(frozen=True)
class VirtualSpec:
    """Settings of the virtual robot that the real one does not have.

    Attributes
    ----------
    version : tuple of str
        The ``B`` answer: linescan's major.minor as the "BIOS", and the protocol revision it
        speaks (5.01, as a Khepera I ROM of 1998 announces).
    camera_version : tuple of str
        The ``T,2,B`` answer (KiKS' K213 answers ``t,2,b,1,0``).
    ambient_light : int
        The ``O`` reading of every sensor (500: Webots' Khepera light sensor in the dark).
    read_size : int
        Bytes read from the pseudo-terminal at once.
    write_chunk : int
        Bytes written at once when the line speed is emulated.
    poll_interval : float
        Seconds between checks of the stop flag while idle.
    """

    version: tuple[str, str] = ("0.1", "5.01")
    camera_version: tuple[str, str] = ("1", "0")
    ambient_light: int = 500
    read_size: int = 4096
    write_chunk: int = 16
    poll_interval: float = 0.05


class VirtualKhepera:
    """Answer the Khepera protocol on a pseudo-terminal from robot 0 of ``platform``.

    Parameters
    ----------
    platform : Platform
        The world behind the robot (the simulator, or a scripted platform in tests).
    real_time : bool
        Step the platform on the wall clock instead of once per client cycle.
    baud_rate : int, optional
        Emulate this line speed for answers (default: as fast as the pseudo-terminal goes).
    link : str or pathlib.Path, optional
        Also make a symlink here to the pseudo-terminal (removed on :meth:`close`); an existing
        file that is not a symlink is refused.
    others : callable, optional
        ``others(observation) -> wheel speeds (B - 1, 2)`` for the platform's other robots;
        default: they stand still.
    on_step : callable, optional
        ``on_step(observation)`` after each step of the platform (to record the match).
    spec : KheperaSpec
        Limits, units (the robot's: ``ROBOTS["khepera2"]`` for a Khepera II) and line ends; its
        camera is the platform's (``T,2,N`` answers the
        platform's scanline, whatever its pixel count), set by
        :meth:`~linescan.platform.khepera.config.KheperaSpec.with_camera`.
    virtual : VirtualSpec
    """

    def __init__(
        self,
        platform: Platform,
        *,
        real_time: bool = False,
        baud_rate: int | None = None,
        link: str | Path | None = None,
        others: Callable[[Observation], np.ndarray] | None = None,
        on_step: Callable[[Observation], None] | None = None,
        spec: KheperaSpec = DEFAULT_KHEPERA,
        virtual: VirtualSpec = VirtualSpec(),
    ) -> None:
        if baud_rate is not None and baud_rate not in spec.serial.baud_rates:
            raise InputError(
                f"baud rate must be one of {', '.join(map(str, spec.serial.baud_rates))}; "
                f"got {baud_rate}"
            )
        self.platform = platform
        self.spec = spec.with_camera(platform.description.camera)
        self.virtual = virtual
        self.real_time = real_time
        self.baud_rate = baud_rate
        self.others = others
        self.on_step = on_step
        self.observation = platform.observe()
        self.previous = self.observation
        self._placement: np.ndarray | None = None
        self._note_placement()
        self.steps = 0
        self.commands = 0
        self.rejected = 0
        self._speeds = np.zeros(2)
        self._counter_offset = np.zeros(2, dtype=np.int64)
        self._leds = [0, 0]
        #: The camera's scan period, seconds (``T,2,U``; 200 ms at power-on).
        self.scan_period = SCAN_PERIODS[0]
        #: Scans the camera made (a read within a scan period of the last one makes none).
        self.scans = 0
        self._image: np.ndarray | None = None
        self._image_time = 0.0
        self._driven_since_frame = False
        self._framed = False
        self._buffer = b""
        self._stop = threading.Event()
        self._finished = False
        # Set only by close(): a stop still finishes the answer being written.
        self._closing = threading.Event()
        self._thread: threading.Thread | None = None
        self._master, self._slave = os.openpty()
        # Raw from the start: no echo, no \r → \n, before any client sets its own modes.
        tty.setraw(self._slave)
        self.port = os.ttyname(self._slave)
        self.link = None if link is None else Path(link)
        if self.link is not None:
            self._make_link(self.link)

    def _make_link(self, link: Path) -> None:
        if link.exists() and not link.is_symlink():
            self.close()
            raise InputError(f"--link {link} exists and is not a symlink; not replacing it")
        tmp = link.with_name(f".{link.name}.{os.getpid()}.tmp")
        tmp.unlink(missing_ok=True)
        tmp.symlink_to(self.port)
        os.replace(tmp, link)

    # -- the robot ---------------------------------------------------------------------------

    def _advance(self) -> None:
        """One control step of the platform with the wheel speeds last commanded."""
        if self._finished:
            raise _MatchOver
        n_robots = self.platform.n_robots
        speeds = np.zeros((n_robots, 2))
        speeds[0] = self._speeds
        if n_robots > 1 and self.others is not None:
            speeds[1:] = self.others(self.observation)
        self.previous = self.observation
        self.observation = self.platform.step(MotionRequest(speeds))
        self.steps += 1
        self._note_placement()
        if self.on_step is not None:
            self.on_step(self.observation)

    def _note_placement(self) -> None:
        row = self.observation.placement[0]
        if np.all(np.isfinite(row)):
            self._placement = row.copy()

    def _placement_answer(self) -> np.ndarray:
        """``Y``: (1, x, y, θ) in nanometres and nanoradians once after a placement, else zeros."""
        if self._placement is None:
            return np.zeros(4, dtype=np.int64)
        scaled = np.rint(self._placement * PLACEMENT_SCALE).astype(np.int64)
        self._placement = None
        return np.concatenate([[1], scaled])

    def _pulses(self, observation: Observation) -> np.ndarray:
        """Robot 0's encoders in the robot's pulses (the platform counts in its own)."""
        counts = observation.encoders[0].astype(np.int64)
        world, robot = self.platform.description.pulse_length, self.spec.units.pulse_length
        if world == robot:
            return counts
        return np.rint(counts * (world / robot)).astype(np.int64)

    def _measured_speed_units(self) -> np.ndarray:
        travelled = self._pulses(self.observation) - self._pulses(self.previous)
        periods = self.platform.description.control_period / self.spec.units.speed_period
        limit = self.spec.units.max_speed_units
        return np.clip(np.rint(travelled / periods), -limit, limit).astype(np.int64)

    def _counters(self) -> np.ndarray:
        """``H``: the encoders plus the offset ``G`` set, wrapped as a 32-bit counter wraps."""
        limit = self.spec.units.counter_limit
        counted = self._pulses(self.observation) + self._counter_offset
        return (counted + limit) % (2 * limit) - limit

    def _scan(self) -> np.ndarray:
        """The image the camera holds: scanned anew once a scan period has passed since the last
        scan (on the robot's clock), else the last scan again."""
        now = self.observation.time
        if self._image is None or now - self._image_time >= self.scan_period - 1e-9:
            self._image = np.array(self.observation.scanline[0])
            self._image_time = now
            self.scans += 1
        return self._image

    def answer(self, line: bytes) -> bytes:
        """The robot's answer to one command line (without its line end), line end included."""
        self.commands += 1
        try:
            request = parse_command(line, self.spec)
        except ProtocolError:
            self.rejected += 1
            return PROTOCOL_ERROR + self.spec.serial.answer_end
        return format_answer(request.key, self._execute(request), self.spec)

    def _execute(self, request: Request) -> object:
        key, args = request.key, request.args
        if key == "D":
            self._speeds = np.asarray(args, dtype=np.float64) * self.spec.units.speed_unit
            if not self.real_time:
                # A client's stop on connecting, before it has seen a frame, is not a step.
                if self._framed:
                    self._advance()
                self._driven_since_frame = True
            return ()
        if key in FRAME_READS:
            if not self.real_time and not self._driven_since_frame:
                self._advance()
            self._driven_since_frame = False
            self._framed = True
        if key.startswith("T,2,") and key not in ("T,2,B", "T,2,U"):
            return image_answer(key, self._scan(), args, self.spec)
        if key == "T,2,U":
            self.scan_period = SCAN_PERIODS[args[0]]
            return ()
        answers = {
            "B": lambda: self.virtual.version,
            "T,2,B": lambda: self.virtual.camera_version,
            "E": self._measured_speed_units,
            "H": self._counters,
            "N": lambda: self.observation.proximity[0],
            "O": lambda: np.full(self.spec.sensors.n_proximity, self.virtual.ambient_light),
            "Y": self._placement_answer,
        }
        if key in answers:
            return answers[key]()
        if key == "G":
            self._counter_offset = np.asarray(args, dtype=np.int64) - self._pulses(self.observation)
        elif key == "L":
            led, action = args
            self._leds[led] = 1 - self._leds[led] if action == 2 else action
        return ()

    @property
    def leds(self) -> tuple[int, int]:
        """The two LEDs, 0 off or 1 on."""
        return (self._leds[0], self._leds[1])

    # -- the line ----------------------------------------------------------------------------

    def _write(self, data: bytes) -> None:
        """Write all of ``data``, at the emulated line speed if one is set, unless stopped."""
        chunk = len(data) if self.baud_rate is None else self.virtual.write_chunk
        started = time.monotonic()
        sent = 0
        while sent < len(data) and not self._closing.is_set():
            _, writable, _ = select.select([], [self._master], [], self.virtual.poll_interval)
            if not writable:
                continue  # the client is not reading: wait, the kernel keeps what was sent
            sent += os.write(self._master, data[sent : sent + chunk])
            if self.baud_rate is not None:
                due = started + self.spec.serial.transfer_time(sent, self.baud_rate)
                delay = due - time.monotonic()
                if delay > 0:
                    time.sleep(delay)

    def _take_lines(self) -> list[bytes]:
        """Complete command lines in the buffer (ended by ``\\r`` or ``\\n``)."""
        lines = []
        while True:
            cut = find_line_end(self._buffer)
            if cut < 0:
                return lines
            line, self._buffer = self._buffer[:cut], self._buffer[cut + 1 :]
            if line:
                lines.append(line)

    def serve(self, duration: float | None = None) -> None:
        """Answer commands until :meth:`stop`, or for ``duration`` seconds of wall time."""
        if self._thread is None or not self._thread.is_alive():
            # close() waits for the thread that serves, whoever started it, before it closes
            # the descriptors: their numbers are soon another file's.
            self._thread = threading.current_thread()
        period = self.platform.description.control_period
        started = time.monotonic()
        next_step = started + period
        while not self._stop.is_set():
            now = time.monotonic()
            if duration is not None and now - started >= duration:
                return
            wait = self.virtual.poll_interval
            if self.real_time:
                if now >= next_step:
                    if self._finished:
                        return
                    self._advance()
                    next_step += period
                    continue
                wait = min(wait, next_step - now)
            try:
                readable, _, _ = select.select([self._master], [], [], max(wait, 0.0))
                if not readable:
                    continue
                self._buffer += os.read(self._master, self.virtual.read_size)
            except (OSError, ValueError):
                return  # the pseudo-terminal was closed
            lines = self._take_lines()
            if len(self._buffer) > self.spec.link.max_line:
                self._buffer = b""  # a line that never ends is noise, not a command
            for line in lines:
                if self._stop.is_set():
                    break
                if self.baud_rate is not None:
                    # The command's own time on the line, which the pty did not take.
                    time.sleep(self.spec.serial.transfer_time(len(line) + 1, self.baud_rate))
                try:
                    self._write(self.answer(line))
                except _MatchOver:
                    return
                except (OSError, ValueError):
                    return  # the pseudo-terminal was closed under the write

    def serve_in_thread(self) -> threading.Thread:
        """Start :meth:`serve` in a daemon thread and return it."""
        self._thread = threading.Thread(target=self.serve, name="virtual-khepera", daemon=True)
        self._thread.start()
        return self._thread

    def finish(self) -> None:
        """End the match: sensors are still answered, but :meth:`serve` returns, unanswered, at
        the next command that would step the platform."""
        self._finished = True

    def stop(self) -> None:
        """Make :meth:`serve` return once the answer being written is out."""
        self._stop.set()

    def close(self) -> None:
        """Stop serving, close the pseudo-terminal and remove the symlink."""
        self._closing.set()
        self.stop()
        if self._thread is not None and self._thread is not threading.current_thread():
            self._thread.join(timeout=2.0 * self.virtual.poll_interval + 1.0)
        for fd in (self._master, self._slave):
            with contextlib.suppress(OSError):
                os.close(fd)
        # Closed once: a second close must not close numbers that now name other files.
        self._master = self._slave = -1
        if self.link is not None and self.link.is_symlink():
            self.link.unlink()

    def __enter__(self) -> VirtualKhepera:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
