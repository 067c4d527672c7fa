"""Reading frame sets: ``.npz`` archives and CSV files of raw scanlines, whole or in blocks.

Loading validates everything and answers bad input with one
:class:`~linescan.errors.DataFileError` naming the file, the row and the problem; nothing is
half-loaded. :func:`iter_frames` reads a file a block of frames at a time, checking each block
as :func:`load_frames` checks the whole. No pickle: ``numpy.load`` is called with
``allow_pickle=False``. Writing is :mod:`linescan.data.writing`'s (:func:`save_npz` and
:func:`save_csv` are re-exported here).
"""

from __future__ import annotations

import math
import re
import zipfile
import zlib
from collections.abc import Iterator
from pathlib import Path

import numpy as np

from linescan.cameras import K213, LineCameraSpec, as_camera, camera_from_dict
from linescan.data import categories
from linescan.data.frames import OPTIONAL_ARRAYS, FrameSet, FrameSetProblem
from linescan.data.npz_stream import NpzMember, NpzReader, check_member_sizes, check_zip
from linescan.data.writing import CSV_CAMERA_PREFIX, ODOMETRY_COLUMNS, save_csv, save_npz
from linescan.errors import DataFileError, InputError
from linescan.files import parse_json, read_text
from linescan.limits import LIMITS
from linescan.validation import as_count

__all__ = [
    "CSV_CAMERA_PREFIX",
    "KNOWN_NPZ_ARRAYS",
    "READ_BLOCK_FRAMES",
    "iter_frames",
    "load_frames",
    "load_labels_csv",
    "load_npz",
    "load_odometry_csv",
    "load_scanlines_csv",
    "npz_meta_camera",
    "save_csv",
    "save_npz",
]

#: The members a frame set's archive may hold.
KNOWN_NPZ_ARRAYS = frozenset({"scanlines", "meta", "camera", *OPTIONAL_ARRAYS})


# One CSV field: an optional sign and ASCII digits, nothing else (no "1_0", "²", "٣").
_INTEGER_FIELD = re.compile(r"[+-]?[0-9]+")

# The K213's answer to its read command ``T,2,N`` starts with these fields (any case).
_K213_PREFIX = ("t", "2", "n")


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
    check_zip(path)
    check_member_sizes(path)
    raw: dict[str, np.ndarray] = {}
    try:
        loaded = np.load(path, allow_pickle=False)
        if not isinstance(loaded, np.lib.npyio.NpzFile):
            raise DataFileError(path, "is a single .npy array, not an .npz archive")
        with loaded as archive:
            unknown = sorted(set(archive.files) - KNOWN_NPZ_ARRAYS)
            if unknown:
                raise DataFileError(
                    path, f"holds unknown arrays {unknown}; known: {sorted(KNOWN_NPZ_ARRAYS)}"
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
    except (zipfile.BadZipFile, zlib.error, EOFError, KeyError) as exc:
        raise DataFileError(path, f"is truncated or not an .npz archive ({exc})") from None
    meta, camera = npz_meta_camera(raw, path)
    meta = categories.expand(meta, path)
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


def npz_meta_camera(raw: dict[str, np.ndarray], path: str | Path) -> tuple[dict, LineCameraSpec]:
    """Take an archive's ``meta`` and ``camera`` members out of ``raw``, parsed and checked: a
    dict (empty without one) and the camera (the K213 without one)."""
    meta: dict[str, object] = {}
    if "meta" in raw:
        meta = _json_member(raw, "meta", path)
        if not isinstance(meta, dict):
            raise DataFileError(path, "meta must be a JSON object")
    camera = K213
    if "camera" in raw:
        camera = camera_from_dict(_json_member(raw, "camera", path), str(path))
    return meta, camera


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
        if len(rows) == LIMITS.max_batch_frames:
            raise DataFileError(
                path,
                f"holds more than {LIMITS.max_batch_frames} frames, read whole"
                " (linescan.limits.LIMITS.max_batch_frames)",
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
        digits are read), or the line past ``LIMITS.max_batch_frames`` frames.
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
        if len(episode) == LIMITS.max_batch_frames:
            raise DataFileError(
                path,
                f"holds more than {LIMITS.max_batch_frames} frames, read whole"
                " (linescan.limits.LIMITS.max_batch_frames)",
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
    _check_camera(path, frames.camera, camera)
    return frames


def _check_camera(path: str | Path, found: LineCameraSpec, camera: object) -> None:
    """Refuse an archive's frames of ``found`` where the caller asked for ``camera``."""
    if camera is not None and found != as_camera(camera):
        wanted = as_camera(camera).describe()
        raise DataFileError(path, f"holds frames of camera {found.describe()}, not {wanted}")


#: Frames :func:`iter_frames` gives at a time by default (``evaluate`` and ``predict
#: --block``): about 10 MB of a 64-pixel camera's arrays.
READ_BLOCK_FRAMES = 50_000

#: The 0-d JSON members of a frame set's archive; the others hold a row a frame.
_JSON_MEMBERS = ("meta", "camera")


def _streamable(path: str | Path) -> list[NpzMember] | None:
    """The members of an archive that can be read by rows: known names, each once, the
    per-frame ones of one number of rows (at least one) stored row-major without objects, the
    JSON ones 0-d strings; None for any other (which :func:`load_npz` reads, or refuses)."""
    check_zip(path)
    members = check_member_sizes(path)
    try:
        with zipfile.ZipFile(path) as archive:
            names = archive.namelist()
    except (zipfile.BadZipFile, OSError):
        return None
    found = {m.name: m for m in members}
    if len(names) != len(members) or len(found) != len(members):
        return None
    if not set(found) <= KNOWN_NPZ_ARRAYS or "scanlines" not in found:
        return None
    rows = found["scanlines"].shape[:1]
    for member in members:
        if member.name in _JSON_MEMBERS:
            plain = member.shape == () and member.dtype.kind == "U"
        else:
            plain = member.shape[:1] == rows and not member.dtype.hasobject
            plain = plain and not (member.fortran_order and len(member.shape) > 1)
        if not plain:
            return None
    return members if rows and rows[0] > 0 else None


def _block_meta(
    meta: dict, start: int, stop: int, n_frames: int, coded: tuple | None = None
) -> dict:
    """A block's ``meta``: the file's, with its per-frame ``categories`` (a list, or the kinds
    and codes of :func:`linescan.data.categories.decode`) cut to the block."""
    if coded is not None:
        kinds, codes = coded
        part = codes[start:stop] if len(codes) == n_frames else codes
        return {**meta, "categories": [kinds[code] for code in part.tolist()]}
    names = meta.get("categories")
    if isinstance(names, list) and len(names) == n_frames:
        return {**meta, "categories": names[start:stop]}
    return meta


def _cut(frames: FrameSet, block: int) -> Iterator[FrameSet]:
    for start in range(0, len(frames), block):
        stop = min(start + block, len(frames))
        part = frames.subset(slice(start, stop))
        yield FrameSet(
            **part.arrays(),
            meta=_block_meta(frames.meta, start, stop, len(frames)),
            camera=frames.camera,
        )


def iter_frames(
    path: str | Path,
    block: int,
    labels_path: str | Path | None = None,
    odometry_path: str | Path | None = None,
    camera: object = None,
) -> Iterator[FrameSet]:
    """The frames of :func:`load_frames`, ``block`` frames at a time (the last block shorter).

    An ``.npz`` archive is read a block at a time from its members' streams (memory holds one
    block), each block checked as :func:`load_npz` checks the whole and a bad value named by
    its frame in the file. A CSV file, or an archive whose arrays cannot be read by rows (stored
    column-major, say), is read whole by :func:`load_frames` and given in blocks.

    Parameters
    ----------
    path, labels_path, odometry_path, camera
        As for :func:`load_frames`.
    block : int
        Frames a block, 1..``LIMITS.max_batch_frames``.

    Yields
    ------
    FrameSet
        Each block, its ``meta`` the file's with ``categories`` (where the file has one a
        frame) cut to the block's frames.

    Raises
    ------
    DataFileError
        As :func:`load_frames`; a problem found in a later block is raised when that block is
        read, after the blocks before it were given.
    InputError
        On a block size that is not an integer in range.
    """
    block = as_count(block, "the block size", minimum=1)
    members = None
    if Path(path).suffix.lower() == ".npz" and labels_path is None and odometry_path is None:
        members = _streamable(path)
    if members is None:
        yield from _cut(load_frames(path, labels_path, odometry_path, camera), block)
        return
    with NpzReader(path, members) as reader:
        raw = {m.name: reader.text(m.name) for m in members if m.name in _JSON_MEMBERS}
        meta, found = npz_meta_camera(raw, path)
        _check_camera(path, found, camera)
        coded = categories.decode(meta, path)
        if coded is not None:  # each block makes the names of its own frames only
            meta = {key: value for key, value in meta.items() if key != "categories"}
        names = [m.name for m in members if m.name not in _JSON_MEMBERS]
        start, n_frames = 0, reader.members["scanlines"].shape[0]
        for arrays in reader.blocks(names, block):
            try:
                checked = FrameSet.checked_arrays(arrays, found)
            except FrameSetProblem as exc:
                row = None if exc.row is None else start + exc.row
                raise DataFileError(path, exc.problem, row) from None
            stop = start + len(checked["scanlines"])
            part = _block_meta(meta, start, stop, n_frames, coded)
            yield FrameSet(**checked, meta=part, camera=found)
            start = stop
