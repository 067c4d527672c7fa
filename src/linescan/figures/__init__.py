"""Every drawing of linescan.

- :mod:`~linescan.figures.scene`: the paper's Figures 3 and 4 (a scene from above over its
  scanline), and the matplotlib helpers every other module draws with;
- :mod:`~linescan.figures.benchmark`: ``linescan benchmark --png`` (Table 2's bars, Figure 5);
- :mod:`~linescan.figures.robustness`: ``linescan benchmark --robustness --png``;
- :mod:`~linescan.figures.match_study`: ``linescan match --png``;
- :mod:`~linescan.figures.tracking`: ``linescan evaluate --track --png`` (one sequence);
- :mod:`~linescan.figures.match`, :mod:`~linescan.figures.drive`: the match view (a GIF or MP4)
  of a played match and of a drive log;
- :mod:`~linescan.figures.topview`: the environment's top view as an RGB array;
  :mod:`~linescan.figures.live_view`: a scanline stream drawn live in a terminal.
"""

from linescan.figures.scene import draw_figure, format_rendering

__all__ = ["draw_figure", "format_rendering"]
