"""A Khepera of the tests' own, written from the protocol table of ``docs/khepera.md`` alone.

It shares no code with linescan's robot end: it imports neither
:mod:`linescan.platform.khepera.virtual` nor the codec of
:mod:`linescan.platform.khepera.protocol`, parses every command line itself and writes every
answer itself, as a user who wrote a robot from the documentation would. It serves a
pseudo-terminal (``os.openpty``, set raw, as a serial port is) in a thread of its own, and it
can behave in the ways a real robot on a real line does (:data:`VARIANTS`):

- ``documented``: as the table says (answers end in ``\\r\\n``, ``b,5.02,5.01``);
- ``banner``: the ROM banner of K-Team's FAQ in front of the first answer (the robot switched
  on as the client connected);
- ``lf``: answers end in ``\\n`` alone;
- ``echo``: every command is echoed before its answer (a robot in a terminal mode);
- ``spaces``: two spaces before every answer's line end;
- ``version-5.02C`` and ``version-kiks``: ``b,5.02C,5.01`` and KiKS' ``b,2.2.0,2.2.0``;
- ``slow-camera``: every image read is answered after 400 ms;
- ``baud-38400``: the robot's mode switch is on 38400 baud: it answers only while the client's
  port is at 38400 (the pty keeps the speed the client set with ``tcsetattr``, and the fake
  reads it back with ``tcgetattr`` on its own end of the pty, :attr:`FakeKhepera.rates`);
- ``mute``: never answers (a robot switched off, or at a rate no client tries);
- ``no-k213-refused`` and ``no-k213-silent``: no turret: ``T,2,…`` is answered
  ``z,Protocol error``, or not at all.

The camera is the K213 of the table: 64 pixels of 256 grey levels; it scans anew when a scan
period (``T,2,U``; 200 ms at power-on) has passed on the wall clock, and image ``k`` is
``(7 k + 3 i) mod 256`` for pixel ``i``. The wheels integrate the ``D`` speeds on the wall
clock into the position counters.
"""

from __future__ import annotations

import contextlib
import os
import select
import termios
import threading
import time
import tty
from collections import Counter
from dataclasses import dataclass

#: The ROM banner K-Team's Khepera FAQ shows after a reset.
BANNER = (
    b"\r\nROM of minirobot KHEPERA, Edoardo Franzi K-Team S.A. October 22, 1998 Rev. 5.01\r\n"
    b"Serial Communication Protocol\r\n"
)

#: The K213's scan periods by the argument of ``T,2,U`` (the table), seconds.
SCAN_PERIODS = (0.2, 0.05, 0.1, 0.15, 0.25, 0.5, 1.0, 5.0)

#: termios speed constants back to bauds.
_SPEEDS = {
    getattr(termios, f"B{rate}"): rate for rate in (1200, 2400, 4800, 9600, 19200, 38400, 57600)
}
_SPEEDS.update({termios.B115200: 115200, termios.B230400: 230400})


@dataclass(frozen=True)
class Variant:
    """How one fake robot behaves (see the module's list).

    Attributes
    ----------
    answer_end : bytes
        What ends an answer.
    banner : bytes
        Written once, in front of the first answer.
    echo : bool
        Echo each command line, as received, before its answer.
    trailing : bytes
        Written between an answer and its line end.
    version : bytes
        The ``B`` answer after ``b,``.
    camera_delay : float
        Seconds an image read takes to answer.
    baud : int or None
        Answer only while the client's port is at this rate.
    mute : bool
        Never answer.
    turret : {"k213", "refused", "silent"}
        A K213 answers ``T,2,…``; or ``z,Protocol error``; or nothing does.
    """

    answer_end: bytes = b"\r\n"
    banner: bytes = b""
    echo: bool = False
    trailing: bytes = b""
    version: bytes = b"5.02,5.01"
    camera_delay: float = 0.0
    baud: int | None = None
    mute: bool = False
    turret: str = "k213"


VARIANTS = {
    "documented": Variant(),
    "banner": Variant(banner=BANNER),
    "lf": Variant(answer_end=b"\n"),
    "echo": Variant(echo=True),
    "spaces": Variant(trailing=b"  "),
    "version-5.02C": Variant(version=b"5.02C,5.01"),
    "version-kiks": Variant(version=b"2.2.0,2.2.0"),
    "slow-camera": Variant(camera_delay=0.4),
    "baud-38400": Variant(baud=38400),
    "mute": Variant(mute=True),
    "no-k213-refused": Variant(turret="refused"),
    "no-k213-silent": Variant(turret="silent"),
}

_REFUSED = b"z,Protocol error"


class Refused(Exception):
    """A line the robot cannot execute."""


def _integers(fields: list[bytes], count: int, low: int, high: int) -> list[int]:
    if len(fields) != count:
        raise Refused
    try:
        values = [int(f) for f in fields]
    except ValueError:
        raise Refused from None
    if any(not low <= v <= high for v in values):
        raise Refused
    return values


class FakeKhepera:
    """The robot of ``variant`` (a :class:`Variant` or its name in :data:`VARIANTS`) on a
    pseudo-terminal, served in a thread.

    Attributes
    ----------
    port : str
        The pty a client opens.
    heard : collections.Counter
        Command lines received, by key (``"B"``, ``"T,2,N"``), answered or not.
    rates : list of (str, int)
        Each command's key with the baud rate the client's port was at when it came.
    images : list of list of int
        The 64 grey levels behind every whole-image read (``T,2,N``, ``M``, ``S``, ``T``), in
        order.
    """

    def __init__(self, variant: str | Variant = "documented") -> None:
        self.variant = VARIANTS[variant] if isinstance(variant, str) else variant
        self.heard: Counter = Counter()
        self.rates: list[tuple[str, int]] = []
        self.images: list[list[int]] = []
        self._master, self._slave = os.openpty()
        tty.setraw(self._slave)
        self.port = os.ttyname(self._slave)
        self._stop = threading.Event()
        self._banner = self.variant.banner
        self._speeds = [0, 0]
        self._counters = [0.0, 0.0]
        self._moved = time.monotonic()
        self._period = SCAN_PERIODS[0]
        self._scan = -1
        self._scanned = float("-inf")
        self._thread = threading.Thread(target=self._serve, daemon=True)
        self._thread.start()

    # -- the line ------------------------------------------------------------------------------

    def _serve(self) -> None:
        buffer = b""
        while not self._stop.is_set():
            try:
                readable, _, _ = select.select([self._master], [], [], 0.05)
                if not readable:
                    continue
                buffer += os.read(self._master, 4096)
            except (OSError, ValueError):  # closed
                return
            while True:
                ends = [i for i in (buffer.find(b"\r"), buffer.find(b"\n")) if i >= 0]
                if not ends:
                    break
                cut = min(ends)
                line, end, buffer = buffer[:cut], buffer[cut : cut + 1], buffer[cut + 1 :]
                if line.strip():
                    self._hear(line.strip(), end)

    def _rate(self) -> int:
        return _SPEEDS.get(termios.tcgetattr(self._slave)[4], 0)

    def _hear(self, line: bytes, end: bytes) -> None:
        fields = line.split(b",")
        key = b",".join(fields[:3] if fields[0] == b"T" else fields[:1]).decode("ascii", "replace")
        self.heard[key] += 1
        rate = self._rate()
        self.rates.append((key, rate))
        variant = self.variant
        if variant.mute or (variant.baud is not None and rate != variant.baud):
            return
        answer = self._answer(fields)
        if answer is None:
            return
        out = self._banner + (line + end if variant.echo else b"")
        self._banner = b""
        out += answer + variant.trailing + variant.answer_end
        with contextlib.suppress(OSError, ValueError):
            os.write(self._master, out)

    # -- the robot -----------------------------------------------------------------------------

    def _move(self) -> None:
        now = time.monotonic()
        periods = (now - self._moved) / 0.010
        self._moved = now
        for side in (0, 1):
            self._counters[side] += self._speeds[side] * periods

    def _image(self) -> list[int]:
        now = time.monotonic()
        if now - self._scanned >= self._period:
            self._scan += 1
            self._scanned = now
        return [(7 * self._scan + 3 * i) % 256 for i in range(64)]

    def _answer(self, fields: list[bytes]) -> bytes | None:
        try:
            if fields[0] == b"T":
                return self._turret(fields)
            return self._base(fields[0], fields[1:])
        except Refused:
            return _REFUSED

    def _base(self, letter: bytes, args: list[bytes]) -> bytes:
        self._move()
        if letter == b"B" and not args:
            return b"b," + self.variant.version
        if letter == b"D":
            self._speeds = _integers(args, 2, -127, 127)
            return b"d"
        if letter == b"G":
            self._counters = [float(v) for v in _integers(args, 2, -(2**31), 2**31 - 1)]
            return b"g"
        if letter == b"L":
            _integers(args, 2, 0, 2)
            return b"l"
        if args:
            raise Refused
        if letter == b"E":
            return b"e,%d,%d" % tuple(self._speeds)
        if letter == b"H":
            wrapped = [(round(c) + 2**31) % 2**32 - 2**31 for c in self._counters]
            return b"h,%d,%d" % tuple(wrapped)
        if letter == b"N":
            return b"n," + b",".join(b"%d" % (100 * j + self.heard["N"] % 50) for j in range(8))
        if letter == b"O":
            return b"o," + b",".join([b"500"] * 8)
        raise Refused

    def _turret(self, fields: list[bytes]) -> bytes | None:
        if self.variant.turret == "silent":
            return None
        if self.variant.turret == "refused" or fields[1:2] != [b"2"] or len(fields) < 3:
            raise Refused
        sub, args = fields[2], fields[3:]
        prefix = b"t,2," + sub.lower()
        if sub == b"B" and not args:
            return prefix + b",1,0"
        if sub == b"U":
            (n,) = _integers(args, 1, 0, 7)
            self._period = SCAN_PERIODS[n]
            return prefix
        if sub not in b"NMOPQRSTL" or len(sub) != 1:
            raise Refused
        start = _integers(args, 1, 1, 64 - (8 if sub == b"Q" else 16) + 1) if sub in b"QR" else []
        if sub not in b"QR" and args:
            raise Refused
        if self.variant.camera_delay:
            time.sleep(self.variant.camera_delay)
        v = self._image()
        if sub in (b"N", b"M", b"S", b"T"):
            self.images.append(v)
        if sub == b"N":
            values = v
        elif sub == b"M":
            values = [16 * (v[i] >> 4) + (v[i + 1] >> 4) for i in range(0, 64, 2)]
        elif sub == b"O":
            values = [v.index(max(v)) + 1]
        elif sub == b"P":
            values = [v.index(min(v)) + 1]
        elif sub in b"QR":
            values = v[start[0] - 1 : start[0] - 1 + (8 if sub == b"Q" else 16)]
        elif sub == b"S":
            values = v[0::2]
        elif sub == b"T":
            values = v[0::4]
        else:  # L: larger is darker, hi·256 + lo
            values = list(divmod(200 + 7 * (255 - max(v)), 256))
        return prefix + b"," + b",".join(b"%d" % x for x in values)

    # -- life ----------------------------------------------------------------------------------

    def close(self) -> None:
        """Stop serving and close the pty."""
        self._stop.set()
        # The loop ends within a poll (or a slow camera's answer): only then are its
        # descriptors closed, and only once, since their numbers are soon another file's.
        self._thread.join(timeout=5.0)
        for fd in (self._master, self._slave):
            with contextlib.suppress(OSError):
                os.close(fd)
        self._master = self._slave = -1

    def __enter__(self) -> FakeKhepera:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()
