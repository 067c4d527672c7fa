"""One sequence over time: the true ball, the single-frame percepts and the tracked estimate."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from linescan.data.frames import FrameSet
from linescan.errors import InputError
from linescan.figures.scene import pyplot, save_png
from linescan.modeling.tracking import TrackedSequence
from linescan.representations.percept import Percept

__all__ = ["plot_sequence"]


def plot_sequence(
    frames: FrameSet,
    single: Percept,
    tracked: TrackedSequence,
    episode: int,
    path: str | Path,
    names: tuple[str, str] = ("single frame", "tracked"),
) -> None:
    """Draw one episode: ball pixel over time (truth, single-frame, tracked) and the turn rate.

    Parameters
    ----------
    frames : FrameSet
        A sequence with ``labels``-derived ``ball_extent``, ``time``, ``episode`` and
        ``turn_rate``.
    single : Percept
        The single-frame recogniser's percept of all frames.
    tracked : TrackedSequence
        The tracking recogniser's answer for the same frames.
    episode : int
        Which episode to draw.
    path : str or pathlib.Path
        PNG to write (whole or not at all).
    names : tuple of str
        Legend names of the single-frame and the tracked recogniser.

    Raises
    ------
    InputError
        On an episode the frames do not hold, or frames without the arrays it needs.
    """
    for name in ("ball_extent", "time", "episode", "turn_rate"):
        if getattr(frames, name) is None:
            raise InputError(f"the frames carry no {name}: cannot draw a sequence")
    rows = np.flatnonzero(frames.episode == episode)
    if rows.size == 0:
        known = np.unique(frames.episode)
        raise InputError(
            f"no episode {episode} in the frames (episodes {known.min()}..{known.max()})"
        )
    plt = pyplot()
    time = frames.time[rows] - frames.time[rows[0]]
    extent = frames.ball_extent[rows].astype(float)
    seen = extent[:, 0] >= 0
    fig, (ax, ax_turn) = plt.subplots(
        2, 1, figsize=(9.0, 5.6), sharex=True, gridspec_kw={"height_ratios": [3, 1]}
    )
    low = np.where(seen, extent[:, 0] - 0.5, np.nan)
    high = np.where(seen, extent[:, 1] + 0.5, np.nan)
    ax.fill_between(time, low, high, color="#f4a582", alpha=0.8, step="mid", label="true ball")
    ax.plot(
        time,
        single.ball_centre[rows],
        "x",
        color="#2166ac",
        markersize=5,
        label=f"{names[0]}: ball centre",
    )
    track = np.where(tracked.track_status[rows] > 0, tracked.track_centre[rows], np.nan)
    ax.plot(time, track, "-", color="#1b7837", linewidth=1.0, alpha=0.7, label="track (belief)")
    ax.plot(
        time,
        tracked.percept.ball_centre[rows],
        "o",
        markerfacecolor="none",
        color="#1b7837",
        markersize=6,
        label=f"{names[1]}: ball centre",
    )
    ax.axhspan(-0.5, 63.5, color="#eeeeee", zorder=-1)
    ax.set_ylim(90, -27)
    ax.set_ylabel("pixel (0 = left; grey: the image)")
    ax.legend(loc="upper right", fontsize=7, ncol=2)
    ax.set_title(f"episode {episode}: the ball in the image over time", fontsize=10)
    ax_turn.plot(time, frames.turn_rate[rows], color="#555555", linewidth=1.0)
    ax_turn.axhline(0.0, color="#999999", linewidth=0.5)
    ax_turn.set_ylabel("turn rate, rad/s")
    ax_turn.set_xlabel("time in the episode, s")
    fig.tight_layout()
    save_png(fig, path)
    plt.close(fig)
