"""Driving one robot with the behaviours on any platform, and the log of every step.

:func:`drive` runs the control loop of :class:`~linescan.behaviour.player.Player` on a
:class:`~linescan.representations.robot.Platform` of one robot (a real Khepera through
:class:`~linescan.platform.khepera.KheperaPlatform`, or the virtual one) and keeps a
:class:`DriveLog`: each step's observation, the recogniser's percept of its scanline, the
behaviour that ran, the pose the robot believed and the wheel speeds it asked for.

The log is an ``.npz`` of the keys of :data:`LOG_ARRAYS` and a JSON ``meta``; its scanlines are
also written as a CSV beside it, one frame a line, which ``linescan predict`` reads and
``linescan evaluate`` scores once labels are given (``--labels``).
"""

from __future__ import annotations

import json
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from linescan.behaviour.player import BEHAVIOURS, Player
from linescan.errors import DataFileError, InputError, SerialLinkError
from linescan.files import atomic_write
from linescan.perception.base import Recogniser
from linescan.perception.perceiver import Perceiver
from linescan.representations.robot import Platform

__all__ = ["LOG_ARRAYS", "LOG_FORMAT", "DriveLog", "drive", "load_drive_log"]

#: The format tag in a drive log's ``meta``.
LOG_FORMAT = "linescan-drive-log/1"

#: Every array of a drive log: (dtype kind, trailing shape); N steps, one row each.
#: ``time`` s; ``scanlines`` grey levels; ``proximity`` 0..1023; ``encoders`` pulses;
#: ``placement`` (x, y, θ) or NaN; ``ball_seen``, ``ball_centre`` (pixel, NaN unseen),
#: ``labels`` (label codes; absent for a recogniser without) from the percept; ``behaviour``
#: the index into ``meta["behaviours"]``; ``pose`` the believed (x, y, θ); ``wheel_speeds`` the
#: request, m/s.
LOG_ARRAYS: dict[str, tuple[str, tuple[int, ...]]] = {
    "time": ("f", ()),
    "scanlines": ("u", (64,)),
    "proximity": ("i", (8,)),
    "encoders": ("i", (2,)),
    "placement": ("f", (3,)),
    "ball_seen": ("b", ()),
    "ball_centre": ("f", ()),
    "labels": ("i", (64,)),
    "behaviour": ("i", ()),
    "pose": ("f", (3,)),
    "wheel_speeds": ("f", (2,)),
}

#: Arrays a log may lack: a recogniser that labels no pixels leaves no labels.
_OPTIONAL = {"labels"}


@dataclass
class DriveLog:
    """The steps of one drive, gathered as they come, and saved as ``.npz`` plus CSV."""

    meta: dict = field(default_factory=dict)
    rows: dict[str, list[np.ndarray]] = field(default_factory=dict)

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
            for code, name in enumerate(BEHAVIOURS)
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
        with atomic_write(csv_path, "w") as handle:
            np.savetxt(handle, arrays["scanlines"], fmt="%d", delimiter=",")
        meta = {**self.meta, "format": LOG_FORMAT, "behaviours": list(BEHAVIOURS)}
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
        disagree, or a ``meta`` without the drive-log format tag.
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
    for name, array in raw.items():
        kind, trailing = LOG_ARRAYS[name]
        if array.dtype.kind != kind and not (kind == "i" and array.dtype.kind == "u"):
            raise DataFileError(path, f"{name} has dtype {array.dtype}")
        if array.shape != (n_steps, *trailing):
            raise DataFileError(
                path, f"{name} has shape {array.shape}, expected {(n_steps, *trailing)}"
            )
    return raw, meta


def drive(
    platform: Platform,
    player: Player,
    recogniser: Recogniser,
    *,
    steps: int | None = None,
    duration: float | None = None,
    on_step: Callable[[int, DriveLog], None] | None = None,
    meta: dict | None = None,
) -> DriveLog:
    """Run the behaviours on ``platform`` (one robot) and log every step.

    Parameters
    ----------
    platform : Platform
        One robot (``n_robots == 1``).
    player : Player
        The behaviours (for the platform's description and pitch).
    recogniser : Recogniser
        Fitted; labels each step's scanline.
    steps : int, optional
        Stop after this many control steps.
    duration : float, optional
        Stop when the platform's clock (``Observation.time``) reaches this many seconds.
    on_step : callable, optional
        ``on_step(step, log)`` after each step (a progress line).
    meta : dict, optional
        Kept in the log's ``meta``.

    Returns
    -------
    DriveLog
        Every step run, also when Ctrl-C ended the drive (``meta["interrupted"]``) or the link
        failed beyond its retries (``meta["link_error"]``). Closing the platform stops the
        wheels.
    """
    if platform.n_robots != 1:
        raise InputError(f"drive runs one robot; the platform has {platform.n_robots}")
    if steps is None and duration is None:
        raise InputError("give steps or duration, or the drive never ends")
    log = DriveLog(meta={**(meta or {}), "interrupted": False})
    observation = platform.observe()
    perceive = Perceiver(recogniser, platform.description)
    started = time.monotonic()
    try:
        step = 0
        while (steps is None or step < steps) and (duration is None or observation.time < duration):
            percept = perceive(observation)
            request = player.step(observation, percept)
            speeds = request.checked(1, platform.description.max_wheel_speed)
            row = {
                "time": observation.time,
                "scanlines": observation.scanline[0],
                "proximity": observation.proximity[0],
                "encoders": observation.encoders[0],
                "placement": observation.placement[0],
                "ball_seen": percept.ball_seen[0],
                "ball_centre": percept.ball_centre[0],
                "behaviour": player.active[0],
                "pose": player.pose.pose[0],
                "wheel_speeds": speeds[0],
            }
            if percept.labels is not None:
                row["labels"] = percept.labels[0]
            log.append(**row)
            observation = platform.step(request)
            step += 1
            if on_step is not None:
                on_step(step, log)
    except KeyboardInterrupt:
        log.meta["interrupted"] = True
    except SerialLinkError as exc:
        # The link gave up (the robot went silent, the match ended): keep the steps so far.
        log.meta["link_error"] = str(exc)
    log.meta["wall_seconds"] = time.monotonic() - started
    return log
