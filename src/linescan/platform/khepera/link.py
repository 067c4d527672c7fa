"""The serial link to a Khepera: one command in flight, its checked answer, recovery.

:class:`KheperaLink` sends one command and reads its answer through
:mod:`~linescan.platform.khepera.protocol`; a missing, garbled or short answer, an answer to
another command or a lost byte is detected, counted in :class:`LinkStats` and recovered from by
waiting for the line to fall quiet (so the rest of a late answer is discarded up to its line end)
and sending the command again. A time-out first waits as long again for a late answer (a slow
camera costs time, not a failure, and never a second command queued behind the first). Only
when ``retries`` attempts in a row fail does it raise a :class:`~linescan.errors.SerialLinkError`:
a frame is either read whole and checked, or not returned at all. Time-outs follow from the baud
rate, each command's time on the line and, for an image read, the camera's scan period.

:func:`link_timing` says what frame rate a baud rate allows.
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
    SCAN_PERIODS,
    answer_length,
    find_line_end,
    format_command,
    parse_answer,
)

__all__ = ["STEP_COMMANDS", "KheperaLink", "LinkStats", "LinkTiming", "link_timing"]

#: The commands of one control step, in the order :meth:`KheperaPlatform.step` sends them.
STEP_COMMANDS = ("D", "N", "H", "T,2,N")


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
    late : int
        Answers that came after their time-out and were taken all the same (no failure: the
        command was not sent again).
    sent : collections.Counter
        Commands written to the line, by key (one a query unless a failure made it retry).
    """

    answered: int = 0
    failures: Counter = field(default_factory=Counter)
    discarded_bytes: int = 0
    last_error: str = ""
    late: int = 0
    sent: Counter = field(default_factory=Counter)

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
        Default: the spec's (9600).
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
        #: The camera's scan period, seconds, once :meth:`set_scan_period` set it (the K213's
        #: 200 ms at power-on is assumed until then).
        self.scan_period = SCAN_PERIODS[0]
        #: When the last image read was sent (``time.monotonic``), the scan it was answered
        #: from: a frame's capture time.
        self.last_capture = float("nan")
        self._camera_extra = 0.0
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

    def timeout_for(self, key: str) -> float:
        """Seconds to wait for the answer to ``key``: the command's and its longest answer's
        time on the line at the link's baud rate, :attr:`LinkSpec.answer_timeout` beyond, and for
        an image read the camera's scan period (a scan may be under way) plus what slow answers
        of the camera have shown it needs."""
        serial_spec = self.spec.serial
        characters = len(key) + 8 + answer_length(key, self.spec)
        seconds = serial_spec.transfer_time(characters, self.timing.baud_rate)
        seconds += self.spec.link.answer_timeout
        if key.startswith("T,2,") and key not in ("T,2,B", "T,2,U"):
            seconds += self.scan_period + self._camera_extra
        return seconds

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
                    "timeout", f"no answer to {key} within {self.timeout_for(key):.3f} s ({got})"
                )
            try:
                waiting = self._port.in_waiting
                if not waiting:
                    self._port.timeout = remaining
                self._pending += self._port.read(max(waiting, 1))
            except serial.SerialException as exc:
                raise SerialLinkError("port", f"reading {self.port_name}: {exc}") from None
        line, self._pending = self._pending[:cut], self._pending[cut + 1 :]
        return line

    def _read_answer(self, key: str, command: bytes, deadline: float) -> bytes:
        """The answer line to ``command``, an echo of the command itself skipped."""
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
                values = self._attempt(key, command)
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

    def _attempt(self, key: str, command: bytes) -> np.ndarray:
        """Send ``command`` once and return its checked answer's values.

        A time-out does not send it again at once: the answer may still be coming (a slow
        camera). The link waits as long again for it; an answer to the command that arrives then
        is taken (:attr:`LinkStats.late`, and image reads get that much more time from then on),
        and only silence or anything else is a failure. So one command is in flight at a time.
        """
        stray = self._unasked_bytes()
        if stray:
            # Bytes nobody asked for: the tail of an answer given up on.
            raise SerialLinkError("garbled", f"{stray} stray bytes before {key}")
        sent = time.monotonic()
        timeout = self.timeout_for(key)
        self._port.write(command)
        self.stats.sent[key] += 1
        try:
            line = self._read_answer(key, command, sent + timeout)
        except SerialLinkError as exc:
            if exc.kind != "timeout":
                raise
            line = self._read_answer(key, command, sent + 2.0 * timeout)
            self.stats.late += 1
            if key.startswith("T,2,"):
                self._camera_extra = max(self._camera_extra, time.monotonic() - sent)
        values = parse_answer(key, line, self.spec)
        if self._unasked_bytes():
            # More came than one answer: the line above may be a late answer to an
            # earlier command, so trust neither.
            raise SerialLinkError("garbled", f"bytes beyond the answer to {key}")
        return values

    def hello(self) -> tuple[str, ...]:
        """The robot's version (``B``), the first thing asked.

        Raises
        ------
        SerialLinkError
            When nothing sensible answers, in one line that names the baud rate tried, the
            ``--baud`` option and the robot's mode switch (a wrong rate gives silence or noise).
        """
        try:
            return tuple(self.query("B").tolist())
        except SerialLinkError as exc:
            if exc.kind in ("port", "rejected"):
                raise
            rates = ", ".join(map(str, self.spec.serial.baud_rates))
            raise SerialLinkError(
                exc.kind,
                f"no Khepera answers B on {self.port_name} at {self.timing.baud_rate} baud "
                f"({exc.kind}): give the robot's rate with --baud ({rates}) and check its mode "
                "switch is on a serial-protocol mode of that rate",
            ) from None

    def probe_camera(self) -> tuple[str, ...]:
        """The K213's version (``T,2,B``): whether a camera answers at all.

        Raises
        ------
        SerialLinkError
            ``rejected``, saying so in one line, when the robot refuses ``T,2,B``: no K213
            turret is seated (or the robot's ROM does not pass turret commands on).
        """
        try:
            return tuple(self.query("T,2,B").tolist())
        except SerialLinkError as exc:
            if exc.kind != "rejected":
                raise
            raise SerialLinkError(
                "rejected",
                f"no K213 camera on {self.port_name}: the robot refuses T,2,B (is the turret "
                "seated, and the robot switched on with it?)",
            ) from None

    def set_scan_period(self, frame_interval: float) -> float:
        """Set the camera's scan period (``T,2,U``) for frames ``frame_interval`` seconds apart.

        The longest period of :data:`~linescan.platform.khepera.protocol.SCAN_PERIODS` that is
        no longer than the interval is taken (50 ms at the shortest), so that every frame read
        that far apart is a new scan.

        Returns
        -------
        float
            The period set, seconds (:attr:`scan_period`).
        """
        fitting = [p for p in SCAN_PERIODS if p <= frame_interval + 1e-9] or [min(SCAN_PERIODS)]
        period = max(fitting)
        self.query("T,2,U", (SCAN_PERIODS.index(period),))
        self.scan_period = period
        return period

    def scanline(self, wait_for_scan: bool = False) -> np.ndarray:
        """One camera frame (``T,2,N``), uint8 of shape (n_pixels,) of the spec's camera.

        Parameters
        ----------
        wait_for_scan : bool
            First wait until a scan period has passed since the last frame was asked for, so
            that the frame is a new scan, never the last one again (what ``record`` does; a
            control loop whose steps are a scan period apart need not).

        The time the frame was asked for, its capture time, is :attr:`last_capture`.
        """
        if wait_for_scan and math.isfinite(self.last_capture):
            wait = self.last_capture + self.scan_period - time.monotonic()
            if wait > 0:
                time.sleep(wait)
        self.last_capture = time.monotonic()
        return self.query("T,2,N").astype(np.uint8)
