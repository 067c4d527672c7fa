"""Files read within bounds and written whole or not at all.

Writing goes to a temporary file beside the target that replaces it only when the block ends
without error; an error, an interrupt or a SIGTERM removes the temporary file. Reading text
refuses files larger than ``LIMITS.max_file_bytes``; reading JSON refuses integers with more
than ``LIMITS.max_integer_digits`` digits and nesting deeper than ``LIMITS.max_json_depth``.
"""

from __future__ import annotations

import json
import os
import signal
import tempfile
import threading
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import IO, Any

from linescan.errors import DataFileError
from linescan.limits import LIMITS

__all__ = [
    "Terminated",
    "atomic_path",
    "atomic_write",
    "parse_json",
    "read_json",
    "read_text",
    "temporary_file_beside",
]

#: The exit status of a process ended by SIGTERM (128 + the signal's number).
_SIGTERM_STATUS = 128 + signal.SIGTERM


class Terminated(SystemExit):
    """SIGTERM arrived while a file was being written; the temporary file is gone.

    A :class:`SystemExit` (status 143), so that an uncaught one ends the program quietly, as
    the signal would have, but only after the ``finally`` blocks have cleaned up.
    """

    def __init__(self) -> None:
        super().__init__(_SIGTERM_STATUS)


def _umask() -> int:
    """The process's umask (read by setting it, so set it straight back)."""
    mask = os.umask(0o022)
    os.umask(mask)
    return mask


def temporary_file_beside(path: str | Path, suffix: str = ".tmp") -> tuple[int, Path]:
    """Create a temporary file beside ``path``, with the mode a plain ``open()`` would give it.

    The file, ``.NAME.XXXXXXXX.tmp`` in ``path``'s folder (``suffix`` in place of ``.tmp``,
    for a writer that reads the type from the name), is meant to be renamed over ``path`` once
    written. ``tempfile.mkstemp`` makes it private (0600); it is given 0666 less the umask
    instead, so that the renamed file has the mode ``open(path, "w")`` would have given it.

    Parameters
    ----------
    path : str or pathlib.Path
        The file the temporary one will replace; its folder must exist.

    Returns
    -------
    fd : int
        The open file descriptor (the caller closes it, e.g. through ``os.fdopen``).
    tmp : pathlib.Path
        The temporary file.

    Raises
    ------
    OSError
        When the folder cannot hold a new file; nothing is left behind.
    """
    path = Path(path)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=suffix)
    try:
        os.chmod(tmp, 0o666 & ~_umask())
    except BaseException:
        os.close(fd)
        Path(tmp).unlink(missing_ok=True)
        raise
    return fd, Path(tmp)


def _raise_terminated(signum: int, frame: object) -> None:
    raise Terminated


@contextmanager
def _sigterm_raises() -> Iterator[None]:
    """Within the block, SIGTERM raises :class:`Terminated` (main thread only, where it can)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = signal.signal(signal.SIGTERM, _raise_terminated)
    try:
        yield
    finally:
        signal.signal(signal.SIGTERM, previous)


@contextmanager
def atomic_path(path: str | Path, suffix: str = ".tmp") -> Iterator[Path]:
    """A temporary file's name beside ``path``, renamed over ``path`` only if the block succeeds.

    For a writer that takes a file name rather than an open file (an MP4 encoder); the block
    writes the file the name names. :func:`atomic_write` is this with the file opened.

    Parameters
    ----------
    path : str or pathlib.Path
        The target; its folder is created if missing.
    suffix : str
        The temporary file's extension (``.mp4`` for a writer that reads the type from it).

    Raises
    ------
    DataFileError
        Naming ``path`` (never the temporary name) when it is a directory or cannot be written.
    Terminated
        On SIGTERM during the block, after the temporary file is removed.
    """
    path = Path(path)
    if path.is_dir():
        raise DataFileError(path, "is a directory; give a file name to write")
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = temporary_file_beside(path, suffix)
        os.close(fd)
    except OSError as exc:
        raise DataFileError(path, f"cannot be written ({exc.strerror or exc})") from None
    with _sigterm_raises():
        try:
            yield tmp
            try:
                os.replace(tmp, path)
            except OSError as exc:
                raise DataFileError(path, f"cannot be written ({exc.strerror or exc})") from None
        except BaseException:
            tmp.unlink(missing_ok=True)
            raise


@contextmanager
def atomic_write(path: str | Path, mode: str = "wb") -> Iterator[IO]:
    """Open a temporary file beside ``path`` that replaces ``path`` only if the block succeeds.

    Parameters
    ----------
    path : str or pathlib.Path
        The target; its folder is created if missing.
    mode : {"wb", "w"}
        Binary or text.

    Raises
    ------
    DataFileError
        Naming ``path`` (never the temporary name) when it is a directory or cannot be written.
    Terminated
        On SIGTERM during the block, after the temporary file is removed.
    """
    with atomic_path(path) as tmp, open(tmp, mode) as handle:
        yield handle


def read_text(path: str | Path, encoding: str = "utf-8", limit: str = "max_file_bytes") -> str:
    """The text of a file of at most ``LIMITS.<limit>`` bytes, less a leading byte-order mark.

    Parameters
    ----------
    path : str or pathlib.Path
        The file.
    encoding : str
        Its text encoding.
    limit : str
        The field of :data:`~linescan.limits.LIMITS` that bounds its size: ``max_file_bytes``
        (CSV and JSON files), ``max_model_bytes`` (a saved recogniser). A larger file is
        refused having read no more than one byte past the bound.

    Raises
    ------
    DataFileError
        When the file is missing, unreadable, too large or not text in ``encoding``.
    """
    path = Path(path)
    most = getattr(LIMITS, limit)
    try:
        with open(path, "rb") as handle:
            data = handle.read(most + 1)
    except FileNotFoundError:
        raise DataFileError(path, "does not exist") from None
    except IsADirectoryError:
        raise DataFileError(path, "is a directory, not a file") from None
    except OSError as exc:
        raise DataFileError(path, f"cannot be read ({exc.strerror or exc})") from None
    if len(data) > most:
        raise DataFileError(path, f"is larger than {most} bytes (linescan.limits.LIMITS.{limit})")
    try:
        text = data.decode(encoding)
    except UnicodeDecodeError:
        raise DataFileError(path, "is not a text file") from None
    return text.removeprefix("\ufeff")


def _bounded_int(text: str) -> int:
    if len(text.lstrip("-")) > LIMITS.max_integer_digits:
        raise ValueError(f"an integer of {len(text.lstrip('-'))} digits")
    return int(text)


def _depth(value: Any) -> int:
    """Nesting depth of parsed JSON, without recursion (1 for a bare number)."""
    deepest, stack = 0, [(value, 1)]
    while stack:
        item, level = stack.pop()
        deepest = max(deepest, level)
        if isinstance(item, dict):
            stack.extend((v, level + 1) for v in item.values())
        elif isinstance(item, list):
            stack.extend((v, level + 1) for v in item)
    return deepest


def parse_json(text: str, source: str | Path) -> Any:
    """Parse JSON text within the limits on integers and nesting.

    Raises
    ------
    DataFileError
        Naming ``source``: not JSON, an integer too long, or nesting too deep.
    """
    try:
        value = json.loads(text, parse_int=_bounded_int)
    except RecursionError:
        value = None
        problem = f"nests deeper than {LIMITS.max_json_depth} levels"
    except json.JSONDecodeError as exc:
        raise DataFileError(source, f"is not JSON ({exc})") from None
    except ValueError as exc:
        raise DataFileError(
            source, f"holds {exc}; at most {LIMITS.max_integer_digits} digits are read"
        ) from None
    else:
        problem = None
        if _depth(value) > LIMITS.max_json_depth:
            problem = f"nests deeper than {LIMITS.max_json_depth} levels"
    if problem is not None:
        raise DataFileError(source, problem)
    return value


def read_json(path: str | Path, limit: str = "max_file_bytes") -> Any:
    """Read a JSON file within :data:`~linescan.limits.LIMITS` (size, digits, nesting).

    ``limit`` names the bound on the file's size, as for :func:`read_text`; a file above it is
    refused before it is parsed.

    Raises
    ------
    DataFileError
        Naming ``path`` and what is wrong.
    """
    return parse_json(read_text(path, limit=limit), path)
