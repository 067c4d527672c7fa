"""The drive log: every step of a robot driven by the behaviours, as ``.npz`` plus CSV.

:func:`linescan.control.drive.drive` fills a :class:`DriveLog`: each step's observation, the
recogniser's percept of its scanline, the behaviour that ran, the pose the robot believed and the
wheel speeds it asked for. The log is an ``.npz`` of the keys of :data:`LOG_ARRAYS` and a JSON
``meta``; its scanlines are also written as a CSV beside it, one frame a line, which
``linescan predict`` reads and ``linescan evaluate`` scores once labels are given (``--labels``).
Its pixel count is the camera's, whichever camera the robot has.
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from linescan.cameras import K213, MAX_PIXELS, LineCameraSpec
from linescan.data.frames import FrameSet
from linescan.data.io import save_csv
from linescan.errors import DataFileError, InputError
from linescan.files import atomic_write

__all__ = ["LOG_ARRAYS", "LOG_FORMAT", "DriveLog", "load_drive_log"]

#: The format tag in a drive log's ``meta``.
LOG_FORMAT = "linescan-drive-log/1"

#: Every array of a drive log: (dtype kind, trailing shape); N steps, one row each. ``"pixels"``
#: in a shape stands for the camera's pixel count, the same for every array of a log.
#: ``time`` s; ``scanlines`` grey levels; ``proximity`` 0..1023; ``encoders`` pulses;
#: ``placement`` (x, y, θ) or NaN; ``ball_seen``, ``ball_centre`` (pixel, NaN unseen),
#: ``labels`` (label codes; absent for a recogniser without) from the percept; ``behaviour``
#: the index into ``meta["behaviours"]``; ``pose`` the believed (x, y, θ); ``wheel_speeds`` the
#: request, m/s.
LOG_ARRAYS: dict[str, tuple[str, tuple[int, ...]]] = {
    "time": ("f", ()),
    "scanlines": ("u", ("pixels",)),
    "proximity": ("i", (8,)),
    "encoders": ("i", (2,)),
    "placement": ("f", (3,)),
    "ball_seen": ("b", ()),
    "ball_centre": ("f", ()),
    "labels": ("i", ("pixels",)),
    "behaviour": ("i", ()),
    "pose": ("f", (3,)),
    "wheel_speeds": ("f", (2,)),
}

#: Arrays a log may lack: a recogniser that labels no pixels leaves no labels.
_OPTIONAL = {"labels"}


@dataclass
class DriveLog:
    """The steps of one drive, gathered as they come, and saved as ``.npz`` plus CSV.

    Attributes
    ----------
    meta : dict
        Kept in the file's JSON ``meta``.
    rows : dict of str to list of numpy.ndarray
        Each array's rows so far.
    camera : LineCameraSpec
        The robot's camera; the CSV records it (as :func:`linescan.data.io.save_csv` does).
    """

    meta: dict = field(default_factory=dict)
    rows: dict[str, list[np.ndarray]] = field(default_factory=dict)
    camera: LineCameraSpec = K213

    @property
    def behaviours(self) -> list[str]:
        """The behaviour names the ``behaviour`` codes index (``meta["behaviours"]``)."""
        return list(self.meta.get("behaviours", []))

    def append(self, **arrays: np.ndarray) -> None:
        """Add one step's arrays (each of the robot's row)."""
        for name, value in arrays.items():
            self.rows.setdefault(name, []).append(np.asarray(value))

    def __len__(self) -> int:
        return len(self.rows.get("time", []))

    def summary(self) -> str:
        """Steps, the robot's clock, steps per second, link failures and behaviour shares."""
        if not len(self):
            return "drove 0 steps"
        arrays = self.arrays()
        wall = self.meta.get("wall_seconds", 0.0)
        rate = len(self) / wall if wall > 0 else 0.0
        failures = sum(self.meta.get("link_failures", {}).values())
        shares = ", ".join(
            f"{name} {100 * np.mean(arrays['behaviour'] == code):.0f} %"
            for code, name in enumerate(self.behaviours)
        )
        stopped = " (stopped by Ctrl-C)" if self.meta.get("interrupted") else ""
        if "link_error" in self.meta:
            stopped = f" (ended by the link: {self.meta['link_error']})"
        allowed = self.meta.get("link_step_rate")
        limit = "" if allowed is None else f" (the link allows {allowed:.1f})"
        return (
            f"drove {len(self)} steps ({arrays['time'][-1]:.1f} s on the robot's clock) at "
            f"{rate:.1f} steps/s{limit}; link failures recovered {failures}{stopped}\n"
            f"behaviours: {shares}"
        )

    def arrays(self) -> dict[str, np.ndarray]:
        """The log as arrays of N rows."""
        return {name: np.stack(values) for name, values in self.rows.items()}

    def save(self, path: str | Path) -> Path:
        """Write ``path`` (``.npz``) and the scanlines as ``path`` with suffix ``.csv``.

        Returns
        -------
        pathlib.Path
            The CSV written.
        """
        path = Path(path)
        if path.suffix.lower() != ".npz":
            raise InputError(f"a drive log is an .npz file; got {path}")
        if not len(self):
            raise InputError("the drive logged no step; nothing to write")
        arrays = self.arrays()
        csv_path = path.with_suffix(".csv")
        save_csv(FrameSet(arrays["scanlines"], camera=self.camera), csv_path)
        meta = {**self.meta, "format": LOG_FORMAT}
        with atomic_write(path) as handle:
            np.savez_compressed(handle, meta=np.asarray(json.dumps(meta, sort_keys=True)), **arrays)
        return csv_path


def load_drive_log(path: str | Path) -> tuple[dict[str, np.ndarray], dict]:
    """Read and check a drive log.

    Returns
    -------
    arrays : dict of str to numpy.ndarray
        The arrays of :data:`LOG_ARRAYS`, N rows each.
    meta : dict

    Raises
    ------
    DataFileError
        On an unreadable file, a missing or unknown array, a wrong dtype or shape, counts that
        disagree, a pixel count no camera has, or a ``meta`` without the drive-log format tag.
    """
    try:
        with np.load(path, allow_pickle=False) as archive:
            raw = {name: archive[name] for name in archive.files}
    except FileNotFoundError:
        raise DataFileError(path, "does not exist") from None
    except (OSError, ValueError, EOFError) as exc:
        raise DataFileError(path, f"is not a readable .npz drive log ({exc})") from None
    try:
        meta = json.loads(str(raw.pop("meta")))
    except (KeyError, json.JSONDecodeError):
        raise DataFileError(path, "has no JSON meta") from None
    if not isinstance(meta, dict) or meta.get("format") != LOG_FORMAT:
        raise DataFileError(path, f"is not a drive log (meta format is not {LOG_FORMAT!r})")
    unknown = sorted(set(raw) - set(LOG_ARRAYS))
    missing = sorted(set(LOG_ARRAYS) - set(raw) - _OPTIONAL)
    if unknown or missing:
        raise DataFileError(path, f"unknown arrays {unknown}, missing arrays {missing}")
    n_steps = raw["time"].shape[0]
    n_pixels = _pixel_count(path, raw["scanlines"])
    for name, array in raw.items():
        kind, shape = LOG_ARRAYS[name]
        trailing = tuple(n_pixels if size == "pixels" else size for size in shape)
        if array.dtype.kind != kind and not (kind == "i" and array.dtype.kind == "u"):
            raise DataFileError(path, f"{name} has dtype {array.dtype}")
        if array.shape != (n_steps, *trailing):
            raise DataFileError(
                path, f"{name} has shape {array.shape}, expected {(n_steps, *trailing)}"
            )
    return raw, meta


def _pixel_count(path: str | Path, scanlines: np.ndarray) -> int:
    """The camera's pixel count in a log: the scanlines' row length, within the cameras' bound."""
    if scanlines.ndim != 2 or not 1 <= scanlines.shape[1] <= MAX_PIXELS:
        raise DataFileError(
            path, f"scanlines has shape {scanlines.shape}, expected (N, 1..{MAX_PIXELS} pixels)"
        )
    return int(scanlines.shape[1])
