"""A labelled set of frames, as the data sets and files hold them (``docs/data.md``, "Files")."""

from __future__ import annotations

import json
from dataclasses import dataclass, field, fields, replace
from typing import Any

import numpy as np

from linescan.cameras import K213, LineCameraSpec, as_camera
from linescan.errors import InputError
from linescan.validation import as_array, first_unknown_label

__all__ = ["OPTIONAL_ARRAYS", "SEQUENCE_ARRAYS", "FrameSet", "FrameSetProblem"]

#: The trailing shape that stands for the camera's pixel count (``labels``: (n_pixels,)).
PIXELS = "n_pixels"

#: Per-frame arrays a frame set may carry beside ``scanlines``, with their trailing shape
#: (:data:`PIXELS` is the camera's ``n_pixels``).
OPTIONAL_ARRAYS: dict[str, tuple[int | str, ...]] = {
    "labels": (PIXELS,),
    "ball_distance": (),
    "ball_extent": (2,),
    "goal_extent": (2,),
    "robot_pose": (3,),
    "ball_xy": (2,),
    "turn_rate": (),
    "opponent_pose": (3,),
    "time": (),
    "episode": (),
    "encoders": (2,),
}

#: The per-frame arrays of a sequence (the ``episodes`` protocol): clock, episode, odometry.
SEQUENCE_ARRAYS = ("time", "episode", "encoders")

_INT_ARRAYS = {"labels", "ball_extent", "goal_extent", "episode", "encoders"}
_NAN_ALLOWED = {"ball_distance", "ball_xy", "opponent_pose"}


class FrameSetProblem(Exception):
    """Internal: what is wrong with one array, and at which frame (converted by the callers)."""

    def __init__(self, problem: str, row: int | None = None) -> None:
        super().__init__(problem)
        self.problem = problem
        self.row = row


def _rectangular(value: object, name: str) -> np.ndarray:
    try:
        return as_array(value, name)
    except InputError as exc:
        raise FrameSetProblem(str(exc)) from None


def _first_row(bad: np.ndarray) -> int:
    return int(np.argwhere(bad.reshape(bad.shape[0], -1).any(axis=1))[0, 0])


def _check_scanlines(arr: np.ndarray, camera: LineCameraSpec) -> np.ndarray:
    n = camera.n_pixels
    if arr.ndim != 2 or arr.shape[1] != n:
        raise FrameSetProblem(
            f"scanlines must have shape (N, {n}) for camera {camera.describe()}; got {arr.shape}"
        )
    if arr.dtype == bool or not np.issubdtype(arr.dtype, np.integer):
        raise FrameSetProblem(f"scanlines must be uint8 grey levels; got dtype {arr.dtype}")
    top = camera.max_level
    bad = (arr < 0) | (arr > top)
    if bad.any():
        row = _first_row(bad)
        raise FrameSetProblem(
            f"scanlines hold values outside 0..{top} ({arr[row][bad[row]][0]})", row
        )
    return arr.astype(np.uint8, copy=False)


def _check_optional(
    name: str, arr: np.ndarray, n_frames: int, camera: LineCameraSpec
) -> np.ndarray:
    trailing = tuple(camera.n_pixels if d == PIXELS else d for d in OPTIONAL_ARRAYS[name])
    expected = (n_frames, *trailing)
    if arr.shape != expected:
        if arr.ndim >= 1 and arr.shape[0] != n_frames and arr.shape[1:] == trailing:
            raise FrameSetProblem(f"{name} has {arr.shape[0]} frames but scanlines have {n_frames}")
        raise FrameSetProblem(f"{name} must have shape {expected}; got {arr.shape}")
    if name in _INT_ARRAYS:
        if arr.dtype == bool or not np.issubdtype(arr.dtype, np.integer):
            raise FrameSetProblem(f"{name} must be integers; got dtype {arr.dtype}")
    elif arr.dtype == bool or not (
        np.issubdtype(arr.dtype, np.floating) or np.issubdtype(arr.dtype, np.integer)
    ):
        raise FrameSetProblem(f"{name} must be numbers; got dtype {arr.dtype}")
    if name == "labels":
        unknown = first_unknown_label(arr)
        if unknown is not None:
            row, col = unknown
            raise FrameSetProblem(
                f"labels hold unknown label code {arr[row, col]}"
                " (codes: WALL 0, BALL 1, GOAL 2, ROBOT 3)",
                row,
            )
        return arr.astype(np.int8)
    if name in ("ball_extent", "goal_extent"):
        unseen = (arr[:, 0] == -1) & (arr[:, 1] == -1)
        last_pixel = camera.n_pixels - 1
        valid = (arr[:, 0] >= 0) & (arr[:, 0] <= arr[:, 1]) & (arr[:, 1] <= last_pixel)
        bad = ~(unseen | valid)
        if bad.any():
            row = int(np.argmax(bad))
            raise FrameSetProblem(
                f"{name} {arr[row].tolist()} is neither (-1, -1) nor"
                f" 0 <= first <= last <= {last_pixel}",
                row,
            )
        return arr.astype(np.int16)
    if name == "episode":
        bad = arr < 0
        if bad.any():
            raise FrameSetProblem("episode holds a negative episode id", _first_row(bad))
        return arr.astype(np.int64)
    if name == "encoders":
        return arr.astype(np.int64)
    arr = arr.astype(np.float64)
    bad = np.isinf(arr) if name in _NAN_ALLOWED else ~np.isfinite(arr)
    if bad.any():
        what = "infinity" if name in _NAN_ALLOWED else "NaN or infinity"
        raise FrameSetProblem(f"{name} holds {what}", _first_row(bad))
    if name == "ball_distance":
        bad = arr < 0
        if bad.any():
            raise FrameSetProblem("ball_distance holds a negative distance", _first_row(bad))
    if name in ("ball_xy", "opponent_pose"):
        nan = np.isnan(arr)
        bad = nan.any(axis=1) & ~nan.all(axis=1)
        if bad.any():
            raise FrameSetProblem(
                f"{name} mixes a number and NaN in a row (all NaN for none, or all numbers)",
                _first_row(bad),
            )
    return arr


def _check_together(out: dict[str, np.ndarray]) -> None:
    """Checks across arrays: a ball distance only where the ball is seen."""
    if "ball_distance" in out and "ball_extent" in out:
        bad = np.isfinite(out["ball_distance"]) & (out["ball_extent"][:, 0] < 0)
        if bad.any():
            raise FrameSetProblem(
                "ball_distance is a number where ball_extent says the ball is not seen (-1, -1)",
                _first_row(bad),
            )


@dataclass(frozen=True, eq=False)
class FrameSet:
    """A set of N frames: scanlines and whatever truth is known about them.

    Attributes
    ----------
    scanlines : numpy.ndarray of uint8, shape (N, n_pixels)
        Grey levels 0..camera.max_level; pixel 0 is the left end of the image.
    labels : numpy.ndarray of int8, shape (N, n_pixels), optional
        Per-pixel classes (:class:`~linescan.labels.Label`).
    ball_distance : numpy.ndarray of float, shape (N,), optional
        Camera to ball centre in metres; NaN when the ball is not seen.
    ball_extent, goal_extent : numpy.ndarray of int16, shape (N, 2), optional
        First and last pixel of the ball / goal; ``(-1, -1)`` when not seen.
    robot_pose : numpy.ndarray of float, shape (N, 3), optional
        Observer pose ``(x, y, theta)`` in the field frame.
    ball_xy : numpy.ndarray of float, shape (N, 2), optional
        Ball position; NaN when there is no ball on the field.
    turn_rate : numpy.ndarray of float, shape (N,), optional
        The robot's rate of turn ω (rad/s) during the exposure.
    opponent_pose : numpy.ndarray of float, shape (N, 3), optional
        The opponent robot's pose ``(x, y, theta)``; NaN rows where a frame has no opponent.
    time : numpy.ndarray of float, shape (N,), optional
        Seconds on the robot's clock, for frames of a sequence.
    episode : numpy.ndarray of int64, shape (N,), optional
        Which sequence (episode) each frame belongs to, ≥ 0.
    encoders : numpy.ndarray of int64, shape (N, 2), optional
        The odometry as the robot reads it: left and right wheel counters, pulses.
    meta : dict
        Provenance (camera, generator, seed, version); stored as a JSON string in files.
    camera : LineCameraSpec
        The camera that took the scanlines (default the K213); shapes and pixel extents are
        checked against it, and files record it.

    Raises
    ------
    InputError
        When an array has the wrong shape, dtype or values, naming the array and the frame.
    """

    scanlines: np.ndarray
    labels: np.ndarray | None = None
    ball_distance: np.ndarray | None = None
    ball_extent: np.ndarray | None = None
    goal_extent: np.ndarray | None = None
    robot_pose: np.ndarray | None = None
    ball_xy: np.ndarray | None = None
    turn_rate: np.ndarray | None = None
    opponent_pose: np.ndarray | None = None
    time: np.ndarray | None = None
    episode: np.ndarray | None = None
    encoders: np.ndarray | None = None
    meta: dict[str, Any] = field(default_factory=dict)
    camera: LineCameraSpec = K213

    def __post_init__(self) -> None:
        object.__setattr__(self, "camera", as_camera(self.camera))
        try:
            checked = self.checked_arrays(self.arrays(), self.camera)
        except FrameSetProblem as exc:
            where = "" if exc.row is None else f" (frame {exc.row})"
            raise InputError(f"{exc.problem}{where}") from None
        for name, value in checked.items():
            object.__setattr__(self, name, value)
        if not isinstance(self.meta, dict):
            raise InputError(f"meta must be a dict; got {type(self.meta).__name__}")
        try:
            json.dumps(self.meta)
        except TypeError as exc:
            raise InputError(f"meta must be JSON-serialisable: {exc}") from None

    @staticmethod
    def checked_arrays(
        arrays: dict[str, Any], camera: LineCameraSpec = K213
    ) -> dict[str, np.ndarray]:
        """Validate raw arrays by name against the camera; raises :class:`FrameSetProblem`
        naming the frame."""
        if "scanlines" not in arrays or arrays["scanlines"] is None:
            raise FrameSetProblem("has no 'scanlines' array")
        scanlines = _check_scanlines(_rectangular(arrays["scanlines"], "scanlines"), camera)
        out = {"scanlines": scanlines}
        for name in OPTIONAL_ARRAYS:
            if arrays.get(name) is not None:
                value = _rectangular(arrays[name], name)
                out[name] = _check_optional(name, value, scanlines.shape[0], camera)
        _check_together(out)
        return out

    def arrays(self) -> dict[str, np.ndarray]:
        """The arrays that are present, by name (``scanlines`` first)."""
        names = ["scanlines", *OPTIONAL_ARRAYS]
        return {n: getattr(self, n) for n in names if getattr(self, n) is not None}

    def __len__(self) -> int:
        return int(self.scanlines.shape[0])

    def subset(self, index: np.ndarray | slice | int) -> FrameSet:
        """The frames selected by ``index``: a slice, an integer or boolean array, or one integer.

        One integer gives a set of one frame (not a frame's bare arrays).
        """
        if isinstance(index, int | np.integer) and not isinstance(index, bool):
            index = [index]
        try:
            picked = {n: a[index] for n, a in self.arrays().items()}
        except IndexError as exc:
            raise InputError(f"cannot select frames {index!r} of {len(self)}: {exc}") from None
        return replace(self, **picked)

    @classmethod
    def concat(cls, parts: list[FrameSet], meta: dict[str, Any] | None = None) -> FrameSet:
        """Frames of several sets one after another; arrays missing from any part are dropped.

        Raises
        ------
        InputError
            On no parts, or parts taken with different cameras.
        """
        if not parts:
            raise InputError("concat needs at least one frame set")
        cameras = {p.camera for p in parts}
        if len(cameras) > 1:
            shown = ", ".join(sorted(c.describe() for c in cameras))
            raise InputError(f"concat needs frame sets of one camera; got {shown}")
        names = [f.name for f in fields(cls) if f.name not in ("meta", "camera")]
        common = [n for n in names if all(getattr(p, n) is not None for p in parts)]
        return cls(
            **{n: np.concatenate([getattr(p, n) for p in parts]) for n in common},
            meta=dict(parts[0].meta if meta is None else meta),
            camera=parts[0].camera,
        )
