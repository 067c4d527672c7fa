"""The match view: the field from above over the scanlines' waterfall, as a GIF (or an MP4).

Each picture shows the field (:func:`~linescan.figures.scene.draw_field`) with the robots, their
camera cones cast on the field, the ball and its trail, and under it, for each robot, the
scanlines up to that moment (time downwards, pixel across), each pixel tinted by the percept's
label and shaded by its grey level. Pictures are drawn with matplotlib (Agg) into RGB arrays;
Pillow writes the GIF, and ``imageio-ffmpeg`` the MP4 where it is installed.
"""

from __future__ import annotations

import importlib.util
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from linescan.errors import InputError
from linescan.figures.scene import (
    LABEL_COLOURS,
    ROBOT_COLOURS,
    draw_field,
    pyplot,
)
from linescan.files import atomic_path, atomic_write
from linescan.limits import LIMITS
from linescan.optics import pixel_angles
from linescan.representations.trace import MatchTrace
from linescan.validation import check_output
from linescan.world import DEFAULT_WORLD, WorldSpec, camera_position, trace

__all__ = [
    "VIDEO_SUFFIXES",
    "ViewSpec",
    "check_video_path",
    "count_pictures",
    "write_match_video",
]

#: File types the match view can be written as.
VIDEO_SUFFIXES = (".gif", ".mp4")


@dataclass(frozen=True)
class ViewSpec:
    """How the match view is drawn.

    Attributes
    ----------
    frame_period : float
        Simulated seconds between two pictures.
    playback : float
        Playback speed, × real time.
    trail : float
        Seconds of ball trail drawn.
    waterfall : float
        Seconds of scanlines shown in the waterfall.
    dpi : int
        Pixels per inch of the pictures (the figure is 6.4 × 7.2 in).
    """

    frame_period: float = 0.2
    playback: float = 2.0
    trail: float = 4.0
    waterfall: float = 10.0
    dpi: int = 80


def count_pictures(n_steps: int, period: float, view: ViewSpec | None = None) -> int:
    """Pictures the match view draws of ``n_steps`` control steps of ``period`` seconds."""
    every = max(1, round((view or ViewSpec()).frame_period / period))
    return -(-n_steps // every)


def longest_video(world: WorldSpec = DEFAULT_WORLD, view: ViewSpec | None = None) -> float:
    """The longest match, in seconds of match time, whose view fits in
    ``LIMITS.max_video_pictures`` pictures."""
    period = world.control.period
    every = max(1, round((view or ViewSpec()).frame_period / period))
    return LIMITS.max_video_pictures * every * period


def check_video_path(
    path: str | Path,
    option: str = "--out",
    *,
    duration: float | None = None,
    world: WorldSpec = DEFAULT_WORLD,
    inputs: Sequence[str | Path | None] = (),
) -> Path:
    """Check, before any work, that the match view of a run can be written to ``path``.

    Parameters
    ----------
    path : str or pathlib.Path
        The output file, as :func:`linescan.validation.check_output` checks it (the extension
        one of :data:`VIDEO_SUFFIXES`, the folder there, not one of ``inputs``).
    option : str
        The option that named it (``--out``, ``--video``), for the messages.
    duration : float, optional
        Seconds the run will last, when known: its pictures must be at most
        ``LIMITS.max_video_pictures`` (every one is held until the file is written).
    world : WorldSpec
        The world, for its control period.
    inputs : sequence of path or None
        Files the command reads.

    Raises
    ------
    InputError
        On a wrong path, ``.mp4`` without the ``imageio-ffmpeg`` package, or a duration of more
        pictures than the bound, naming ``option``.
    """
    path = check_output(path, option, VIDEO_SUFFIXES, inputs)
    _check_mp4(path, option)
    if duration is not None:
        period = world.control.period
        _check_pictures(count_pictures(max(1, round(duration / period)), period), option)
    return path


def _check_mp4(path: Path, option: str) -> None:
    if path.suffix.lower() == ".mp4" and importlib.util.find_spec("imageio_ffmpeg") is None:
        raise InputError(
            f"{option}: writing .mp4 needs the imageio-ffmpeg package (pip install"
            " imageio-ffmpeg); a .gif needs nothing more"
        )


def _check_pictures(pictures: int, option: str) -> None:
    most = LIMITS.max_video_pictures
    if pictures > most:
        seconds = most * ViewSpec().frame_period
        raise InputError(
            f"{option} would hold {pictures} pictures; at most {most} are drawn"
            f" (linescan.limits.LIMITS.max_video_pictures), {seconds:g} s of the match"
        )


def _waterfall_rgb(scanlines: np.ndarray, labels: np.ndarray) -> np.ndarray:
    """RGB of (T, n_pixels) scanlines: label colour shaded by grey level, shape (T, n, 3)."""
    from matplotlib.colors import to_rgb

    palette = np.array([to_rgb(c) for c in LABEL_COLOURS])
    # The goal's colour is black; lift it so that its grey levels still show.
    palette = 0.25 + 0.75 * palette
    grey = scanlines.astype(np.float64) / 255.0
    return np.clip(palette[labels] * (0.35 + 0.65 * grey[..., np.newaxis]), 0.0, 1.0)


def _pictures(match: MatchTrace, view: ViewSpec, world: WorldSpec):
    """Yield the view's pictures as RGB uint8 arrays of one shape."""
    plt = pyplot()
    n_steps, n_robots = match.robot_pose.shape[:2]
    period = float(np.median(np.diff(match.time))) if n_steps > 1 else 1.0
    every = max(1, round(view.frame_period / period))
    trail_steps = max(1, round(view.trail / period))
    fall_steps = max(1, round(view.waterfall / period))
    fig = plt.figure(figsize=(6.4, 7.2), dpi=view.dpi)
    grid = fig.add_gridspec(2, n_robots, height_ratios=[1.3, 1.0])
    field_ax = fig.add_subplot(grid[0, :])
    falls = [fig.add_subplot(grid[1, k]) for k in range(n_robots)]
    angles = pixel_angles(world.camera)
    # Cast every step's rays once: the cones show what each camera saw.
    poses = match.robot_pose.reshape(-1, 3)
    balls = np.repeat(match.ball_xy, n_robots, axis=0)
    others = match.robot_pose[:, ::-1].reshape(-1, 3) if n_robots == 2 else None
    hits = trace(poses, balls, others, world).distance.reshape(n_steps, n_robots, -1)
    rgb = [_waterfall_rgb(match.scanlines[:, k], match.labels[:, k]) for k in range(n_robots)]
    for step in range(0, n_steps, every):
        field_ax.clear()
        draw_field(field_ax, world)
        field_ax.set_xticks([])
        field_ax.set_yticks([])
        for k in range(n_robots):
            pose = match.robot_pose[step, k]
            cam = camera_position(pose, world)
            ends = cam + hits[step, k][:, np.newaxis] * np.column_stack(
                [np.cos(pose[2] + angles), np.sin(pose[2] + angles)]
            )
            field_ax.fill(*np.vstack([cam, ends]).T, color=ROBOT_COLOURS[k], alpha=0.2, lw=0)
            field_ax.add_patch(
                plt.Circle(pose[:2], world.robot.radius, color=ROBOT_COLOURS[k], zorder=3)
            )
            tip = pose[:2] + world.robot.radius * np.array([np.cos(pose[2]), np.sin(pose[2])])
            field_ax.plot(*np.column_stack([pose[:2], tip]), color="white", lw=1.5, zorder=4)
        past = match.ball_xy[max(0, step - trail_steps) : step + 1]
        field_ax.plot(past[:, 0], past[:, 1], color="#f2e600", lw=1.0, alpha=0.7)
        field_ax.add_patch(
            plt.Circle(match.ball_xy[step], world.ball.radius, color="#f2e600", zorder=3)
        )
        goals = match.goals[step]
        doing = ", ".join(str(b) for b in match.behaviour[step])
        field_ax.set_title(
            f"t = {match.time[step]:5.1f} s   goals {goals[0]}:{goals[1]}   {doing}", fontsize=10
        )
        start = max(0, step + 1 - fall_steps)
        for k, ax in enumerate(falls):
            ax.clear()
            ax.imshow(
                rgb[k][start : step + 1],
                aspect="auto",
                interpolation="nearest",
                # Each row spans one control period, so a single row still has a height.
                extent=(
                    -0.5,
                    rgb[k].shape[1] - 0.5,
                    match.time[step] + 0.5 * period,
                    match.time[start] - 0.5 * period,
                ),
            )
            ax.set_xlabel("pixel")
            ax.set_ylabel("time (s)")
            ax.set_title(f"robot {k}: scanlines, tinted by the percept", fontsize=9)
        fig.tight_layout()
        fig.canvas.draw()
        yield np.asarray(fig.canvas.buffer_rgba())[..., :3].copy()
    plt.close(fig)


def write_match_video(
    match: MatchTrace,
    path: str | Path,
    view: ViewSpec | None = None,
    world: WorldSpec = DEFAULT_WORLD,
) -> int:
    """Draw the match view to ``path`` (``.gif`` with Pillow, ``.mp4`` with imageio-ffmpeg).

    Parameters
    ----------
    match : MatchTrace
        The recorded match (T ≥ 1 steps).
    path : str or Path
        Output file; written whole or not at all.
    view : ViewSpec, optional
        Picture rate, playback speed, trail and waterfall lengths.
    world : WorldSpec
        The world the match was played in.

    Returns
    -------
    int
        Pictures written.
    """
    path = Path(path)
    if path.suffix.lower() not in VIDEO_SUFFIXES:
        raise InputError(f"the match view must name a .gif or .mp4 file; got {path}")
    _check_mp4(path, str(path))
    view = view or ViewSpec()
    if len(match) == 0:
        raise InputError("the match has no steps to draw")
    period = float(np.median(np.diff(match.time))) if len(match) > 1 else 1.0
    _check_pictures(count_pictures(len(match), period, view), str(path))
    fps = view.playback / max(view.frame_period, 1e-9)
    if path.suffix.lower() == ".gif":
        from PIL import Image

        # Each picture quantised as it is drawn: a third of the memory of its RGB array.
        pictures = [
            Image.fromarray(f).quantize(colors=128, method=Image.Quantize.FASTOCTREE)
            for f in _pictures(match, view, world)
        ]
        with atomic_write(path, "wb") as handle:
            pictures[0].save(
                handle,
                format="GIF",
                save_all=True,
                append_images=pictures[1:],
                duration=round(1000.0 / fps),
                loop=0,
            )
        return len(pictures)
    frames = list(_pictures(match, view, world))
    _write_mp4(frames, path, fps)
    return len(frames)


def _write_mp4(frames: list[np.ndarray], path: Path, fps: float) -> None:
    import imageio_ffmpeg

    height, width = frames[0].shape[:2]
    # H.264 in yuv420p wants even sides.
    even = [f[: height - height % 2, : width - width % 2] for f in frames]
    # The encoder takes a name and reads the container from its extension.
    with atomic_path(path, suffix=".mp4") as tmp:
        writer = imageio_ffmpeg.write_frames(
            str(tmp), (even[0].shape[1], even[0].shape[0]), fps=fps, macro_block_size=1
        )
        try:
            writer.send(None)
            for frame in even:
                writer.send(np.ascontiguousarray(frame))
        finally:
            writer.close()
