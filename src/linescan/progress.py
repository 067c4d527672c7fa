"""Progress bars for long work: shown in a terminal, silent when piped or asked to be quiet.

:class:`TerminalDisplay` is what every such display shares (drawn with rich on stderr only when
stderr is a terminal and not asked to be quiet); :class:`Progress` is the task counter built on it.
"""

from __future__ import annotations

import sys
from typing import Any, Self

__all__ = ["Progress", "TerminalDisplay"]


class TerminalDisplay:
    """A rich display on stderr, drawn only when stderr is a terminal and not asked to be quiet.

    A subclass says what is drawn (:meth:`open`); used as a context manager, the display is
    entered with the block and closed after it, and is None (nothing drawn) when not enabled.

    Parameters
    ----------
    quiet : bool
        Never draw anything.
    """

    def __init__(self, quiet: bool = False) -> None:
        self.enabled = not quiet and sys.stderr.isatty()
        self.display: Any = None

    def open(self, console: Any) -> Any:
        """The rich display to draw on ``console`` (a ``rich.console.Console`` on stderr): a
        ``rich.progress.Progress``, a ``rich.live.Live``."""
        raise NotImplementedError

    def __enter__(self) -> Self:
        if self.enabled:
            from rich.console import Console

            self.display = self.open(Console(stderr=True))
            self.display.__enter__()
        return self

    def __exit__(self, *exc: object) -> None:
        if self.display is not None:
            self.display.__exit__(*exc)
            self.display = None


class Progress(TerminalDisplay):
    """A task counter that draws a rich progress bar only when stderr is a terminal.

    Parameters
    ----------
    quiet : bool
        Never draw anything.
    """

    def open(self, console: Any) -> Any:
        """The bar: the task's description, a bar, done of total and the time elapsed."""
        from rich.progress import BarColumn, MofNCompleteColumn, TextColumn, TimeElapsedColumn
        from rich.progress import Progress as RichProgress

        return RichProgress(
            TextColumn("{task.description}"),
            BarColumn(),
            MofNCompleteColumn(),
            TimeElapsedColumn(),
            console=console,
            transient=True,
        )

    def add_task(self, description: str, total: int) -> int | None:
        """Start a task of ``total`` steps; returns its id (None when not drawing)."""
        if self.display is None:
            return None
        return self.display.add_task(description, total=total)

    def describe(self, task: int | None, description: str) -> None:
        """Change what the bar of ``task`` says it is doing."""
        if self.display is not None and task is not None:
            self.display.update(task, description=description)

    def advance(self, task: int | None, steps: int = 1) -> None:
        """Count ``steps`` more steps of ``task`` done."""
        if self.display is not None and task is not None:
            self.display.advance(task, steps)
