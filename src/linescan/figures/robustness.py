"""The robustness study as a PNG (``linescan benchmark --robustness --png``): each method's change
against the standard world, one panel per metric."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from linescan.evaluation.report import ROBUSTNESS_TITLES
from linescan.evaluation.robustness import ROBUSTNESS_METRICS, RobustnessResult
from linescan.figures.scene import pyplot, save_png

__all__ = ["plot_robustness"]


def plot_robustness(result: RobustnessResult, path: str | Path) -> None:
    """Draw the losses as a PNG: one panel per metric, bars per change and method (± interval).

    Parameters
    ----------
    result : RobustnessResult
        What :func:`~linescan.evaluation.robustness.run_robustness` returned.
    path : str or pathlib.Path
        The PNG to write (whole, or not at all).
    """
    plt = pyplot()
    cfg = result.config
    changes = [c.name for c in cfg.changes[1:]]
    methods = list(cfg.methods)
    rows = len(ROBUSTNESS_METRICS)
    fig, panels = plt.subplots(rows, 1, figsize=(14, 4 * rows))
    colours = plt.get_cmap("tab20")(np.linspace(0, 1, max(len(methods), 2)))
    width = 0.8 / len(methods)
    x = np.arange(len(changes))
    for panel, metric in zip(np.atleast_1d(panels), ROBUSTNESS_METRICS, strict=True):
        for i, method in enumerate(methods):
            recs = [result.find(method, f"{metric}_loss", c) for c in changes]
            if all(r is None for r in recs):
                continue
            change = np.array([np.nan if r is None else -r.value for r in recs])
            below = np.array([0.0 if r is None else r.high - r.value for r in recs])
            above = np.array([0.0 if r is None else r.value - r.low for r in recs])
            pos = x - 0.4 + width * (i + 0.5)
            panel.bar(
                pos, change, width, yerr=[below, above], capsize=1.5, color=colours[i], label=method
            )
        panel.axhline(0.0, color="black", linewidth=0.8)
        panel.set_xticks(x, changes)
        panel.set_ylabel("points vs standard world")
        title = ROBUSTNESS_TITLES[metric]
        panel.set_title(f"{title}: change against the standard world ({cfg.n_frames:,} frames)")
    np.atleast_1d(panels)[0].legend(ncol=5, fontsize=8, loc="lower left")
    fig.tight_layout()
    try:
        save_png(fig, path)
    finally:
        plt.close(fig)
