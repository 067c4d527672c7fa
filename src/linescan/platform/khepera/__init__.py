"""The Khepera over its serial line, real or virtual, one job a module.

- :mod:`~linescan.platform.khepera.protocol`: the serial protocol as a pure codec; its docstring
  is **the command table** (``B D E G H N O L``, the K213's ``T,2,B`` … ``T,2,U`` and
  linescan's ``Y``), and
  :data:`~linescan.platform.khepera.protocol.COMMANDS` and
  :func:`~linescan.platform.khepera.protocol.command_table` are that table as data.
- :mod:`~linescan.platform.khepera.config`: every number of the link and the robot
  (:class:`KheperaSpec`), the camera behind ``T,2,N`` included.
- :mod:`~linescan.platform.khepera.link`: :class:`KheperaLink` (one command in flight, its
  checked answer, recovery; time-outs from the baud rate and the camera's scan period).
- :mod:`~linescan.platform.khepera.client`: :class:`KheperaPlatform` (the robot contract over
  the link).
- :mod:`~linescan.platform.khepera.virtual`: :class:`VirtualKhepera`, any platform behind the
  protocol on a pseudo-terminal (``linescan serve-serial``).
- :mod:`~linescan.platform.khepera.recording`: :func:`record_scanlines`, frames off the link
  into the CSV ``linescan predict`` reads (``linescan record``).

The names below are the package's public API; each module's own ``__all__`` lists the rest.
"""

from linescan.platform.khepera.client import (
    KheperaPlatform,
    default_start_pose,
    khepera_description,
    kheperasot_pitch,
    speeds_to_units,
)
from linescan.platform.khepera.config import DEFAULT_KHEPERA, KheperaSpec
from linescan.platform.khepera.link import KheperaLink, LinkStats, LinkTiming, link_timing
from linescan.platform.khepera.recording import record_scanlines
from linescan.platform.khepera.virtual import VirtualKhepera

__all__ = [
    "DEFAULT_KHEPERA",
    "KheperaLink",
    "KheperaPlatform",
    "KheperaSpec",
    "LinkStats",
    "LinkTiming",
    "VirtualKhepera",
    "default_start_pose",
    "khepera_description",
    "kheperasot_pitch",
    "link_timing",
    "record_scanlines",
    "speeds_to_units",
]
