"""Progress bars for long work: shown in a terminal, silent when piped or asked to be quiet."""

from __future__ import annotations

import sys

__all__ = ["Progress"]


class Progress:
    """A task counter that draws a rich progress bar only when stderr is a terminal.

    Parameters
    ----------
    quiet : bool
        Never draw anything.
    """

    def __init__(self, quiet: bool = False) -> None:
        self.enabled = not quiet and sys.stderr.isatty()
        self._bar = None

    def __enter__(self) -> Progress:
        if self.enabled:
            from rich.console import Console
            from rich.progress import (
                BarColumn,
                MofNCompleteColumn,
                TextColumn,
                TimeElapsedColumn,
            )
            from rich.progress import Progress as RichProgress

            self._bar = RichProgress(
                TextColumn("{task.description}"),
                BarColumn(),
                MofNCompleteColumn(),
                TimeElapsedColumn(),
                console=Console(stderr=True),
                transient=True,
            )
            self._bar.__enter__()
        return self

    def __exit__(self, *exc: object) -> None:
        if self._bar is not None:
            self._bar.__exit__(*exc)
            self._bar = None

    def add_task(self, description: str, total: int) -> int | None:
        """Start a task of ``total`` steps; returns its id (None when not drawing)."""
        if self._bar is None:
            return None
        return self._bar.add_task(description, total=total)

    def describe(self, task: int | None, description: str) -> None:
        """Change what the bar of ``task`` says it is doing."""
        if self._bar is not None and task is not None:
            self._bar.update(task, description=description)

    def advance(self, task: int | None, steps: int = 1) -> None:
        """Count ``steps`` more steps of ``task`` done."""
        if self._bar is not None and task is not None:
            self._bar.advance(task, steps)
