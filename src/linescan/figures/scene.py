"""The paper's Figures 3 and 4: a scene from above over its scanline, and the scanline as text.

The field, robot and camera-cone drawing is split into pieces (:func:`draw_field`,
:func:`draw_robot`, :func:`draw_rays`) that the match view (:mod:`linescan.figures.match`) reuses;
:func:`pyplot` and :func:`save_png` are how every figure module gets matplotlib and writes a PNG.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from linescan.files import atomic_write
from linescan.labels import LETTERS, Label, distance_class, image_third, labels_to_letters
from linescan.optics import pixel_angles
from linescan.paper import FIGURE_6_7
from linescan.world import DEFAULT_WORLD, Rendering, WorldSpec, camera_position

__all__ = [
    "LABEL_COLOURS",
    "PAPER_THRESHOLDS",
    "ROBOT_COLOURS",
    "draw_ball",
    "draw_field",
    "draw_figure",
    "draw_rays",
    "draw_robot",
    "format_rendering",
    "pyplot",
    "save_png",
    "summarise_rendering",
]

#: Grey levels per printed row.
ROW_LENGTH = 16

#: Plot colour of each label (wall, ball, goal, robot).
LABEL_COLOURS = ("#9a9a9a", "#f2c200", "#000000", "#7b3fa0")

#: Body colours of the camera robot and its opponent.
ROBOT_COLOURS = ("#2060c0", LABEL_COLOURS[Label.ROBOT])

#: The paper's thresholds on normalised grey level (Figure 6), drawn on the scanline plot.
PAPER_THRESHOLDS = (FIGURE_6_7.threshold1, FIGURE_6_7.threshold2)


def format_rendering(out: Rendering, frame: int = 0) -> str:
    """Figure 4 as text: the letters, the grey levels in rows of 16, and a one-line summary."""
    letters = labels_to_letters(out.labels[frame])[0]
    values = out.scanlines[frame]
    pixels = range(len(values))
    lines = [
        "pixel   " + "".join(str(i // 10) if i % 10 == 0 else " " for i in pixels),
        "        " + "".join(str(i % 10) for i in pixels),
        f"labels  {letters}",
    ]
    lines.append("grey levels (0-255):")
    for start in range(0, len(values), ROW_LENGTH):
        row = values[start : start + ROW_LENGTH]
        lines.append(f"  {start:2d}-{start + len(row) - 1:2d}: " + " ".join(f"{v:3d}" for v in row))
    lines.append(summarise_rendering(out, frame))
    return "\n".join(lines)


def _extent_text(extent: np.ndarray) -> str:
    return "not seen" if extent[0] < 0 else f"pixels {extent[0]}-{extent[1]}"


def summarise_rendering(out: Rendering, frame: int) -> str:
    x, y, theta = out.robot_pose[frame]
    parts = [f"pose ({x:.3f}, {y:.3f}, {theta:.3f} rad)"]
    bx, by = out.ball_xy[frame]
    dist = out.ball_distance[frame]
    if np.isnan(bx):
        parts.append("no ball")
    elif np.isnan(dist):
        parts.append(f"ball ({bx:.3f}, {by:.3f}) not seen")
    else:
        extent = out.ball_extent[frame]
        words_distance = ("near", "middle", "far")[int(distance_class(dist))]
        words_third = ("left", "centre", "right")[int(image_third(extent.sum() / 2.0))]
        parts.append(
            f"ball ({bx:.3f}, {by:.3f}) at {dist:.3f} m ({words_distance}),"
            f" {_extent_text(extent)} ({words_third})"
        )
    parts.append(f"goal {_extent_text(out.goal_extent[frame])}")
    parts.append(f"turn rate {out.turn_rate[frame]:g} rad/s")
    parts.append(f"gain {out.gain[frame]:.3f}")
    parts.append("noiseless" if out.noiseless else f"seed {out.seed}")
    return "; ".join(parts)


def pyplot():
    """matplotlib's pyplot on the Agg backend (files only, no display)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt


def save_png(fig, path: str | Path, dpi: int = 110) -> None:
    """Write a matplotlib figure to ``path`` as a PNG, whole or not at all.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        The figure (left open: the caller closes it).
    path : str or pathlib.Path
        The file; a temporary file beside it replaces it only once the PNG is written.
    dpi : int
        Resolution (every PNG of linescan is drawn at 110).
    """
    with atomic_write(path) as handle:
        fig.savefig(handle, dpi=dpi, format="png")


def draw_field(ax, world: WorldSpec = DEFAULT_WORLD) -> None:
    """The field from above on ``ax``: green octagon, grey walls, black goal boxes, in metres."""
    from matplotlib.patches import Polygon, Rectangle

    fld = world.field
    hl, hw, cut = fld.half_length, fld.half_width, fld.corner_cut
    octagon = [
        (-hl + cut, -hw), (hl - cut, -hw), (hl, -hw + cut), (hl, hw - cut),
        (hl - cut, hw), (-hl + cut, hw), (-hl, hw - cut), (-hl, -hw + cut),
    ]  # fmt: skip
    ax.add_patch(Polygon(octagon, closed=True, facecolor="#3d8b3d", edgecolor="#c8c8c8", lw=4))
    for side in (-1.0, 1.0):
        x0 = hl if side > 0 else -hl - fld.goal_depth
        ax.add_patch(
            Rectangle((x0, -fld.goal_half_width), fld.goal_depth, fld.goal_width, color="black")
        )
    ax.set_xlim(-hl - fld.goal_depth - 0.02, hl + fld.goal_depth + 0.02)
    ax.set_ylim(-hw - 0.02, hw + 0.02)
    ax.set_aspect("equal")


def draw_rays(
    ax,
    pose: np.ndarray,
    distance: np.ndarray,
    labels: np.ndarray | None,
    world: WorldSpec = DEFAULT_WORLD,
) -> None:
    """The camera cone of a robot at ``pose`` (3,) whose rays end at ``distance`` (n_pixels,).

    With ``labels`` (n_pixels,) the rays' hit points are drawn in each label's colour.
    """
    from matplotlib.patches import Polygon

    cam = camera_position(pose, world)
    angles = pose[2] + pixel_angles(world.camera)
    hits = cam + distance[:, np.newaxis] * np.column_stack([np.cos(angles), np.sin(angles)])
    ax.add_patch(Polygon(np.vstack([cam, hits]), closed=True, color="white", alpha=0.25, lw=0))
    for edge in (hits[0], hits[-1]):
        ax.plot([cam[0], edge[0]], [cam[1], edge[1]], color="white", lw=0.8)
    if labels is not None:
        colours = np.array(LABEL_COLOURS)[labels]
        ax.scatter(hits[:, 0], hits[:, 1], c=colours, s=9, zorder=4, edgecolors="white", lw=0.3)


def draw_robot(ax, pose: np.ndarray, colour: str, world: WorldSpec = DEFAULT_WORLD) -> None:
    """A robot body at ``pose`` (x, y, θ) with a white tick along its heading; NaN draws nothing."""
    from matplotlib.patches import Circle

    if not np.isfinite(pose[0]):
        return
    ax.add_patch(Circle(pose[:2], world.robot.radius, color=colour, zorder=3))
    tip = pose[:2] + world.robot.radius * np.array([np.cos(pose[2]), np.sin(pose[2])])
    ax.plot([pose[0], tip[0]], [pose[1], tip[1]], color="white", lw=1.5, zorder=4)


def draw_ball(ax, ball_xy: np.ndarray, world: WorldSpec = DEFAULT_WORLD) -> None:
    """The ball at ``ball_xy`` (2,); NaN draws nothing."""
    from matplotlib.patches import Circle

    if np.isfinite(ball_xy[0]):
        ax.add_patch(Circle(ball_xy, world.ball.radius, color="#f2e600", zorder=3))


def draw_figure(
    out: Rendering, path: str | Path, frame: int = 0, world: WorldSpec = DEFAULT_WORLD
) -> None:
    """Draw the field from above (Figure 3) over the scanline plot (Figure 4) into ``path``.

    Parameters
    ----------
    out : Rendering
        The rendered batch.
    path : str or Path
        Image file to write (its suffix picks the format, e.g. ``.png``).
    frame : int
        Which frame of the batch to draw.
    world : WorldSpec
        The world it was rendered in.
    """
    plt = pyplot()
    fig, (top, bottom) = plt.subplots(
        2, 1, figsize=(8.0, 9.0), gridspec_kw={"height_ratios": [1.25, 1.0]}
    )
    # Figure 3: the field from above.
    draw_field(top, world)
    pose = out.robot_pose[frame]
    draw_rays(top, pose, out.distance[frame], out.labels[frame], world)
    draw_ball(top, out.ball_xy[frame], world)
    for body, colour in zip((pose, out.opponent_pose[frame]), ROBOT_COLOURS, strict=True):
        draw_robot(top, body, colour, world)
    top.set_xlabel("x (m)")
    top.set_ylabel("y (m)")
    top.set_title(
        f"robot ({pose[0]:.2f}, {pose[1]:.2f}, {math.degrees(pose[2]):.0f}°),"
        f" camera cone {math.degrees(world.camera.fov):.0f}°"
    )

    # Figure 4: the scanline.
    pixels = np.arange(out.scanlines.shape[1])
    values = out.scanlines[frame]
    bottom.plot(pixels, values, color="#606060", lw=0.8, zorder=1)
    for label in Label:
        mask = out.labels[frame] == label
        if mask.any():
            bottom.scatter(
                pixels[mask],
                values[mask],
                s=22,
                color=LABEL_COLOURS[label],
                edgecolors="#404040",
                lw=0.4,
                zorder=2,
                label=f"{label.name.lower()} ({LETTERS[label]})",
            )
    for threshold in PAPER_THRESHOLDS:
        level = threshold * world.camera.max_level
        bottom.axhline(level, color="#b04040", ls="--", lw=0.7)
        bottom.text(64.5, level, f"{threshold}", va="center", fontsize=8, color="#b04040")
    letters = labels_to_letters(out.labels[frame])[0]
    for i, letter in enumerate(letters):
        bottom.text(i, 281, letter, ha="center", va="bottom", fontsize=7, family="monospace")
    bottom.set_xlim(-1, 64)
    bottom.set_ylim(0, 305)
    bottom.set_xlabel("pixel (0 = left)")
    bottom.set_ylabel("grey level")
    bottom.legend(loc="upper center", bbox_to_anchor=(0.5, 0.92), ncol=4, fontsize=8)
    bottom.set_title(summarise_rendering(out, frame).replace("; ", "\n", 1), fontsize=8)
    fig.tight_layout()
    save_png(fig, path)
    plt.close(fig)
