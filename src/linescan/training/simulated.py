"""The regime-2 training frames, rendered in worlds drawn around the default one.

:func:`simulated_training_set` renders a :class:`~linescan.training.sets.TrainingSpec` chunk by
chunk: each chunk draws a world of its own (:func:`random_world`) and a camera of its own, and is
either still scenes of one of the spec's mixes (the ``large-test`` generator's scenes, with an
opponent robot placed in view in a share of them by :func:`opponents_in_view`, some of them in
front of the ball) or consecutive frames of the ``episodes`` protocol (robots playing and
sweeping). The seeds are far from every test set's.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from linescan.data.frames import FrameSet
from linescan.data.protocols import large_test
from linescan.data.scenes import render_frames
from linescan.play.episodes import EPISODE_SPEC, episodes
from linescan.training.sets import TRAINING, TrainingSpec, WorldVariation
from linescan.validation import as_count, as_seed
from linescan.world import (
    DEFAULT_WORLD,
    WorldSpec,
    camera_position,
    opponent_fits,
    points_ahead,
)

__all__ = ["opponents_in_view", "random_world", "simulated_training_set"]


#: Metres kept beyond touching when an opponent is placed, so the renderer's checks pass.
_SLACK = 1e-6


def _factor(rng: np.random.Generator, bounds: tuple[float, float]) -> float:
    return float(rng.uniform(*bounds))


def random_world(
    rng: np.random.Generator, variation: WorldVariation = TRAINING.variation
) -> WorldSpec:
    """A world drawn around the default one.

    Parameters
    ----------
    rng : numpy.random.Generator
        Every draw.
    variation : WorldVariation
        How far the world may stray (default the shipped set's, ``WorldVariation()``).

    Returns
    -------
    WorldSpec
    """
    w = DEFAULT_WORLD
    low, high = np.log(variation.illumination_decay)
    decay = float(np.exp(rng.uniform(low, high)))
    varied = replace(
        w,
        shading=replace(w.shading, illumination_decay=w.shading.illumination_decay * decay),
        sensor=replace(
            w.sensor,
            read_noise_std=w.sensor.read_noise_std * _factor(rng, variation.read_noise),
            gain_exponent=_factor(rng, variation.gain_exponent),
            fixed_pattern_std=w.sensor.fixed_pattern_std * _factor(rng, variation.fixed_pattern),
        ),
        ball=replace(
            w.ball,
            reflectance=min(1.0, w.ball.reflectance * _factor(rng, variation.ball_reflectance)),
            texture_std=w.ball.texture_std * _factor(rng, variation.texture),
        ),
        field=replace(
            w.field,
            wall_reflectance=min(
                1.0, w.field.wall_reflectance * _factor(rng, variation.wall_reflectance)
            ),
            goal_reflectance=w.field.goal_reflectance * _factor(rng, variation.goal_reflectance),
        ),
        robot=replace(
            w.robot,
            reflectance=w.robot.reflectance * _factor(rng, variation.robot_reflectance),
        ),
    )
    # Drawn only where a share is asked for: a set without one keeps its stream.
    if variation.default_share > 0 and rng.random() < variation.default_share:
        return w
    return varied


def _between(
    rng: np.random.Generator,
    pose: np.ndarray,
    ball_xy: np.ndarray,
    spec: TrainingSpec,
    world: WorldSpec,
) -> np.ndarray:
    """Points on or near the camera-to-ball line, short of the ball (NaN where there is none)."""
    cam = camera_position(pose, world)
    to_ball = ball_xy - cam
    depth = rng.uniform(*spec.occluding_depth, size=(pose.shape[0], 1))
    across = np.stack([-to_ball[:, 1], to_ball[:, 0]], axis=1)
    with np.errstate(invalid="ignore", divide="ignore"):
        across /= np.hypot(*across.T)[:, None]
    reach = spec.occluding_offset * (world.robot.radius + world.ball.radius)
    offset = rng.uniform(-reach, reach, size=(pose.shape[0], 1))
    return cam + depth * to_ball + offset * across


def opponents_in_view(
    rng: np.random.Generator,
    pose: np.ndarray,
    ball_xy: np.ndarray,
    spec: TrainingSpec,
    world: WorldSpec,
    occluding: float = 0.0,
) -> np.ndarray:
    """An opponent pose ahead of each camera, clear of the walls, the robot and the ball.

    A share ``occluding`` of the rows (those with a ball) is proposed between the camera and the
    ball (:attr:`TrainingSpec.occluding_depth`, ``occluding_offset``), the rest anywhere ahead.
    Rows that found no room in ``spec.opponent_rounds`` proposals stay NaN (no opponent).

    Parameters
    ----------
    rng : numpy.random.Generator
        Every draw.
    pose : numpy.ndarray, shape (N, 3)
        The robots carrying the cameras.
    ball_xy : numpy.ndarray, shape (N, 2)
        Their balls (NaN rows: no ball).
    spec : TrainingSpec
        Distance, bearing and proposals of the opponents (``opponent_*``, ``occluding_*``).
    world : WorldSpec
        The field, robots and camera.
    occluding : float
        Share of the rows with a ball whose opponent is proposed in front of it.

    Returns
    -------
    numpy.ndarray, shape (N, 3)
        Opponent poses (x, y, heading), NaN rows where none fitted.
    """
    n = pose.shape[0]
    out = np.full((n, 3), np.nan)
    # Drawn only where occluders are asked for, so that ``occluding=0`` keeps the same stream.
    hide = rng.random(n) < occluding if occluding > 0 else np.zeros(n, dtype=bool)
    hide &= np.isfinite(ball_xy[:, 0])
    todo = np.arange(n)
    reach = spec.opponent_bearing * world.camera.fov
    for _ in range(spec.opponent_rounds):
        if todo.size == 0:
            break
        xy = points_ahead(rng, pose[todo], spec.opponent_distance, reach, world)
        mine = hide[todo]
        if mine.any():
            xy[mine] = _between(rng, pose[todo[mine]], ball_xy[todo[mine]], spec, world)
        ok = opponent_fits(xy, pose[todo], ball_xy[todo], world, slack=_SLACK)
        heading = rng.uniform(-np.pi, np.pi, size=todo.size)
        out[todo[ok]] = np.column_stack([xy[ok], heading[ok]])
        todo = todo[~ok]
    return out


def _still_chunk(
    rng: np.random.Generator,
    chunk_seed: int,
    camera_seed: int,
    m: int,
    spec: TrainingSpec,
    world: WorldSpec,
) -> FrameSet:
    """``m`` still scenes of one of ``spec.mixes``, with opponents placed in view."""
    shares = np.array([share for share, _ in spec.mixes], dtype=float)
    # Drawn only where there is a choice, so that one mix keeps the stream of a set without any.
    pick = int(rng.choice(len(shares), p=shares / shares.sum())) if len(shares) > 1 else 0
    mix = spec.mixes[pick][1]
    scenes = large_test(chunk_seed, n=m, camera_seed=0, mix=mix, world=world)
    opponent = np.full((m, 3), np.nan)
    chosen = rng.random(m) < spec.opponents
    opponent[chosen] = opponents_in_view(
        rng, scenes.robot_pose[chosen], scenes.ball_xy[chosen], spec, world, spec.occluding
    )
    # The protocols' own renderer of scenes into a frame set, now with the opponents.
    return render_frames(
        scenes.robot_pose, scenes.ball_xy, scenes.turn_rate, rng, camera_seed, world, {}, opponent
    )


def simulated_training_set(
    n_frames: int | None = None, seed: int = 0, spec: TrainingSpec = TRAINING
) -> FrameSet:
    """Render the regime-2 training frames.

    Parameters
    ----------
    n_frames : int, optional
        Frames (default ``spec.n_frames``).
    seed : int
        Shifts every chunk's seed by ``seed · spec.seed_stride`` (seed 0: the shipped model's).
    spec : TrainingSpec
        The set (default the shipped model's, :data:`~linescan.training.sets.TRAINING`).

    Returns
    -------
    FrameSet
        Scanlines and labels (ROBOT where an opponent is seen), and the scene arrays.
    """
    n_frames = as_count(spec.n_frames if n_frames is None else n_frames, "n_frames", minimum=1)
    seed = as_seed(seed, "seed")
    parts = []
    for k, start in enumerate(range(0, n_frames, spec.chunk)):
        m = min(spec.chunk, n_frames - start)
        shift = seed * spec.seed_stride + k
        rng = np.random.default_rng(spec.first_seed + shift)
        world = random_world(rng, spec.variation)
        camera_seed = spec.camera_seed_base + shift
        # An episode chunk needs a whole episode; a shorter last chunk is still scenes.
        # Drawn only where episodes are asked for (the same stream as a set without them).
        whole = m >= EPISODE_SPEC.frames_per_episode
        if spec.episode_share > 0 and whole and rng.random() < spec.episode_share:
            part = episodes(
                spec.episode_seed_base + shift, n=m, camera_seed=camera_seed, world=world
            )
        else:
            part = _still_chunk(rng, spec.first_seed + shift, camera_seed, m, spec, world)
        parts.append(part)
    return FrameSet(
        scanlines=np.concatenate([part.scanlines for part in parts]),
        labels=np.concatenate([part.labels for part in parts]),
        robot_pose=np.concatenate([part.robot_pose for part in parts]),
        ball_xy=np.concatenate([part.ball_xy for part in parts]),
        turn_rate=np.concatenate([part.turn_rate for part in parts]),
        meta={"generator": "pixelnet-training", "seed": seed, "n_frames": n_frames},
    )
