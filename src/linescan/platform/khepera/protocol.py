"""The Khepera's ASCII serial protocol as a pure codec: commands and answers, built and checked.

One command a line, an upper-case letter with comma-separated integer arguments, ended by
``\\r`` (``\\n`` accepted); the answer starts with the same letter in lower case and ends with
``\\r\\n`` (a reader here accepts ``\\r\\n``, ``\\n`` or ``\\r``, and spaces around it). The robot
answers anything it does not know with ``z,Protocol error``. A turret's commands are ``T`` with
the turret's number (2: the K213 line camera) and a sub-command letter; the answer repeats
them in lower case. The table (keys as :data:`COMMANDS` names them; pixels numbered 1 to 64, as
KiKS numbers them):

===========  =======================  ==================================================
command      answer                   meaning
===========  =======================  ==================================================
``B``        ``b,<bios>,<proto>``     version (text: ``5.02``, ``5.02C``, ``2.2.0``)
``D,l,r``    ``d``                    wheel speeds, pulses per speed period (10 ms)
``E``        ``e,l,r``                read the wheel speeds
``G,l,r``    ``g``                    set the position counters
``H``        ``h,l,r``                read the position counters, pulses (signed 32-bit,
                                      wrapping)
``N``        ``n,v0,…,v7``            proximity, 10 bits, 1023 = very close
``O``        ``o,v0,…,v7``            ambient light, 10 bits, 0 = brightest
``L,i,a``    ``l``                    LED i off (0), on (1) or toggled (2)
``T,2,B``    ``t,2,b,<ver>,<rev>``    the K213's software version (KiKS: ``t,2,b,1,0``)
``T,2,N``    ``t,2,n,v1,…,v64``       the image: 64 grey levels, 0 = dark
``T,2,M``    ``t,2,m,w1,…,w32``       the image at 4 bits: ``w = 16·(v_odd ≫ 4) + (v_even ≫ 4)``
``T,2,O``    ``t,2,o,i``              the brightest pixel's number
``T,2,P``    ``t,2,p,i``              the darkest pixel's number
``T,2,Q,s``  ``t,2,q,v_s,…,v_s+7``    8 pixels from pixel s (1 ≤ s ≤ 57)
``T,2,R,s``  ``t,2,r,v_s,…,v_s+15``   16 pixels from pixel s (1 ≤ s ≤ 49)
``T,2,S``    ``t,2,s,v1,v3,…,v63``    every 2nd pixel (32)
``T,2,T``    ``t,2,t,v1,v5,…,v61``    every 4th pixel (16)
``T,2,U,n``  ``t,2,u``                scan period n: 0 = 200 ms (at power-on), 1 = 50,
                                      2 = 100, 3 = 150, 4 = 250, 5 = 500, 6 = 1000,
                                      7 = 5000 ms (:data:`SCAN_PERIODS`)
``T,2,L``    ``t,2,l,hi,lo``          light level ``hi·256 + lo``: about 200 in bright
                                      light, up to about 2,000 in the dark (KiKS' model)
===========  =======================  ==================================================

The image commands answer from the image the camera last scanned: it scans again only when a
scan period has passed since its last scan (so a client that reads faster than its scan period
gets the same image again). Every pixel command answers in the pixels of the spec's camera
(:attr:`~linescan.platform.khepera.config.SensorRangeSpec.camera`): 64 for the K213, as above.

The whole-image reads a client may ask for instead of ``T,2,N`` (:data:`IMAGE_READS`: fewer
characters on the line, a faster frame) give frames of a reduced camera (:func:`read_camera`),
decoded by :func:`read_pixels`.

Nothing here touches a port: :mod:`linescan.platform.khepera.client` (the client) and
:mod:`linescan.platform.khepera.virtual` (the robot on a pseudo-terminal) both speak through it.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from functools import cache

import numpy as np

from linescan.cameras import LineCameraSpec
from linescan.errors import InputError, SerialLinkError
from linescan.platform.khepera.config import DEFAULT_KHEPERA, KheperaSpec

__all__ = [
    "COMMANDS",
    "EXTENSIONS",
    "IMAGE_READS",
    "LINE_ENDS",
    "LINE_READS",
    "NIBBLE_LEVELS",
    "PLACEMENT_SCALE",
    "PROTOCOL_ERROR",
    "SCAN_PERIODS",
    "WINDOW_READS",
    "CommandSpec",
    "ProtocolError",
    "Request",
    "answer_length",
    "command_table",
    "find_line_end",
    "format_answer",
    "format_command",
    "parse_answer",
    "parse_command",
    "read_camera",
    "read_pixels",
]

#: Every command of the table, by key.
COMMANDS = (
    "B",
    "D",
    "E",
    "G",
    "H",
    "N",
    "O",
    "L",
    "T,2,B",
    "T,2,N",
    "T,2,M",
    "T,2,O",
    "T,2,P",
    "T,2,Q",
    "T,2,R",
    "T,2,S",
    "T,2,T",
    "T,2,U",
    "T,2,L",
)

#: The K213's scan periods in seconds, by the argument of ``T,2,U`` (KiKS' table; 0, 200 ms,
#: is the period at power-on).
SCAN_PERIODS = (0.200, 0.050, 0.100, 0.150, 0.250, 0.500, 1.000, 5.000)

#: The whole-line image reads by command, with the step between the pixels they answer (from the
#: first pixel: ``T,2,S`` answers every 2nd pixel, ``T,2,T`` every 4th). With ``T,2,M`` these are
#: the reads that mark a client's cycle on the virtual robot.
LINE_READS = {"T,2,N": 1, "T,2,S": 2, "T,2,T": 4}

#: Pixels answered by ``T,2,Q,s`` and ``T,2,R,s``.
WINDOW_READS = {"T,2,Q": 8, "T,2,R": 16}

#: The whole-image reads by name (``linescan record --read``): every pixel (``T,2,N``), every
#: 2nd (``T,2,S``), every 4th (``T,2,T``), or every pixel at 4 bits, two a value (``T,2,M``).
IMAGE_READS = {"full": "T,2,N", "half": "T,2,S", "quarter": "T,2,T", "nibble": "T,2,M"}

#: Grey levels of a ``T,2,M`` pixel.
NIBBLE_LEVELS = 16

#: linescan's extension, answered only by the virtual Khepera (a real one answers
#: ``z,Protocol error``): ``Y`` → ``y,placed,x,y,θ``, where the simulator last placed the robot
#: (a kick-off), in its attack frame, nanometres and nanoradians; ``placed`` is 1 the first time
#: it is asked after a placement, else 0 with zeros.
EXTENSIONS = ("Y",)

#: Nanometres (and nanoradians) per metre (radian) in the ``Y`` answer.
PLACEMENT_SCALE = 1e9

#: The robot's answer to a line it cannot execute (without its line end).
PROTOCOL_ERROR = b"z,Protocol error"

#: The bytes that end a line, alone or as ``\r\n``: a command or an answer ends at either.
LINE_ENDS = b"\r\n"

_SIGNED = rb"-?\d{1,10}"
_UNSIGNED = rb"\d{1,10}"
#: A version field: any printable text without a comma (``5.02``, ``5.02C``, KiKS' ``2.2.0``).
_VERSION = rb"[!-+\--~][ -+\--~]*"


class ProtocolError(ValueError):
    """A command line the robot cannot execute; the robot answers :data:`PROTOCOL_ERROR`."""


@dataclass(frozen=True)
class CommandSpec:
    """One row of the protocol table.

    Attributes
    ----------
    key : str
        The command as sent without arguments (``"D"``, ``"T,2,N"``).
    arg_limits : tuple of (int, int)
        Inclusive bounds of each integer argument, in order.
    prefix : bytes
        The answer's fixed start (``b"d"``, ``b"t,2,n"``).
    n_values : int
        Values after the prefix.
    value_limits : (int, int) or None
        Inclusive bounds of every value; None for a version answer (``B``), whose fields are
        text, any number of them from one up (``n_values`` is what :func:`format_answer` writes).
    """

    key: str
    arg_limits: tuple[tuple[int, int], ...]
    prefix: bytes
    n_values: int
    value_limits: tuple[int, int] | None

    @property
    def answer_pattern(self) -> re.Pattern[bytes]:
        """The regular expression a whole answer line (without its end) must match."""
        return _answer_pattern(self)


@cache
def _answer_pattern(spec: CommandSpec) -> re.Pattern[bytes]:
    if spec.n_values == 0:
        return re.compile(re.escape(spec.prefix))
    if spec.value_limits is None:
        return re.compile(re.escape(spec.prefix) + b"(?:," + _VERSION + b")+")
    field = _SIGNED if spec.value_limits[0] < 0 else _UNSIGNED
    body = b"(?:," + field + b"){%d}" % spec.n_values
    return re.compile(re.escape(spec.prefix) + body)


@cache
def command_table(spec: KheperaSpec = DEFAULT_KHEPERA) -> dict[str, CommandSpec]:
    """The protocol table with the limits of ``spec``, by command key (see :data:`COMMANDS`)."""
    units, sensors = spec.units, spec.sensors
    pixels, grey = sensors.camera.n_pixels, (0, sensors.camera.max_level)
    speed = (-units.max_speed_units, units.max_speed_units)
    counter = (-units.counter_limit, units.counter_limit - 1)
    byte = (0, 255)
    rows = [
        CommandSpec("B", (), b"b", 2, None),
        CommandSpec("D", (speed, speed), b"d", 0, None),
        CommandSpec("E", (), b"e", 2, speed),
        CommandSpec("G", (counter, counter), b"g", 0, None),
        CommandSpec("H", (), b"h", 2, counter),
        CommandSpec("N", (), b"n", sensors.n_proximity, (0, sensors.proximity_max)),
        CommandSpec("O", (), b"o", sensors.n_proximity, (0, sensors.light_max)),
        CommandSpec("L", ((0, 1), (0, 2)), b"l", 0, None),
        CommandSpec("T,2,B", (), b"t,2,b", 2, None),
        *(
            CommandSpec(key, (), key.lower().encode(), len(range(0, pixels, step)), grey)
            for key, step in LINE_READS.items()
        ),
        CommandSpec("T,2,M", (), b"t,2,m", pixels // 2, byte),
        CommandSpec("T,2,O", (), b"t,2,o", 1, (1, pixels)),
        CommandSpec("T,2,P", (), b"t,2,p", 1, (1, pixels)),
        *(
            CommandSpec(key, ((1, pixels - n + 1),), key.lower().encode(), n, grey)
            for key, n in WINDOW_READS.items()
        ),
        CommandSpec("T,2,U", ((0, len(SCAN_PERIODS) - 1),), b"t,2,u", 0, None),
        CommandSpec("T,2,L", (), b"t,2,l", 2, byte),
        CommandSpec("Y", (), b"y", 4, (-(10**10 - 1), 10**10 - 1)),
    ]
    return {row.key: row for row in rows}


def _read_key(read: str) -> str:
    if read not in IMAGE_READS:
        raise InputError(f"unknown image read {read!r}; known: {', '.join(IMAGE_READS)}")
    return IMAGE_READS[read]


def read_camera(camera: LineCameraSpec, read: str = "full") -> LineCameraSpec:
    """The camera whose frames an image read of :data:`IMAGE_READS` gives, for ``camera``.

    ``full`` is ``camera`` itself; ``half`` and ``quarter`` keep every 2nd or 4th pixel across
    the same field of view (so each pixel looks half or one and a half of ``camera``'s pixels
    left of where the reduced camera puts it: 0.28° or 0.84° on the K213); ``nibble`` keeps the
    pixels at 16 grey levels. A reduced camera is named after ``camera`` (``k213-half``,
    ``k213-quarter``, ``k213-4bit``).

    Raises
    ------
    InputError
        On an unknown read.
    """
    key = _read_key(read)
    if read == "full":
        return camera
    if read == "nibble":
        pixels = 2 * (camera.n_pixels // 2)
        return LineCameraSpec(pixels, camera.fov, NIBBLE_LEVELS, f"{camera.name}-4bit"[:40])
    pixels = len(range(0, camera.n_pixels, LINE_READS[key]))
    return LineCameraSpec(pixels, camera.fov, camera.grey_levels, f"{camera.name}-{read}"[:40])


def read_pixels(read: str, values: np.ndarray) -> np.ndarray:
    """The frame an image read's answer holds (:func:`read_camera`'s pixels), uint8.

    ``T,2,M``'s values ``16·hi + lo`` are two pixels each, ``hi`` the first (an odd pixel of the
    table, numbered from 1); the other reads' values are the pixels.
    """
    values = np.asarray(values, dtype=np.int64)
    if _read_key(read) == "T,2,M":
        values = np.stack([values // NIBBLE_LEVELS, values % NIBBLE_LEVELS], axis=-1).reshape(-1)
    return values.astype(np.uint8)


def find_line_end(data: bytes) -> int:
    """Index of the first line end (``\\r`` or ``\\n``: :data:`LINE_ENDS`) in ``data``, or -1."""
    ends = [i for i in (data.find(b"\r"), data.find(b"\n")) if i >= 0]
    return min(ends) if ends else -1


def _row(key: str, spec: KheperaSpec) -> CommandSpec:
    table = command_table(spec)
    if key not in table:
        known = ", ".join(COMMANDS + EXTENSIONS)
        raise InputError(f"unknown Khepera command {key!r}; known: {known}")
    return table[key]


def format_command(
    key: str, args: tuple[int, ...] = (), spec: KheperaSpec = DEFAULT_KHEPERA
) -> bytes:
    """The bytes of one command line, ``b"D,10,-10\\r"``.

    Parameters
    ----------
    key : str
        One of :data:`COMMANDS`.
    args : tuple of int
        The command's integer arguments (two for ``D`` and ``G``, two for ``L``, none else).
    spec : KheperaSpec
        Limits and line end.

    Raises
    ------
    InputError
        On an unknown command, a wrong count of arguments, a non-integer or one out of range.
    """
    row = _row(key, spec)
    if len(args) != len(row.arg_limits):
        raise InputError(f"command {key} takes {len(row.arg_limits)} argument(s); got {len(args)}")
    parts = [key.encode()]
    for n, (value, (low, high)) in enumerate(zip(args, row.arg_limits, strict=True)):
        if isinstance(value, bool) or not isinstance(value, int | np.integer):
            raise InputError(f"argument {n} of command {key} must be an integer; got {value!r}")
        if not low <= value <= high:
            raise InputError(
                f"argument {n} of command {key} must lie in {low}..{high}; got {value}"
            )
        parts.append(b"%d" % value)
    return b",".join(parts) + spec.serial.command_end


@dataclass(frozen=True)
class Request:
    """A command line as the robot understood it: its key and integer arguments."""

    key: str
    args: tuple[int, ...]


def parse_command(line: bytes, spec: KheperaSpec = DEFAULT_KHEPERA) -> Request:
    """What a command line (without its line end) asks for.

    Raises
    ------
    ProtocolError
        On an unknown command, a wrong count of arguments, or an argument that is not an
        integer in range: everything the robot answers with :data:`PROTOCOL_ERROR`.
    """
    fields = line.strip(b" ").split(b",")
    key = fields[0].decode("ascii", "replace")
    if key == "T" and len(fields) >= 3:
        key, fields = b",".join(fields[:3]).decode("ascii", "replace"), fields[3:]
    else:
        fields = fields[1:]
    table = command_table(spec)
    if key not in table:
        raise ProtocolError(f"unknown command {line!r}")
    row = table[key]
    if len(fields) != len(row.arg_limits):
        raise ProtocolError(f"{key} takes {len(row.arg_limits)} argument(s); got {len(fields)}")
    args = []
    for field, (low, high) in zip(fields, row.arg_limits, strict=True):
        if not re.fullmatch(_SIGNED, field.strip(b" ")):
            raise ProtocolError(f"{key}: argument {field!r} is not an integer")
        value = int(field)
        if not low <= value <= high:
            raise ProtocolError(f"{key}: argument {value} outside {low}..{high}")
        args.append(value)
    return Request(key, tuple(args))


def format_answer(key: str, values: object = (), spec: KheperaSpec = DEFAULT_KHEPERA) -> bytes:
    """The bytes of the robot's answer to ``key``, ``b"n,0,12,…\\r\\n"``.

    Parameters
    ----------
    key : str
        One of :data:`COMMANDS`.
    values : array_like of int, shape (n_values,), or two version strings for ``B``
        The answer's values after its prefix.

    Raises
    ------
    InputError
        On a wrong count of values or a value out of the command's range.
    """
    row = _row(key, spec)
    end = spec.serial.answer_end
    if row.value_limits is None:
        texts = [str(v).encode() for v in values]  # type: ignore[attr-defined]
        if len(texts) != row.n_values:
            raise InputError(f"answer {row.prefix!r} takes {row.n_values} values; got {len(texts)}")
        return b",".join([row.prefix, *texts]) + end
    array = np.asarray(values, dtype=np.int64).reshape(-1)
    if array.size != row.n_values:
        raise InputError(f"answer {row.prefix!r} takes {row.n_values} values; got {array.size}")
    low, high = row.value_limits
    if array.size and (array.min() < low or array.max() > high):
        raise InputError(f"answer {row.prefix!r} values must lie in {low}..{high}")
    if not array.size:
        return row.prefix + end
    return row.prefix + b"," + ",".join(map(str, array.tolist())).encode() + end


def parse_answer(key: str, line: bytes, spec: KheperaSpec = DEFAULT_KHEPERA) -> np.ndarray:
    """The values of the robot's answer to ``key``.

    Parameters
    ----------
    key : str
        The command the answer is to (one of :data:`COMMANDS`).
    line : bytes
        The answer line, without its line end; spaces around it are ignored.

    Returns
    -------
    numpy.ndarray of int64, shape (n_values,)
        The values after the prefix (for ``B`` the version fields as text, ``str``, as many as
        the robot sent: ``b,5.02C,5.01`` and ``b,2.2.0,2.2.0`` are versions too).

    Raises
    ------
    SerialLinkError
        ``rejected`` for the robot's ``z,Protocol error``; ``wrong-answer`` for an answer that
        parses as the answer to another command; ``count`` for the right prefix with too few or
        too many values; ``garbled`` for anything else, including a value out of range.
    """
    row = _row(key, spec)
    line = line.strip(b" \t")
    if row.answer_pattern.fullmatch(line):
        if row.n_values == 0:
            return np.zeros(0, dtype=np.int64)
        fields = np.array(line[len(row.prefix) + 1 :].split(b","))
        if row.value_limits is None:
            return np.array([f.decode("ascii").strip() for f in fields.tolist()])
        values = fields.astype(np.int64)
        low, high = row.value_limits
        if values.min() < low or values.max() > high:
            raise SerialLinkError(
                "garbled", f"answer to {key} has a value outside {low}..{high}: {_show(line)}"
            )
        return values
    raise _diagnose(key, row, line, spec)


def _diagnose(key: str, row: CommandSpec, line: bytes, spec: KheperaSpec) -> SerialLinkError:
    """The error that says best why ``line`` is not the answer to ``key``."""
    if line.startswith(PROTOCOL_ERROR[:2]):
        return SerialLinkError("rejected", f"the robot refused {key}: {_show(line)}")
    fields = line.split(b",")
    prefix_fields = row.prefix.count(b",") + 1
    if b",".join(fields[:prefix_fields]) == row.prefix:
        got = len(fields) - prefix_fields
        if got != row.n_values and all(re.fullmatch(_SIGNED, f) for f in fields[prefix_fields:]):
            return SerialLinkError(
                "count", f"answer to {key} has {got} values, expected {row.n_values}: {_show(line)}"
            )
    for other in command_table(spec).values():
        if other.key != key and other.answer_pattern.fullmatch(line):
            return SerialLinkError(
                "wrong-answer", f"sent {key} but got the answer to {other.key}: {_show(line)}"
            )
    return SerialLinkError("garbled", f"answer to {key} does not parse: {_show(line)}")


def _show(line: bytes, limit: int = 60) -> str:
    text = repr(line)
    return text if len(text) <= limit else text[: limit - 3] + "..."


def answer_length(key: str, spec: KheperaSpec = DEFAULT_KHEPERA) -> int:
    """Characters of the longest answer to ``key``, line end included (263 for the K213's
    ``T,2,N``)."""
    row = _row(key, spec)
    if row.value_limits is None:
        digits = len("999.999") if row.n_values else 0
    else:
        digits = max(len(str(row.value_limits[0])), len(str(row.value_limits[1])))
    return len(row.prefix) + row.n_values * (1 + digits) + len(spec.serial.answer_end)
