"""Writing frame sets: ``.npz`` archives and CSV files, whole or a block of frames at a time.

:class:`FrameSetWriter` takes a set's frames a block at a time and writes what
:func:`save_npz` or :func:`save_csv` writes for the whole set, byte for byte, holding one block
in memory (:class:`~linescan.data.npz_stream.NpzWriter` for an archive; a CSV file is written
row by row). Every file goes to a temporary file that replaces its target only when all of
them are complete (:func:`linescan.files.atomic_write`).
"""

from __future__ import annotations

import json
from contextlib import ExitStack
from pathlib import Path
from types import TracebackType
from typing import IO, Self

import numpy as np

from linescan.cameras import K213, LineCameraSpec
from linescan.data import categories
from linescan.data.frames import FrameSet
from linescan.data.npz_stream import NpzWriter
from linescan.errors import DataFileError
from linescan.files import atomic_write

__all__ = [
    "CSV_CAMERA_PREFIX",
    "ODOMETRY_COLUMNS",
    "FrameSetWriter",
    "npz_others",
    "save_csv",
    "save_npz",
]

#: The comment line that records a CSV file's camera, followed by the camera as JSON
#: (:meth:`~linescan.cameras.LineCameraSpec.to_dict`); a file without one is of the K213.
CSV_CAMERA_PREFIX = "# linescan camera:"

#: The columns of an odometry CSV, one frame a line, beside a CSV of scanlines.
ODOMETRY_COLUMNS = ("episode", "time", "encoder_left", "encoder_right")

# One structured row a frame of an odometry CSV: the integer columns stay integers.
_ODOMETRY_ROW = np.dtype([("e", "i8"), ("t", "f8"), ("l", "i8"), ("r", "i8")])
_ODOMETRY_FORMAT = "%d,%.17g,%d,%d"


def npz_others(meta: dict, camera: LineCameraSpec) -> dict[str, str]:
    """The members of a frame set's archive beside its arrays: ``meta`` and ``camera`` as JSON
    strings (written as 0-d unicode arrays), as :func:`save_npz` writes them."""
    return {"meta": json.dumps(meta, sort_keys=True), "camera": json.dumps(camera.to_dict())}


def _camera_comment(camera: LineCameraSpec) -> str:
    """The :data:`CSV_CAMERA_PREFIX` line, less the ``# `` that ``numpy.savetxt`` writes."""
    return f"{CSV_CAMERA_PREFIX[2:]} {json.dumps(camera.to_dict())}"


class FrameSetWriter:
    """Write a frame set a block of frames at a time, as ``.npz`` or as CSV.

    Used as a context manager: :meth:`append` each block (every block of one camera, carrying
    the same arrays), then :meth:`finish` with the set's ``meta``. The files replace their
    targets only when the block ends without an error, all of them together.

    Parameters
    ----------
    path : str or pathlib.Path
        ``*.npz`` (the archive of ``docs/data.md``) or ``*.csv`` (the scanlines).
    labels_path, odometry_path : str or pathlib.Path, optional
        For CSV: where to write the labels and the sequence columns (:data:`ODOMETRY_COLUMNS`);
        the frames must carry them.
    """

    def __init__(
        self,
        path: str | Path,
        labels_path: str | Path | None = None,
        odometry_path: str | Path | None = None,
    ) -> None:
        self.path = Path(path)
        self.npz = self.path.suffix.lower() == ".npz"
        self._csv = {"scanlines": self.path, "labels": labels_path, "odometry": odometry_path}
        self._stack = ExitStack()
        self._archive: NpzWriter | None = None
        self._handles: dict[str, IO[str]] = {}
        self.camera: LineCameraSpec | None = None
        self.frames = 0

    def __enter__(self) -> Self:
        if self.npz:
            self._archive = self._stack.enter_context(NpzWriter(self.path))
        else:
            for kind, target in self._csv.items():
                if target is not None:
                    self._handles[kind] = self._stack.enter_context(atomic_write(target, "w"))
        return self

    def __exit__(
        self,
        kind: type[BaseException] | None,
        error: BaseException | None,
        trace: TracebackType | None,
    ) -> bool:
        return bool(self._stack.__exit__(kind, error, trace))

    def append(self, frames: FrameSet) -> None:
        """Write one block of frames.

        Raises
        ------
        DataFileError
            For a block of another camera than the first, or without the labels or sequence
            columns a CSV file asked for.
        """
        if self.camera is not None and frames.camera != self.camera:
            raise DataFileError(
                self.path,
                f"cannot take frames of camera {frames.camera.describe()} after"
                f" {self.camera.describe()}",
            )
        first = self.camera is None
        self.camera = frames.camera
        self.frames += len(frames)
        if self._archive is not None:
            self._archive.append(frames.arrays())
            return
        # The K213's files keep the bytes they had before cameras were recorded.
        header = "" if frames.camera == K213 or not first else _camera_comment(frames.camera)
        for kind, handle in self._handles.items():
            array, fmt, head = self._csv_rows(kind, frames, header)
            np.savetxt(handle, array, fmt=fmt, delimiter=",", header=head if first else "")

    def _csv_rows(self, kind: str, frames: FrameSet, header: str) -> tuple[np.ndarray, str, str]:
        """The rows, format and header of one of the CSV files for a block of frames."""
        if kind == "scanlines":
            return frames.scanlines, "%d", header
        if kind == "labels":
            if frames.labels is None:
                raise DataFileError(
                    self._csv[kind], "cannot be written: the frames carry no labels"
                )
            return frames.labels, "%d", header
        if frames.episode is None or frames.time is None or frames.encoders is None:
            raise DataFileError(
                self._csv[kind], "cannot be written: the frames carry no episode, time and encoders"
            )
        table = np.empty(len(frames), dtype=_ODOMETRY_ROW)
        table["e"], table["t"] = frames.episode, frames.time
        table["l"], table["r"] = frames.encoders[:, 0], frames.encoders[:, 1]
        return table, _ODOMETRY_FORMAT, ",".join(ODOMETRY_COLUMNS)

    def finish(self, meta: dict) -> None:
        """Complete the files (an archive's ``meta`` and ``camera`` members are written last;
        a long ``categories`` coded, :func:`linescan.data.categories.compact`).

        Raises
        ------
        DataFileError
            When no frame was written (no loader would read the files back).
        """
        if self.camera is None or self.frames == 0:
            raise DataFileError(self.path, "cannot be written: the frame set holds no frames")
        if self._archive is not None:
            self._archive.finish(npz_others(categories.compact(meta), self.camera))
        for handle in self._handles.values():
            handle.flush()


def save_npz(frames: FrameSet, path: str | Path) -> None:
    """Write a frame set to a compressed ``.npz`` archive (the format of ``docs/data.md``).

    The archive is :func:`numpy.savez_compressed`'s, its members dated 1980-01-01 so that the
    same frames give the same bytes.

    Parameters
    ----------
    frames : FrameSet
        What to write; absent optional arrays are left out of the file.
    path : str or pathlib.Path
        The target file; written whole or not at all.

    Raises
    ------
    DataFileError
        For a frame set of no frames (which no loader would read back).
    """
    if len(frames) == 0:
        raise DataFileError(path, "cannot be written: the frame set holds no frames")
    with FrameSetWriter(path) as out:
        out.append(frames)
        out.finish(frames.meta)


def save_csv(
    frames: FrameSet,
    path: str | Path,
    labels_path: str | Path | None = None,
    odometry_path: str | Path | None = None,
) -> None:
    """Write scanlines (and optionally labels) as CSV, one frame a line.

    Parameters
    ----------
    frames : FrameSet
        The frames to write.
    path : str or pathlib.Path
        The scanlines file.
    labels_path : str or pathlib.Path, optional
        Where to write the labels; the frame set must have them.
    odometry_path : str or pathlib.Path, optional
        Where to write the sequence columns (:data:`ODOMETRY_COLUMNS`); the frames must carry
        ``episode``, ``time`` and ``encoders``.

    All files are written in full to temporary files before either replaces its target, so a
    failure while writing (a full disk, an interrupt) leaves the old pair as it was; only a
    failure of the final renames themselves could leave one file new and the other old.

    Raises
    ------
    DataFileError
        For a frame set of no frames, or labels asked for that the frames do not carry.
    """
    if len(frames) == 0:
        raise DataFileError(path, "cannot be written: the frame set holds no frames")
    if labels_path is not None and frames.labels is None:
        raise DataFileError(labels_path, "cannot be written: the frames carry no labels")
    with FrameSetWriter(path, labels_path, odometry_path) as out:
        out.append(frames)
        out.finish(frames.meta)
