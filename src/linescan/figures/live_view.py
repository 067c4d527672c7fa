"""A live view of a scanline stream in a terminal: grey levels, their labels, a status line.

Drawn with rich on stderr, only when stderr is a terminal and not asked to be quiet, so that a
piped run prints nothing; rich throttles the redraws, so updating it every frame costs little.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from linescan.labels import LETTERS
from linescan.progress import TerminalDisplay

__all__ = ["ScanlineView"]

#: Colour of each label's letter (wall, ball, goal, robot), as the render figure colours them.
LABEL_STYLES = ("grey62", "bold yellow", "bold blue", "magenta")

#: Redraws per second at most.
REFRESH_PER_SECOND = 10


class ScanlineView(TerminalDisplay):
    """The latest frame as 64 grey cells, the recogniser's letters under them, and a status line.

    Parameters
    ----------
    title : str
        Shown above the frame.
    quiet : bool
        Never draw anything.
    """

    def __init__(self, title: str, quiet: bool = False) -> None:
        super().__init__(quiet)
        self.title = title

    def open(self, console: Any) -> Any:
        """The live area, redrawn at most :data:`REFRESH_PER_SECOND` times a second."""
        from rich.live import Live

        return Live(
            console=console,
            refresh_per_second=REFRESH_PER_SECOND,
            transient=False,
        )

    def update(self, scanline: np.ndarray, labels: np.ndarray | None, status: str) -> None:
        """Show one frame.

        Parameters
        ----------
        scanline : numpy.ndarray of uint8, shape (64,)
        labels : numpy.ndarray of int8, shape (64,), or None
            Label codes, or None when the recogniser gives none.
        status : str
            The progress line (frames, rate, link failures).
        """
        if self.display is None:
            return
        from rich.text import Text

        text = Text(self.title + "\n")
        for grey in np.asarray(scanline).tolist():
            text.append("█", style=f"rgb({grey},{grey},{grey})")
        text.append("\n")
        if labels is not None:
            for code in np.asarray(labels).tolist():
                text.append(LETTERS[code], style=LABEL_STYLES[code])
            text.append("\n")
        text.append(status)
        self.display.update(text)
