"""Recording camera frames off a robot's serial link into the CSV that ``linescan predict`` reads.

:func:`record_scanlines` sets the camera's shortest scan period (``T,2,U``, 50 ms), polls
``T,2,N`` as fast as the link answers but never within a scan period of the last frame (so no
scan is recorded twice), and appends each frame, after a comment with its capture time, to
a temporary file beside the target, flushed at once, so that a crash keeps every frame read; the
temporary file replaces the target when recording ends, by count, by time, by Ctrl-C or by a
link failure that retries did not cure (then the error is raised after the frames are saved).

A frame has as many pixels as the link's camera
(:attr:`~linescan.platform.khepera.config.SensorRangeSpec.camera`), or, with a reduced read
(``T,2,S``, ``T,2,T``, ``T,2,M``: :data:`~linescan.platform.khepera.protocol.IMAGE_READS`), as
its reduced camera has (:func:`~linescan.platform.khepera.protocol.read_camera`: fewer pixels,
or 16 grey levels); a camera other than the K213 is recorded in the file
(:data:`~linescan.data.io.CSV_CAMERA_PREFIX`), as :func:`~linescan.data.io.save_csv` records
it, so that the file is read back with its camera (``linescan predict`` reads it right).
"""

from __future__ import annotations

import json
import os
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from linescan.cameras import K213, LineCameraSpec
from linescan.data.io import CSV_CAMERA_PREFIX
from linescan.errors import InputError, SerialLinkError
from linescan.files import temporary_file_beside
from linescan.platform.khepera.link import KheperaLink
from linescan.platform.khepera.protocol import IMAGE_READS, read_camera

__all__ = ["CAPTURE_PREFIX", "FrameFileWriter", "RecordSummary", "record_scanlines"]

#: The comment before each recorded frame: the seconds from the recording's start to the moment
#: the frame was asked for, the scan it is (a comment, so readers of the CSV skip it).
CAPTURE_PREFIX = "# capture s:"


class FrameFileWriter:
    """A CSV of scanlines written a frame at a time, that appears at ``path`` only when closed.

    Each :meth:`write` goes to a temporary file in the target's folder and is flushed to the
    operating system at once. :meth:`commit` renames it over ``path``; :meth:`discard` removes it.

    Parameters
    ----------
    path : str or pathlib.Path
        The CSV to write.
    header : str
        A comment written first (``# `` is prefixed to each line; readers skip such lines).
    camera : LineCameraSpec
        The camera of the frames; one other than the K213 is recorded after the header.
    """

    def __init__(self, path: str | Path, header: str = "", camera: LineCameraSpec = K213) -> None:
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        fd, self._tmp = temporary_file_beside(self.path)
        self._handle = os.fdopen(fd, "w")
        self.n_frames = 0
        self.camera = camera
        for line in header.splitlines():
            self._handle.write(f"# {line}\n")
        if camera != K213:
            # The K213's files keep the bytes they had before cameras were recorded.
            self._handle.write(f"{CSV_CAMERA_PREFIX} {json.dumps(camera.to_dict())}\n")

    def write(self, scanline: np.ndarray, capture_time: float | None = None) -> None:
        """Append one frame, shape (n_pixels,) of the camera's grey levels, and flush it.

        ``capture_time`` (seconds), if given, is written first as a comment line
        (:data:`CAPTURE_PREFIX`), which readers of the CSV skip.
        """
        if capture_time is not None:
            self._handle.write(f"{CAPTURE_PREFIX} {capture_time:.4f}\n")
        self._handle.write(",".join(map(str, np.asarray(scanline).tolist())) + "\n")
        self._handle.flush()
        self.n_frames += 1

    def commit(self) -> None:
        """Close the file and rename it over the target."""
        self._handle.close()
        os.replace(self._tmp, self.path)

    def discard(self) -> None:
        """Close the file and remove it; the target is left as it was."""
        self._handle.close()
        self._tmp.unlink(missing_ok=True)


@dataclass(frozen=True)
class RecordSummary:
    """How a recording ended.

    Attributes
    ----------
    n_frames : int
        Frames written.
    seconds : float
        Wall time from the first command to the last answer.
    interrupted : bool
        Whether Ctrl-C ended it.
    failures : int
        Failed attempts the link recovered from.
    """

    n_frames: int
    seconds: float
    interrupted: bool
    failures: int

    @property
    def frame_rate(self) -> float:
        """Frames per second achieved (0 for an empty recording)."""
        return self.n_frames / self.seconds if self.seconds > 0 else 0.0


def record_scanlines(
    link: KheperaLink,
    path: str | Path,
    *,
    n_frames: int | None = None,
    duration: float | None = None,
    on_frame: Callable[[np.ndarray, int], None] | None = None,
    robot: str = "khepera1",
    read: str = "full",
) -> RecordSummary:
    """Read frames from ``link`` into a CSV at ``path``, one frame a line.

    Parameters
    ----------
    link : KheperaLink
        The robot's link; its spec's camera is the frames' camera.
    path : str or pathlib.Path
        The CSV to write (replaced only when the recording ends with at least one frame).
    n_frames : int, optional
        Stop after this many frames.
    duration : float, optional
        Stop after this many seconds.
    on_frame : callable, optional
        ``on_frame(scanline, index)`` after each frame is written (a live view).
    robot : str
        The robot's preset (:data:`~linescan.platform.khepera.config.ROBOTS`), for the header.
    read : str
        The image read of :data:`~linescan.platform.khepera.protocol.IMAGE_READS`: ``full``
        (``T,2,N``), ``half`` (``T,2,S``), ``quarter`` (``T,2,T``) or ``nibble`` (``T,2,M``);
        the file records the reduced camera of the others.

    Returns
    -------
    RecordSummary

    Raises
    ------
    SerialLinkError
        When the link fails beyond its retries; the frames read until then are saved first and
        the message says where (or that nothing was written, when no frame was read).
    InputError
        When ``path`` is the port itself, or on an unknown read.
    """
    if Path(path).resolve() == Path(link.port_name).resolve():
        raise InputError(f"--out {path} is the port being read; choose another file")
    camera = read_camera(link.spec.sensors.camera, read)
    try:
        link.hello()
        version = ",".join(link.probe_camera())
        period = link.set_scan_period(0.0)
    except SerialLinkError as exc:
        raise _kept(exc, 0, path) from None
    header = (
        f"linescan record: {camera.name.upper()} frames ({IMAGE_READS[read]}) from "
        f"{link.port_name} ({robot}) at "
        f"{link.timing.baud_rate} baud, started {time.strftime('%Y-%m-%d %H:%M:%S')}\n"
        f"turret version {version}; scan period {period * 1000:.0f} ms (T,2,U), one new scan a "
        "frame; before each frame its capture time"
    )
    writer = FrameFileWriter(path, header, camera)
    started = time.monotonic()
    interrupted = False
    try:
        while n_frames is None or writer.n_frames < n_frames:
            if duration is not None and time.monotonic() - started >= duration:
                break
            scanline = link.scanline(wait_for_scan=True, read=read)
            writer.write(scanline, link.last_capture - started)
            if on_frame is not None:
                on_frame(scanline, writer.n_frames - 1)
    except KeyboardInterrupt:
        interrupted = True
    except SerialLinkError as exc:
        _finish(writer)
        raise _kept(exc, writer.n_frames, path) from None
    except BaseException:
        _finish(writer)
        raise
    _finish(writer)
    return RecordSummary(
        n_frames=writer.n_frames,
        seconds=time.monotonic() - started,
        interrupted=interrupted,
        failures=link.stats.n_failures,
    )


def _kept(error: SerialLinkError, n_frames: int, path: str | Path) -> SerialLinkError:
    """``error`` saying where the frames read before it are, or that none were (and ``path``
    was not written)."""
    message = str(error).split(": ", 1)[1]
    kept = (
        f"the {n_frames} frames read are in {path}"
        if n_frames
        else f"no frame was read, so {path} was not written"
    )
    return SerialLinkError(error.kind, f"{message}; {kept}")


def _finish(writer: FrameFileWriter) -> None:
    if writer.n_frames:
        writer.commit()
    else:
        writer.discard()
