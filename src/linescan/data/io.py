"""Reading and writing frame sets: ``.npz`` archives and CSV files of raw scanlines.

Loading validates everything and answers bad input with one
:class:`~linescan.errors.DataFileError` naming the file, the row and the problem; nothing is
half-loaded. Writing goes to a temporary file that replaces the target only when complete.
No pickle: ``numpy.load`` is called with ``allow_pickle=False``.
"""

from __future__ import annotations

import json
import math
import re
import zipfile
from contextlib import ExitStack
from pathlib import Path

import numpy as np

from linescan.cameras import K213, LineCameraSpec, as_camera, camera_from_dict
from linescan.data.frames import OPTIONAL_ARRAYS, FrameSet, FrameSetProblem
from linescan.errors import DataFileError, InputError
from linescan.files import atomic_write, parse_json, read_text
from linescan.limits import LIMITS

__all__ = [
    "CSV_CAMERA_PREFIX",
    "load_frames",
    "load_labels_csv",
    "load_npz",
    "load_odometry_csv",
    "load_scanlines_csv",
    "save_csv",
    "save_npz",
]

_KNOWN = {"scanlines", "meta", "camera", *OPTIONAL_ARRAYS}

#: The comment line that records a CSV file's camera, followed by the camera as JSON
#: (:meth:`~linescan.cameras.LineCameraSpec.to_dict`); a file without one is of the K213.
CSV_CAMERA_PREFIX = "# linescan camera:"

# The first bytes of a .npy file (numpy's format) and of a zip member (an .npz is a zip of them).
_NPY_MAGIC = b"\x93NUMPY"
_ZIP_MAGIC = b"PK\x03\x04"

# One CSV field: an optional sign and ASCII digits, nothing else (no "1_0", "²", "٣").
_INTEGER_FIELD = re.compile(r"[+-]?[0-9]+")

# The K213's answer to its read command ``T,2,N`` starts with these fields (any case).
_K213_PREFIX = ("t", "2", "n")


def _refuse_empty(frames: FrameSet, path: str | Path) -> None:
    if len(frames) == 0:
        raise DataFileError(path, "cannot be written: the frame set holds no frames")


def save_npz(frames: FrameSet, path: str | Path) -> None:
    """Write a frame set to a compressed ``.npz`` archive (the format of ``docs/data.md``).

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
    _refuse_empty(frames, path)
    arrays = dict(frames.arrays())
    arrays["meta"] = np.asarray(json.dumps(frames.meta, sort_keys=True))
    arrays["camera"] = np.asarray(json.dumps(frames.camera.to_dict()))
    with atomic_write(path) as handle:
        np.savez_compressed(handle, **arrays)


def load_npz(path: str | Path) -> FrameSet:
    """Read and validate a frame set from a ``.npz`` archive.

    Parameters
    ----------
    path : str or pathlib.Path
        An archive with ``scanlines`` (N × n_pixels, uint8) and optionally ``labels``,
        ``ball_distance``, ``ball_extent``, ``goal_extent``, ``robot_pose``, ``ball_xy``,
        ``turn_rate``, ``opponent_pose``, ``meta`` (a JSON string) and ``camera`` (a JSON
        string: the camera's name, ``n_pixels``, ``fov`` in radians and ``grey_levels``).
        Shapes and values are checked against the recorded camera; an archive without one is
        of the K213 (64 pixels), as every file written before cameras were recorded.

    Returns
    -------
    FrameSet

    Raises
    ------
    DataFileError
        When the file cannot be read, is not an ``.npz`` archive (a zip file), holds an unknown
        or object array, no frames, or any array has a wrong shape, dtype or value.
    """
    _check_zip(path)
    _check_member_sizes(path)
    raw: dict[str, np.ndarray] = {}
    try:
        loaded = np.load(path, allow_pickle=False)
        if not isinstance(loaded, np.lib.npyio.NpzFile):
            raise DataFileError(path, "is a single .npy array, not an .npz archive")
        with loaded as archive:
            unknown = sorted(set(archive.files) - _KNOWN)
            if unknown:
                raise DataFileError(
                    path, f"holds unknown arrays {unknown}; known: {sorted(_KNOWN)}"
                )
            for name in archive.files:
                raw[name] = archive[name]
    except DataFileError:
        raise
    except FileNotFoundError:
        raise DataFileError(path, "does not exist") from None
    except OSError as exc:
        raise DataFileError(path, f"cannot be read ({exc.strerror or exc})") from None
    except ValueError as exc:
        if "pickle" in str(exc):
            raise DataFileError(path, "holds object arrays (pickles), which are refused") from None
        raise DataFileError(path, f"is not a valid .npz archive ({exc})") from None
    except (zipfile.BadZipFile, EOFError, KeyError) as exc:
        raise DataFileError(path, f"is truncated or not an .npz archive ({exc})") from None
    meta: dict[str, object] = {}
    if "meta" in raw:
        meta = _json_member(raw, "meta", path)
        if not isinstance(meta, dict):
            raise DataFileError(path, "meta must be a JSON object")
    camera = K213
    if "camera" in raw:
        camera = camera_from_dict(_json_member(raw, "camera", path), str(path))
    try:
        arrays = FrameSet.checked_arrays(raw, camera)
    except FrameSetProblem as exc:
        raise DataFileError(path, exc.problem, exc.row) from None
    if arrays["scanlines"].shape[0] == 0:
        raise DataFileError(path, "holds no frames (scanlines has 0 rows)")
    return FrameSet(**arrays, meta=meta, camera=camera)


def _json_member(raw: dict[str, np.ndarray], name: str, path: str | Path) -> object:
    """Take the JSON string member ``name`` (``meta``, ``camera``) out of ``raw``, parsed."""
    try:
        return parse_json(str(raw.pop(name)), path)
    except DataFileError as exc:
        raise DataFileError(path, f"{name} {exc.problem}") from None


def _check_zip(path: str | Path) -> None:
    """Refuse, by its first bytes and its zip directory, a file that is not an .npz archive."""
    try:
        with open(path, "rb") as handle:
            head = handle.read(len(_NPY_MAGIC))
            is_zip = zipfile.is_zipfile(handle)
    except FileNotFoundError:
        raise DataFileError(path, "does not exist") from None
    except OSError as exc:
        raise DataFileError(path, f"cannot be read ({exc.strerror or exc})") from None
    if is_zip:
        return
    if head.startswith(_NPY_MAGIC):
        raise DataFileError(path, "is a single .npy array, not an .npz archive")
    if head.startswith(_ZIP_MAGIC[:2]):
        raise DataFileError(path, "is truncated: a zip file without its central directory")
    raise DataFileError(path, "is not an .npz archive (not a zip file)")


def _check_member_sizes(path: str | Path) -> None:
    """Refuse, from the headers alone, an array that would be too large once read.

    An .npz member's header states its shape and dtype; a few bytes of zip can claim terabytes.
    """
    try:
        with zipfile.ZipFile(path) as archive:
            for info in archive.infolist():
                if not info.filename.endswith(".npy"):
                    continue
                with archive.open(info) as member:
                    version = np.lib.format.read_magic(member)
                    if version == (1, 0):
                        shape, _, dtype = np.lib.format.read_array_header_1_0(member)
                    else:
                        shape, _, dtype = np.lib.format.read_array_header_2_0(member)
                name = info.filename.removesuffix(".npy")
                if shape and shape[0] > LIMITS.max_frames:
                    raise DataFileError(
                        path,
                        f"{name} claims {shape[0]} frames; at most {LIMITS.max_frames} are read"
                        " (linescan.limits.LIMITS)",
                    )
                if math.prod(shape) * dtype.itemsize > LIMITS.max_array_bytes:
                    raise DataFileError(
                        path,
                        f"{name} claims shape {shape} of {dtype}, more than"
                        f" {LIMITS.max_array_bytes} bytes (linescan.limits.LIMITS)",
                    )
    except DataFileError:
        raise
    except (zipfile.BadZipFile, EOFError, OSError, ValueError) as exc:
        raise DataFileError(path, f"is truncated or not an .npz archive ({exc})") from None


def _csv_fields(line: str, path: str | Path, number: int) -> list[str]:
    """The fields of one CSV line: ``,`` or ``;`` separated, less the K213's ``t,2,n,`` prefix."""
    if "," in line and ";" in line:
        raise DataFileError(path, "mixes ',' and ';' separators in one line", number, "line")
    fields = [f.strip() for f in line.split(";" if ";" in line else ",")]
    if tuple(f.lower() for f in fields[: len(_K213_PREFIX)]) == _K213_PREFIX:
        fields = fields[len(_K213_PREFIX) :]
    return fields


def _csv_camera(text: str, path: str | Path) -> LineCameraSpec | None:
    """The camera a CSV file's :data:`CSV_CAMERA_PREFIX` comment records, or None."""
    lines = [line.strip() for line in text.splitlines()]
    found = [line for line in lines if line.startswith(CSV_CAMERA_PREFIX)]
    if not found:
        return None
    if len(found) > 1:
        raise DataFileError(path, f"records its camera twice ({CSV_CAMERA_PREFIX!r} lines)")
    number = lines.index(found[0]) + 1
    try:
        described = parse_json(found[0][len(CSV_CAMERA_PREFIX) :], path)
    except DataFileError as exc:
        raise DataFileError(path, f"camera {exc.problem}", number, "line") from None
    return camera_from_dict(described, f"{path}, line {number}")


def _read_csv_rows(
    path: str | Path, what: str, low: int, high: int, camera: object = None
) -> tuple[np.ndarray, LineCameraSpec]:
    """The rows of a CSV file and its camera: the one it records, else ``camera``, else the
    K213; a recorded camera that disagrees with a given one is refused."""
    text = read_text(path)
    recorded = _csv_camera(text, path)
    given = None if camera is None else as_camera(camera)
    if recorded is not None and given is not None and recorded != given:
        raise DataFileError(path, f"records camera {recorded.describe()}, not {given.describe()}")
    camera = recorded or given or K213
    n_pixels = camera.n_pixels
    if what == "grey levels":
        high = camera.max_level
    rows: list[list[int]] = []
    for number, line in enumerate(text.splitlines(), start=1):
        line = line.strip()
        if not line or line.startswith("#"):
            continue
        if len(rows) == LIMITS.max_frames:
            raise DataFileError(
                path,
                f"holds more than {LIMITS.max_frames} frames (linescan.limits.LIMITS)",
                number,
                "line",
            )
        fields = _csv_fields(line, path, number)
        if len(fields) != n_pixels:
            raise DataFileError(
                path,
                f"has {len(fields)} values, expected {n_pixels} {what} (camera"
                f" {camera.describe()})",
                number,
                "line",
            )
        bad = next((f for f in fields if not _INTEGER_FIELD.fullmatch(f)), None)
        if bad is not None:
            shown = bad if len(bad) <= 20 else bad[:17] + "..."
            raise DataFileError(
                path, f"value {shown!r} is not an integer {what[:-1]}", number, "line"
            )
        long = next((f for f in fields if len(f) > LIMITS.max_integer_digits), None)
        if long is not None:
            raise DataFileError(
                path,
                f"value of {len(long)} digits is outside {low}..{high} ({what})",
                number,
                "line",
            )
        values = [int(f) for f in fields]
        out_of_range = [v for v in values if not low <= v <= high]
        if out_of_range:
            raise DataFileError(
                path,
                f"value {out_of_range[0]} is outside {low}..{high} ({what})",
                number,
                "line",
            )
        rows.append(values)
    if not rows:
        raise DataFileError(path, f"holds no frames (expected lines of {n_pixels} {what})")
    return np.asarray(rows), camera


def load_scanlines_csv(path: str | Path, camera: object = None) -> np.ndarray:
    """Read raw scanlines from a CSV file, one frame a line of n_pixels integers 0..max_level.

    A line is the K213's answer to ``T,2,N`` as the robot sends it (``t,2,n,`` then 64 levels,
    the prefix in either case) or the levels alone. Fields are separated by ``,`` or by
    ``;`` (one of them per line), with optional spaces; a UTF-8 byte-order mark is skipped, and
    so are blank lines and lines starting with ``#``. A comment line
    ``# linescan camera: {...}`` (:data:`CSV_CAMERA_PREFIX`, then the camera as JSON) records the
    camera; without one the file is of ``camera``, or of the K213 when that is None.

    Parameters
    ----------
    path : str or pathlib.Path
        The file.
    camera : LineCameraSpec or str, optional
        The camera of a file that records none; a file recording another is refused.

    Returns
    -------
    numpy.ndarray of uint8, shape (N, n_pixels)
        The grey levels (:func:`load_frames` also gives the camera).

    Raises
    ------
    DataFileError
        Naming the line (1-based) of a row with the wrong count of values, a value that is not
        an integer or one outside 0..max_level, or a malformed or disagreeing camera line.
    """
    return _read_csv_rows(path, "grey levels", 0, K213.max_level, camera)[0].astype(np.uint8)


def load_labels_csv(path: str | Path, camera: object = None) -> np.ndarray:
    """Read per-pixel labels from a CSV file, one frame a line of n_pixels codes 0..3.

    The camera (and so n_pixels) is found as by :func:`load_scanlines_csv`.

    Returns
    -------
    numpy.ndarray of int8, shape (N, n_pixels)
    """
    return _read_csv_rows(path, "label codes", 0, 3, camera)[0].astype(np.int8)


#: The columns of an odometry CSV, one frame a line, beside a CSV of scanlines.
ODOMETRY_COLUMNS = ("episode", "time", "encoder_left", "encoder_right")


#: The range of an integer column of an odometry CSV: what an int64 array holds.
_INT64 = np.iinfo(np.int64)


def _odometry_integer(text: str, column: str, path: str | Path, number: int) -> int:
    """One integer field of an odometry CSV, within an int64; DataFileError naming the line."""
    shown = text if len(text) <= 20 else text[:17] + "..."
    if not _INTEGER_FIELD.fullmatch(text):
        raise DataFileError(path, f"{column} {shown!r} is not an integer", number, "line")
    digits = len(text.lstrip("+-"))
    if digits > LIMITS.max_integer_digits:
        raise DataFileError(
            path, f"{column} of {digits} digits is outside a 64-bit integer", number, "line"
        )
    value = int(text)
    if not _INT64.min <= value <= _INT64.max:
        raise DataFileError(path, f"{column} {value} is outside a 64-bit integer", number, "line")
    return value


def load_odometry_csv(path: str | Path) -> dict[str, np.ndarray]:
    """Read the sequence columns of an episodes CSV: episode, time, left and right encoder.

    One frame a line, ``episode,time,encoder_left,encoder_right`` (an integer ≥ 0, seconds, two
    integer counters); blank lines and lines starting with ``#`` are skipped. The file is read
    as the other CSV files are (:func:`linescan.files.read_text`: UTF-8, a byte-order mark
    skipped, at most ``LIMITS.max_file_bytes``).

    Returns
    -------
    dict
        ``episode`` (N,) int64, ``time`` (N,) float, ``encoders`` (N, 2) int64.

    Raises
    ------
    DataFileError
        When the file is missing, unreadable, too large or not text; naming the line of a row
        with a missing column, a time that is not a finite number, an episode id or counter
        that is not an integer or lies outside an int64 (at most ``LIMITS.max_integer_digits``
        digits are read), or the line past ``LIMITS.max_frames`` frames.
    """
    text = read_text(path)
    episode, time, encoders = [], [], []
    names = ", ".join(ODOMETRY_COLUMNS)
    for number, line in enumerate(text.splitlines(), start=1):
        line = line.strip()
        if not line or line.startswith("#"):
            continue
        fields = [f.strip() for f in line.split(",")]
        if len(fields) != len(ODOMETRY_COLUMNS):
            missing = ODOMETRY_COLUMNS[len(fields) :]
            what = f"no {', '.join(missing)} column" if missing else "too many columns"
            raise DataFileError(
                path, f"has {len(fields)} values ({what}); expected {names}", number, "line"
            )
        if len(episode) == LIMITS.max_frames:
            raise DataFileError(
                path,
                f"holds more than {LIMITS.max_frames} frames (linescan.limits.LIMITS)",
                number,
                "line",
            )
        first, left, right = (
            _odometry_integer(fields[k], ODOMETRY_COLUMNS[k], path, number) for k in (0, 2, 3)
        )
        try:
            seconds = float(fields[1])
        except ValueError:
            raise DataFileError(
                path, f"time {fields[1]!r} is not a number", number, "line"
            ) from None
        if not math.isfinite(seconds):
            raise DataFileError(path, f"time {fields[1]!r} is not finite", number, "line")
        episode.append(first)
        time.append(seconds)
        encoders.append((left, right))
    if not episode:
        raise DataFileError(path, f"holds no frames (expected lines of {names})")
    return {
        "episode": np.asarray(episode, dtype=np.int64),
        "time": np.asarray(time, dtype=np.float64),
        "encoders": np.asarray(encoders, dtype=np.int64),
    }


def load_frames(
    path: str | Path,
    labels_path: str | Path | None = None,
    odometry_path: str | Path | None = None,
    camera: object = None,
) -> FrameSet:
    """Read a frame set from an ``.npz`` archive or a CSV file of scanlines.

    Parameters
    ----------
    path : str or pathlib.Path
        ``*.npz`` (see :func:`load_npz`) or ``*.csv`` (see :func:`load_scanlines_csv`).
    labels_path : str or pathlib.Path, optional
        For a CSV of scanlines: a CSV of labels, one line per frame.
    odometry_path : str or pathlib.Path, optional
        For a CSV of scanlines of sequences: its odometry CSV (:func:`load_odometry_csv`).
    camera : LineCameraSpec or str, optional
        The camera the file must be of: for a CSV that records none, the camera it is read as
        (default the K213); a file that records another camera is refused.

    Raises
    ------
    DataFileError
        On any problem with either file, frame counts that disagree, or a camera other than
        ``camera``.
    """
    suffix = Path(path).suffix.lower()
    if suffix == ".csv":
        scanlines, found = _read_csv_rows(path, "grey levels", 0, K213.max_level, camera)
        scanlines = scanlines.astype(np.uint8)
        labels = None
        if labels_path is not None:
            labels = load_labels_csv(labels_path, found)
            if labels.shape[0] != scanlines.shape[0]:
                raise DataFileError(
                    labels_path,
                    f"has {labels.shape[0]} frames of labels but {path} has "
                    f"{scanlines.shape[0]} scanlines",
                )
        sequence: dict[str, np.ndarray] = {}
        if odometry_path is not None:
            sequence = load_odometry_csv(odometry_path)
            if sequence["episode"].shape[0] != scanlines.shape[0]:
                raise DataFileError(
                    odometry_path,
                    f"has {sequence['episode'].shape[0]} frames of odometry but {path} has "
                    f"{scanlines.shape[0]} scanlines",
                )
        try:
            return FrameSet(
                scanlines, labels=labels, **sequence, meta={"source": str(path)}, camera=found
            )
        except InputError as exc:
            raise DataFileError(odometry_path or path, str(exc)) from None
    for extra in (labels_path, odometry_path):
        if extra is not None:
            raise DataFileError(extra, "labels and odometry files go only with a CSV of scanlines")
    if suffix != ".npz":
        raise DataFileError(path, f"has unknown extension {suffix!r}; expected .npz or .csv")
    frames = load_npz(path)
    if camera is not None and frames.camera != as_camera(camera):
        wanted = as_camera(camera).describe()
        raise DataFileError(
            path, f"holds frames of camera {frames.camera.describe()}, not {wanted}"
        )
    return frames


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
    _refuse_empty(frames, path)
    if labels_path is not None and frames.labels is None:
        raise DataFileError(labels_path, "cannot be written: the frames carry no labels")
    # The K213's files keep the bytes they had before cameras were recorded.
    header = "" if frames.camera == K213 else _camera_comment(frames.camera)
    targets = [(Path(path), frames.scanlines, "%d", header)]
    if labels_path is not None:
        targets.append((Path(labels_path), frames.labels, "%d", header))
    if odometry_path is not None:
        if frames.episode is None or frames.time is None or frames.encoders is None:
            raise DataFileError(
                odometry_path, "cannot be written: the frames carry no episode, time and encoders"
            )
        # One structured row a frame: the integer columns stay integers, time keeps its digits.
        table = np.empty(len(frames), dtype=[("e", "i8"), ("t", "f8"), ("l", "i8"), ("r", "i8")])
        table["e"], table["t"] = frames.episode, frames.time
        table["l"], table["r"] = frames.encoders[:, 0], frames.encoders[:, 1]
        fmt = "%d,%.17g,%d,%d"
        targets.append((Path(odometry_path), table, fmt, ",".join(ODOMETRY_COLUMNS)))
    _write_texts_together(targets)


def _camera_comment(camera: LineCameraSpec) -> str:
    """The :data:`CSV_CAMERA_PREFIX` line, less the ``# `` that ``numpy.savetxt`` writes."""
    return f"{CSV_CAMERA_PREFIX[2:]} {json.dumps(camera.to_dict())}"


def _write_texts_together(targets: list[tuple[Path, np.ndarray, str, str]]) -> None:
    """Write each array as CSV to its target: every temporary file in full, then the renames.

    Each :func:`atomic_write` renames its temporary file over its target when its block ends;
    the blocks are nested, so no rename happens before every file has been written and flushed,
    and an error in any of them discards every temporary file.
    """
    with ExitStack() as stack:
        for target, array, fmt, header in targets:
            handle = stack.enter_context(atomic_write(target, "w"))
            np.savetxt(handle, array, fmt=fmt, delimiter=",", header=header)
            handle.flush()
