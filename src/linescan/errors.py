"""The one exception family of linescan.

Every error a user can cause (a bad array, a bad file, an unknown name) is raised as a
:class:`LinescanError`, which is also a :class:`ValueError`, with a message that names what is
wrong. The CLI prints that message on one line and exits with status 2.
"""

from __future__ import annotations

__all__ = ["DataFileError", "InputError", "LinescanError", "NotFittedError"]


class LinescanError(ValueError):
    """Base class of every user-facing linescan error."""


class InputError(LinescanError):
    """An array or argument handed to a linescan function is malformed."""


class NotFittedError(LinescanError):
    """A recogniser that learns was asked to predict before ``fit``."""


class DataFileError(LinescanError):
    """A data, model or parameter file cannot be read or is invalid.

    Parameters
    ----------
    path : str
        The file, as the user named it.
    problem : str
        What is wrong, in a few words.
    row : int, optional
        The 0-based frame (row) at which the problem is, where it applies.
    """

    def __init__(self, path: object, problem: str, row: int | None = None) -> None:
        self.path = str(path)
        self.problem = problem
        self.row = row
        where = f"{self.path}" if row is None else f"{self.path}, row {row}"
        super().__init__(f"{where}: {problem}")
