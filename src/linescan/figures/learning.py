"""The learning curve of a PPO run as a PNG (``linescan learn --png``)."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from linescan.figures.scene import pyplot, save_png

__all__ = ["plot_learning_curve"]


def plot_learning_curve(
    steps: np.ndarray, returns: np.ndarray, scored: np.ndarray, path: str | Path, title: str = ""
) -> None:
    """Mean episode return and share of episodes scored against environment steps.

    Parameters
    ----------
    steps : numpy.ndarray of int, shape (R,)
        Environment steps at the end of each rollout.
    returns, scored : numpy.ndarray of float, shape (R,)
        Mean return and share scored of the episodes that ended in each rollout (NaN: none).
    path : str or pathlib.Path
        The PNG to write (whole, or not at all).
    title : str
        Above the panels.
    """
    plt = pyplot()
    fig, (top, bottom) = plt.subplots(2, 1, figsize=(8, 6), sharex=True)
    top.plot(steps, returns, color="tab:blue", linewidth=1.2)
    top.set_ylabel("mean episode return")
    bottom.plot(steps, 100.0 * np.asarray(scored, dtype=float), color="tab:green", linewidth=1.2)
    bottom.set_ylabel("episodes that scored, %")
    bottom.set_xlabel("environment steps")
    bottom.set_ylim(0, 100)
    for panel in (top, bottom):
        panel.grid(alpha=0.3)
    if title:
        top.set_title(title)
    fig.tight_layout()
    try:
        save_png(fig, path)
    finally:
        plt.close(fig)
