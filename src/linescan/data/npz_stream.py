"""``.npz`` archives written and read block by block, in memory bounded by the block.

An ``.npz`` archive is a zip file of ``.npy`` members, one an array. :class:`NpzWriter` takes the
per-frame arrays a block at a time, keeps each array's rows in an unnamed temporary file beside
the target (removed by the system however the process ends) and, when told to finish, writes
each member whole into the archive from its temporary file: the archive is the one
:func:`numpy.savez_compressed` writes for the same arrays, member for member and byte for byte,
but for the members' dates, which are the zip format's epoch (1980-01-01) so that the same
arrays always give the same file. :class:`NpzReader` reads the members' headers and then the rows
of every per-frame member together, a block at a time, from the members' decompressing streams.

:func:`check_zip` and :func:`check_member_sizes` are the checks every reader of an archive makes
before it reads an array: the file is a zip file, and no member claims more than
``LIMITS.max_frames`` frames or ``LIMITS.max_array_bytes`` bytes.
"""

from __future__ import annotations

import math
import tempfile
import zipfile
import zlib
from collections.abc import Iterator
from contextlib import ExitStack
from dataclasses import dataclass
from pathlib import Path
from types import TracebackType
from typing import IO, Self

import numpy as np

from linescan.errors import DataFileError, InputError
from linescan.files import atomic_write
from linescan.limits import LIMITS

__all__ = ["ZIP_DATE", "NpzMember", "NpzReader", "NpzWriter", "check_member_sizes", "check_zip"]

#: The date of every member written: the zip format's epoch, so that the same arrays give the
#: same bytes whenever they are written.
ZIP_DATE = (1980, 1, 1, 0, 0, 0)

#: Bytes copied into a member at a time (numpy's :func:`numpy.lib.format.write_array` writes
#: 16 MiB at a time too).
_COPY_BYTES = 16 * 1024**2

# The first bytes of a .npy file (numpy's format) and of a zip member (an .npz is a zip of them).
_NPY_MAGIC = b"\x93NUMPY"
_ZIP_MAGIC = b"PK\x03\x04"


def check_zip(path: str | Path) -> None:
    """Refuse, by its first bytes and its zip directory, a file that is not an ``.npz`` archive.

    Raises
    ------
    DataFileError
        When the file is missing or unreadable, a single ``.npy`` array, a zip file without its
        central directory (truncated) or no zip file at all.
    """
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


@dataclass(frozen=True)
class NpzMember:
    """What an ``.npy`` member's header says.

    Attributes
    ----------
    name : str
        The array's name (the member's less ``.npy``).
    shape : tuple of int
    dtype : numpy.dtype
    fortran_order : bool
        Whether the data are stored column-major (which cannot be read by rows).
    """

    name: str
    shape: tuple[int, ...]
    dtype: np.dtype
    fortran_order: bool


def _read_header(stream: IO[bytes]) -> tuple[tuple[int, ...], bool, np.dtype]:
    version = np.lib.format.read_magic(stream)
    if version == (1, 0):
        return np.lib.format.read_array_header_1_0(stream)
    return np.lib.format.read_array_header_2_0(stream)


def check_member_sizes(path: str | Path) -> list[NpzMember]:
    """Refuse, from the headers alone, an array that would be too large once read.

    An ``.npz`` member's header states its shape and dtype; a few bytes of zip can claim
    terabytes.

    Returns
    -------
    list of NpzMember
        The ``.npy`` members, in the archive's order.

    Raises
    ------
    DataFileError
        When a member claims more than ``LIMITS.max_frames`` rows or ``LIMITS.max_array_bytes``
        bytes, or a header cannot be read.
    """
    members = []
    try:
        with zipfile.ZipFile(path) as archive:
            for info in archive.infolist():
                if not info.filename.endswith(".npy"):
                    continue
                with archive.open(info) as member:
                    shape, fortran_order, dtype = _read_header(member)
                name = info.filename.removesuffix(".npy")
                if shape and shape[0] > LIMITS.max_frames:
                    raise DataFileError(
                        path,
                        f"{name} claims {shape[0]} frames; at most {LIMITS.max_frames} are read"
                        " (linescan.limits.LIMITS.max_frames)",
                    )
                if math.prod(shape) * dtype.itemsize > LIMITS.max_array_bytes:
                    raise DataFileError(
                        path,
                        f"{name} claims shape {shape} of {dtype}, more than"
                        f" {LIMITS.max_array_bytes} bytes (linescan.limits.LIMITS)",
                    )
                members.append(NpzMember(name, shape, dtype, fortran_order))
    except DataFileError:
        raise
    except (zipfile.BadZipFile, zlib.error, EOFError, OSError, ValueError) as exc:
        raise DataFileError(path, f"is truncated or not an .npz archive ({exc})") from None
    return members


class NpzWriter:
    """Write an ``.npz`` archive of per-frame arrays given a block of frames at a time.

    Used as a context manager: :meth:`append` each block's arrays (the same names, dtypes and
    trailing shapes every time), then :meth:`finish` with the archive's other members (0-d
    arrays such as a JSON string). The target is replaced only when the block ends without an
    error (:func:`linescan.files.atomic_write`); memory holds one block, and the disk beside
    the target each array's rows until the archive is written.

    Parameters
    ----------
    path : str or pathlib.Path
        The archive to write.
    """

    def __init__(self, path: str | Path) -> None:
        self.path = Path(path)
        self._stack = ExitStack()
        self._handle: IO[bytes] | None = None
        self._spools: dict[str, IO[bytes]] = {}
        self._kinds: dict[str, tuple[np.dtype, tuple[int, ...]]] = {}
        self.rows = 0

    def __enter__(self) -> Self:
        self._handle = self._stack.enter_context(atomic_write(self.path))
        return self

    def __exit__(
        self,
        kind: type[BaseException] | None,
        error: BaseException | None,
        trace: TracebackType | None,
    ) -> bool:
        return bool(self._stack.__exit__(kind, error, trace))

    def append(self, arrays: dict[str, np.ndarray]) -> None:
        """Add one block's rows to every array.

        Raises
        ------
        InputError
            When the block's names, dtypes or trailing shapes are not those of the first block,
            or its arrays hold different numbers of rows.
        """
        if self._handle is None:
            raise InputError("NpzWriter.append needs the writer entered (a with block)")
        lengths = {np.shape(value)[0] if np.ndim(value) else -1 for value in arrays.values()}
        if len(lengths) != 1 or -1 in lengths:
            raise InputError(f"a block's arrays must hold one number of rows; got {lengths}")
        kinds = {name: (np.asarray(a).dtype, np.shape(a)[1:]) for name, a in arrays.items()}
        if not self._kinds:
            self._kinds = kinds
            tmp_dir = Path(self._handle.name).parent
            self._spools = {
                name: self._stack.enter_context(tempfile.TemporaryFile(dir=tmp_dir))
                for name in kinds
            }
        elif kinds != self._kinds:
            raise InputError(f"a block holds arrays {kinds}; the first block held {self._kinds}")
        for name, value in arrays.items():
            self._spools[name].write(np.ascontiguousarray(value).tobytes())
        self.rows += lengths.pop()

    def finish(self, others: dict[str, np.ndarray | str]) -> None:
        """Write the archive: every per-frame array's member, then ``others`` (as they are; a
        string as the 0-d unicode array ``numpy.asarray`` makes of it, encoded a piece at a time).

        Raises
        ------
        InputError
            When no block was appended.
        """
        if self._handle is None or not self._kinds:
            raise InputError("NpzWriter.finish needs at least one block appended")
        with zipfile.ZipFile(self._handle, "w", compression=zipfile.ZIP_DEFLATED) as archive:
            for name, (dtype, trailing) in self._kinds.items():
                with self._member(archive, name) as member:
                    header = {
                        "descr": np.lib.format.dtype_to_descr(dtype),
                        "fortran_order": False,
                        "shape": (self.rows, *trailing),
                    }
                    np.lib.format.write_array_header_1_0(member, header)
                    spool = self._spools[name]
                    spool.seek(0)
                    step = max(_COPY_BYTES // dtype.itemsize, 1) * dtype.itemsize
                    while chunk := spool.read(step):
                        member.write(chunk)
            for name, value in others.items():
                with self._member(archive, name) as member:
                    if isinstance(value, str):
                        _write_text(member, value)
                    else:
                        np.lib.format.write_array(member, value, allow_pickle=False)

    @staticmethod
    def _member(archive: zipfile.ZipFile, name: str) -> IO[bytes]:
        info = zipfile.ZipInfo(f"{name}.npy", date_time=ZIP_DATE)
        info.compress_type = zipfile.ZIP_DEFLATED
        return archive.open(info, "w", force_zip64=True)


def _write_text(member: IO[bytes], text: str) -> None:
    """``text`` as the 0-d array ``numpy.asarray(text)`` (UTF-32 code points), without holding
    the four bytes a character that the array would."""
    length = max(len(text), 1)  # numpy stores an empty string as one NUL character
    header = {"descr": f"<U{length}", "fortran_order": False, "shape": ()}
    np.lib.format.write_array_header_1_0(member, header)
    step = _COPY_BYTES // 4
    for start in range(0, len(text), step):
        member.write(text[start : start + step].encode("utf-32-le"))
    if not text:
        member.write(bytes(4))


class NpzReader:
    """Read the per-frame members of an ``.npz`` archive a block of rows at a time.

    Used as a context manager over an archive whose headers :func:`check_member_sizes` has
    read. :meth:`text` reads a 0-d string member; :meth:`blocks` yields the rows of the named
    members together.

    Parameters
    ----------
    path : str or pathlib.Path
        The archive.
    members : list of NpzMember
        Its members (from :func:`check_member_sizes`).
    """

    def __init__(self, path: str | Path, members: list[NpzMember]) -> None:
        self.path = Path(path)
        self.members = {m.name: m for m in members}
        self._stack = ExitStack()
        self._archive: zipfile.ZipFile | None = None

    def __enter__(self) -> Self:
        try:
            self._archive = self._stack.enter_context(zipfile.ZipFile(self.path))
        except (zipfile.BadZipFile, OSError) as exc:
            raise self._broken(exc) from None
        return self

    def __exit__(
        self,
        kind: type[BaseException] | None,
        error: BaseException | None,
        trace: TracebackType | None,
    ) -> bool:
        return bool(self._stack.__exit__(kind, error, trace))

    def _broken(self, exc: BaseException) -> DataFileError:
        return DataFileError(self.path, f"is truncated or not an .npz archive ({exc})")

    def text(self, name: str) -> str:
        """The 0-d unicode member ``name`` as the string ``str(numpy.load(...)[name])`` is,
        decoded a piece at a time (without the four bytes a character of the array)."""
        assert self._archive is not None
        member = self.members[name]
        codec = "utf-32-be" if member.dtype.byteorder == ">" else "utf-32-le"
        pieces = []
        try:
            with self._archive.open(f"{name}.npy") as stream:
                _read_header(stream)
                left = member.dtype.itemsize
                while left > 0:
                    piece = stream.read(min(left, _COPY_BYTES))
                    if not piece:
                        raise DataFileError(self.path, f"is truncated: {name} ends early")
                    left -= len(piece)
                    pieces.append(piece.decode(codec))
        except (zipfile.BadZipFile, zlib.error, EOFError, OSError, ValueError) as exc:
            raise self._broken(exc) from None
        return "".join(pieces).rstrip("\x00")  # numpy drops a string's trailing NULs

    def blocks(self, names: list[str], block: int) -> Iterator[dict[str, np.ndarray]]:
        """The rows of the members ``names`` (C order, one number of rows), ``block`` at a time.

        Each member is read to its end, so that its checksum is checked.

        Raises
        ------
        DataFileError
            When a member is shorter than its header says, or its data or checksum are corrupt.
        """
        assert self._archive is not None
        rows = self.members[names[0]].shape[0]
        with ExitStack() as streams:
            opened = {}
            try:
                for name in names:
                    opened[name] = streams.enter_context(self._archive.open(f"{name}.npy"))
                    _read_header(opened[name])
                for start in range(0, rows, block):
                    count = min(block, rows - start)
                    yield {name: self._rows(opened[name], name, count) for name in names}
                for stream in opened.values():
                    if stream.read(1):
                        raise DataFileError(self.path, "holds more data than its headers say")
            except (zipfile.BadZipFile, zlib.error, EOFError, OSError, ValueError) as exc:
                raise self._broken(exc) from None

    def _rows(self, stream: IO[bytes], name: str, count: int) -> np.ndarray:
        member = self.members[name]
        size = count * math.prod(member.shape[1:]) * member.dtype.itemsize
        data = stream.read(size)
        if len(data) != size:
            raise DataFileError(self.path, f"is truncated: {name} ends before its last frame")
        return np.frombuffer(data, dtype=member.dtype).reshape(count, *member.shape[1:])
