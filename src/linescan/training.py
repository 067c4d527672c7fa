"""Training the pixel network on simulated frames (regime 2), seeded and reproducible.

:func:`simulated_training_set` renders still scenes (the ``large-test`` mix, the same with turns
up to the robot's fastest, and near balls) and chunks of consecutive ``episodes`` frames (robots
playing and sweeping), from training seeds far from every test set's, in worlds that differ from
the default (illumination, reflectances, noise, exposure control, camera), with an opponent
robot in view in a share of the still frames, some of them in front of the ball.
:func:`train_pixelnet` fits :class:`~linescan.perception.pixelnet.PixelNetRecogniser` on them;
``linescan train`` calls it and writes the model the package ships.

This module sits above perception and the world (it needs both), as the benchmark does.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from linescan.data.frames import FrameSet
from linescan.data.protocols import PAPER_TEST_MIX, PaperTestMix, large_test
from linescan.data.scenes import render_frames
from linescan.perception.pixelnet import PixelNetRecogniser
from linescan.play.episodes import EPISODE_SPEC, episodes
from linescan.validation import as_count, as_seed
from linescan.world import (
    DEFAULT_WORLD,
    WorldSpec,
    camera_position,
    opponent_fits,
    points_ahead,
)

__all__ = [
    "DEFAULT_WORLD_TRAINING",
    "FAST_TURNS",
    "MOTION_TRAINING",
    "NEAR_BALLS",
    "PLAYING_TRAINING",
    "PRIOR_TRAINING",
    "SHIPPED_PARAMS",
    "TRAINING",
    "TRAINING_SETS",
    "TrainingSpec",
    "WorldVariation",
    "opponents_in_view",
    "random_world",
    "simulated_training_set",
    "train_pixelnet",
]


@dataclass(frozen=True)
class WorldVariation:
    """How far each training chunk's world strays from the default (factors, drawn uniformly).

    Attributes
    ----------
    illumination_decay : tuple of float
        Factor on the illumination decay length (log-uniform).
    read_noise : tuple of float
        Factor on the read noise.
    gain_exponent : tuple of float
        The exposure control's exponent itself (0: no adaptation).
    ball_reflectance, wall_reflectance, goal_reflectance, robot_reflectance : tuple of float
        Factors on the reflectances.
    texture : tuple of float
        Factor on the ball's texture.
    fixed_pattern : tuple of float
        Factor on the fixed-pattern noise; every chunk has a camera of its own.
    default_share : float
        Share of the chunks rendered in the default world itself (still with a camera of their
        own): a prior that is densest at the world the camera model describes, with tails wide
        enough to hold where it is wrong. The draws above are made for every chunk, so that the
        stream of the other chunks does not depend on this share.
    """

    illumination_decay: tuple[float, float] = (0.4, 2.5)
    read_noise: tuple[float, float] = (0.5, 3.0)
    gain_exponent: tuple[float, float] = (0.0, 0.8)
    ball_reflectance: tuple[float, float] = (0.8, 1.2)
    wall_reflectance: tuple[float, float] = (0.85, 1.05)
    goal_reflectance: tuple[float, float] = (0.6, 1.6)
    robot_reflectance: tuple[float, float] = (0.7, 1.4)
    texture: tuple[float, float] = (0.7, 1.3)
    fixed_pattern: tuple[float, float] = (0.5, 2.0)
    default_share: float = 0.0


#: The robot's fastest turn on the spot, rad/s (wheels at ± top speed): the training frames' blur
#: reaches it, where the test sets' turns stop at 4 rad/s.
_FASTEST_TURN = DEFAULT_WORLD.robot.max_turn_rate

#: The large-test scene mix with turns up to the robot's fastest, half of the frames turning.
FAST_TURNS = PaperTestMix(turning=0.5, turn_rate=(0.5, _FASTEST_TURN))
#: Near balls (up to 0.25 m: from about 10 pixels wide to filling the view), more of them cut by
#: the border or before a goal mouth, with the same fast turns.
NEAR_BALLS = PaperTestMix(
    no_ball=0.1,
    border=0.2,
    goal_mouth=0.2,
    turning=0.5,
    turn_rate=(0.5, _FASTEST_TURN),
    max_ball_distance=0.25,
)


@dataclass(frozen=True)
class TrainingSpec:
    """The regime-2 training set.

    Attributes
    ----------
    n_frames : int
        Frames rendered.
    chunk : int
        Frames per world (each chunk draws a world of its own).
    mixes : tuple of (float, PaperTestMix)
        The still-scene chunks' mixes and their shares; a chunk draws one.
    episode_share : float
        Share of chunks that are consecutive frames of the ``episodes`` protocol (robots playing
        and sweeping: pushed balls, balls against walls and in the goal mouth, turns up to the
        robot's fastest, a playing opponent) instead of still scenes.
    opponents : float
        Share of still-scene frames with an opponent robot placed in view.
    opponent_distance : tuple of float
        Camera-to-opponent distance of those, metres.
    opponent_bearing : float
        Their bearing from the heading is uniform within ± this many fields of view (more than
        half of one, so that some are cut by the image border).
    occluding : float
        Share of those opponents placed between the camera and the ball instead, so that they
        hide part of it (where the frame has a ball).
    occluding_depth : tuple of float
        Where on the camera-to-ball line such an opponent stands (a fraction of the ball's
        distance)...
    occluding_offset : float
        ... and how far off that line at most, in body-plus-ball radii (beyond 1 it hides
        nothing).
    opponent_rounds : int
        Proposals per frame before it is left without an opponent (no room in view).
    first_seed : int
        Chunk ``k`` of training seed ``s`` is drawn from seed ``first_seed + s · seed_stride + k``:
        apart from paper-train and paper-test (0–9 in the benchmark) and large-test (1000).
    camera_seed_base : int
        ... and takes camera ``camera_seed_base + s · seed_stride + k`` (test sets use camera 0).
    episode_seed_base : int
        An episode chunk ``k`` is ``episodes(episode_seed_base + s · seed_stride + k)``: apart
        from every ``episodes`` seed the benchmarks and tests use (100, 1000, 4242 and nearby).
    seed_stride : int
        Chunks a training seed may use before the next seed's.
    variation : WorldVariation
    """

    n_frames: int = 100_000
    chunk: int = 1_000
    mixes: tuple[tuple[float, PaperTestMix], ...] = ((1.0, PAPER_TEST_MIX),)
    episode_share: float = 0.0
    opponents: float = 0.3
    opponent_distance: tuple[float, float] = (0.08, 0.8)
    opponent_bearing: float = 0.6
    occluding: float = 0.0
    occluding_depth: tuple[float, float] = (0.2, 0.8)
    occluding_offset: float = 1.2
    opponent_rounds: int = 20
    first_seed: int = 1_000_000
    camera_seed_base: int = 1_000_000
    episode_seed_base: int = 3_000_000
    seed_stride: int = 10_000
    variation: WorldVariation = WorldVariation()


#: The regime-2 set the shipped model was trained on: the large-test mix in varied worlds, an
#: opponent in view in 30 % of the frames.
TRAINING = TrainingSpec()
#: The same scenes with every chunk in the default world (each still with a camera of its own):
#: the most accurate where the world is the one the camera model describes, and fragile where it
#: is not (``linescan train --set default-world``; measured in docs/pixelnet.md, not shipped).
DEFAULT_WORLD_TRAINING = replace(TRAINING, variation=WorldVariation(default_share=1.0))
#: Between the two: a quarter of the chunks in the default world, the rest varied (``linescan
#: train --set prior``; measured in docs/pixelnet.md, not shipped).
PRIOR_TRAINING = replace(TRAINING, variation=WorldVariation(default_share=0.25))
#: A set that covers more of what a playing robot sees: a third of the still scenes with turns up
#: to the robot's fastest, another third of near balls, a fifth of the chunks from ``episodes``,
#: opponents in 40 % of the still frames and nearer, 30 % of them in front of the ball
#: (``linescan train --set motion``; measured in docs/pixelnet.md, not shipped).
MOTION_TRAINING = replace(
    TRAINING,
    mixes=((0.4, PAPER_TEST_MIX), (0.3, FAST_TURNS), (0.3, NEAR_BALLS)),
    episode_share=0.2,
    opponents=0.4,
    opponent_distance=(0.06, 0.8),
    occluding=0.3,
)
#: What the shipped ``pixelnet-motion`` learnt from, with ``turn_input``: the motion set with half
#: of its chunks consecutive frames of ``episodes`` (robots playing and sweeping) instead of a
#: fifth, and 150,000 frames (``linescan train --set playing --turn-input``; docs/tracking.md).
PLAYING_TRAINING = replace(MOTION_TRAINING, n_frames=150_000, episode_share=0.5)
#: ``linescan train --set`` names.
TRAINING_SETS = {
    "shipped": TRAINING,
    "motion": MOTION_TRAINING,
    "playing": PLAYING_TRAINING,
    "default-world": DEFAULT_WORLD_TRAINING,
    "prior": PRIOR_TRAINING,
}

#: Hyper-parameters of the shipped model (regime 2).
SHIPPED_PARAMS: dict[str, object] = {
    "window": 5,
    "kernel": 3,
    "dilations": (1, 2, 4, 8, 16, 32),
    "channels": 24,
    "n_epochs": 12,
    "batch_size": 32,
    "learning_rate": 0.01,
    "copies": 1,
    "ball_weight": 1.0,
    "augment": "mirror",
    "seed": 0,
}


#: Metres kept beyond touching when an opponent is placed, so the renderer's checks pass.
_SLACK = 1e-6


def _factor(rng: np.random.Generator, bounds: tuple[float, float]) -> float:
    return float(rng.uniform(*bounds))


def random_world(
    rng: np.random.Generator, variation: WorldVariation = WorldVariation()
) -> WorldSpec:
    """A world drawn around the default one.

    Parameters
    ----------
    rng : numpy.random.Generator
    variation : WorldVariation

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
    rng: np.random.Generator, pose: np.ndarray, ball_xy: np.ndarray, spec: TrainingSpec, world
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
    Rows that found no room in ``rounds`` proposals stay NaN (no opponent).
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
    rng: np.random.Generator, chunk_seed: int, camera_seed: int, m: int, spec: TrainingSpec, world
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


def train_pixelnet(
    seed: int = 0,
    n_frames: int | None = None,
    spec: TrainingSpec = TRAINING,
    params: dict[str, object] | None = None,
    quiet: bool = False,
) -> PixelNetRecogniser:
    """Fit the regime-2 pixel network: the shipped model for seed 0 and the defaults.

    Parameters
    ----------
    seed : int
        Seeds the training set (:func:`simulated_training_set`) and the fit.
    n_frames : int, optional
        Training frames (default ``spec.n_frames``).
    spec : TrainingSpec
    params : dict, optional
        Hyper-parameters overriding :data:`SHIPPED_PARAMS`.
    quiet : bool
        No progress bar.

    Returns
    -------
    PixelNetRecogniser
        Fitted; the same arguments give the same bytes.
    """
    frames = simulated_training_set(n_frames, seed, spec)
    model = PixelNetRecogniser(**{**SHIPPED_PARAMS, "seed": seed, **(params or {})})
    x = frames.scanlines.astype(np.float64) / 255.0
    # A turn-input model learns from each frame's rate of turn (the simulator's, which the
    # encoders measure to within their slip).
    turn = frames.turn_rate if model.turn_input else None
    return model.fit_frames(x, frames.labels, quiet=quiet, turn_rate=turn)
