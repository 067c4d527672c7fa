"""The regime-2 training sets of the pixel network: what the frames are made of.

:class:`TrainingSpec` says how many frames, in chunks of how many, of which scene mixes
(:class:`~linescan.data.protocols.PaperTestMix`: :data:`FAST_TURNS`, :data:`NEAR_BALLS` beside
the large-test mix), which share of ``episodes`` chunks, how many opponents in view and how
near, from which seeds; :class:`WorldVariation` how far each chunk's world strays from the
default. The named sets (:data:`TRAINING`, the shipped model's; :data:`MOTION_TRAINING`,
:data:`PLAYING_TRAINING`, :data:`DEFAULT_WORLD_TRAINING`, :data:`PRIOR_TRAINING`) are those of
``linescan train --set`` (:data:`TRAINING_SETS`). Definitions only: the frames are rendered by
:mod:`linescan.training.simulated`.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

from linescan.data.protocols import PAPER_TEST_MIX, PaperTestMix
from linescan.world import DEFAULT_WORLD

__all__ = [
    "DEFAULT_WORLD_TRAINING",
    "FAST_TURNS",
    "MOTION_TRAINING",
    "NEAR_BALLS",
    "PLAYING_TRAINING",
    "PRIOR_TRAINING",
    "TRAINING",
    "TRAINING_SETS",
    "TrainingSpec",
    "WorldVariation",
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
        How far each chunk's world strays from the default.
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
