"""Situation trials: the same seeded ball-by-a-wall scenes played by every condition.

A trial puts one robot on the pitch with the ball lying still in a named situation
(:data:`SITUATION_KINDS`): against a side wall, in one of the four 45° corners, in the attacked
goal's mouth off its centre, or in the open. The robot stands anywhere else on the pitch,
facing anywhere; the player then plays on its own percepts through the control loop
(:class:`~linescan.control.loop.ControlLoop`) until the first goal of the trial, or ``cap``
seconds. The trial *scores* when that first goal is in the goal the robot attacks;
it is an *own goal* when the ball goes into the goal it defends. The same seed gives the same
scenes to every condition (paired trials). :mod:`linescan.evaluation.situations` plays the
conditions and prints the table.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from linescan.behaviour import DEFAULT_BEHAVIOUR, BehaviourConfig
from linescan.control.loop import ControlLoop, LoopHooks
from linescan.errors import InputError
from linescan.perception.base import Recogniser
from linescan.platform.simulated import SimulatedPlatform
from linescan.play.match import TRUTH, Condition, fitted_recogniser, perceiver_for, player_for
from linescan.play.recording import TraceRecorder
from linescan.representations.trace import MatchTrace
from linescan.validation import Interval, Number, as_count, as_seed, check_fields, checked
from linescan.world.config import DEFAULT_WORLD, WorldSpec
from linescan.world.geometry import field_contains

__all__ = [
    "DEFAULT_SITUATIONS",
    "SITUATION_KINDS",
    "SituationConfig",
    "SituationResults",
    "SituationScenes",
    "check_situation_kind",
    "play_situations",
    "situation_scenes",
]

#: The situations, in the order the table lists them.
SITUATION_KINDS = ("wall", "corner", "mouth", "open")


def check_situation_kind(kind: object, name: str = "kind") -> str:
    """``kind`` if it is one of :data:`SITUATION_KINDS`, else one clear InputError."""
    if not isinstance(kind, str) or kind not in SITUATION_KINDS:
        raise InputError(f"{name} must be one of {', '.join(SITUATION_KINDS)}; got {kind!r}")
    return kind


@dataclass(frozen=True)
class SituationConfig:
    """The scenes and clock of the situation trials.

    Attributes
    ----------
    cap : float
        Seconds a trial may take to score (20).
    wall_gap : tuple of float
        Range of the gap between the ball and the wall it lies against, metres.
    wall_x : float
        A ball against a side wall lies within ``±wall_x`` of the half-way line, metres.
    corner_slide : float
        A ball in a corner lies against the 45° corner wall, its contact point drawn within
        ``±corner_slide`` of that wall's middle, metres.
    mouth_depth : tuple of float
        Range of the ball centre's distance short of the attacked goal line, metres (a ball
        radius or more: the ball has not crossed it).
    mouth_y : tuple of float
        Range of ``|y|`` of a ball in the mouth (its side drawn), metres: off the centre, inside
        the posts.
    open_box : tuple of float
        Half length and half width of the central box an open ball lies in, metres.
    robot_clearance : float
        The robot stands at least this far from the ball's centre and its body at least
        ``wall_clearance`` from every wall.
    wall_clearance : float
        See ``robot_clearance``, metres.
    """

    cap: float = checked(20.0, Number(0.0, above=True))
    wall_gap: tuple[float, float] = checked((0.002, 0.01), Interval(0.0))
    wall_x: float = checked(0.35, Number(0.0))
    corner_slide: float = checked(0.01, Number(0.0))
    mouth_depth: tuple[float, float] = checked((0.034, 0.08), Interval(0.0))
    mouth_y: tuple[float, float] = checked((0.04, 0.11), Interval(0.0))
    open_box: tuple[float, float] = checked((0.35, 0.2), Interval(0.0, ordered=False))
    robot_clearance: float = checked(0.2, Number(0.0))
    wall_clearance: float = checked(0.01, Number(0.0))

    def __post_init__(self) -> None:
        check_fields(self)


DEFAULT_SITUATIONS = SituationConfig()


@dataclass(frozen=True)
class SituationScenes:
    """Seeded scenes: N of each kind asked for, kind after kind.

    Attributes
    ----------
    robot_pose : numpy.ndarray of float, shape (S, 1, 3)
        Field-frame ``(x, y, θ)`` of the robot (it attacks +x).
    ball_xy : numpy.ndarray of float, shape (S, 2)
    kind : numpy.ndarray of int, shape (S,)
        Index into :data:`SITUATION_KINDS`.
    """

    robot_pose: np.ndarray
    ball_xy: np.ndarray
    kind: np.ndarray


def _ball_positions(
    kind: str, n: int, rng: np.random.Generator, config: SituationConfig, world: WorldSpec
) -> np.ndarray:
    """Ball centres of ``n`` scenes of one kind: the sides and corners taken in turn."""
    fld, radius = world.field, world.ball.radius
    turn = np.arange(n)
    if kind == "wall":
        side = np.where(turn % 2 == 0, 1.0, -1.0)
        y = side * (fld.half_width - radius - rng.uniform(*config.wall_gap, n))
        return np.column_stack([rng.uniform(-config.wall_x, config.wall_x, n), y])
    if kind == "corner":
        sx = np.where(turn % 4 < 2, 1.0, -1.0)
        sy = np.where(turn % 2 == 0, 1.0, -1.0)
        cut = fld.corner_cut
        # The middle of the corner wall, then along it, then off it by a radius and a gap.
        along = rng.uniform(-config.corner_slide, config.corner_slide, n)
        x = fld.half_length - 0.5 * cut + along / np.sqrt(2.0)
        y = fld.half_width - 0.5 * cut - along / np.sqrt(2.0)
        off = (radius + rng.uniform(*config.wall_gap, n)) / np.sqrt(2.0)
        return np.column_stack([sx * (x - off), sy * (y - off)])
    if kind == "mouth":
        side = np.where(turn % 2 == 0, 1.0, -1.0)
        x = fld.half_length - rng.uniform(*config.mouth_depth, n)
        return np.column_stack([x, side * rng.uniform(*config.mouth_y, n)])
    half_length, half_width = config.open_box
    return rng.uniform((-half_length, -half_width), (half_length, half_width), size=(n, 2))


def _robot_poses(
    ball: np.ndarray, rng: np.random.Generator, config: SituationConfig, world: WorldSpec
) -> np.ndarray:
    """A pose per scene, drawn on the pitch clear of the walls and of the ball."""
    n, tries = ball.shape[0], 256
    fld = world.field
    xy = rng.uniform(
        (-fld.half_length, -fld.half_width), (fld.half_length, fld.half_width), size=(n, tries, 2)
    )
    fits = field_contains(xy, world.robot.radius + config.wall_clearance, world)
    fits &= np.linalg.norm(xy - ball[:, np.newaxis, :], axis=-1) >= config.robot_clearance
    if not fits.any(axis=1).all():
        raise InputError("no robot pose fits these situation scenes (robot_clearance too large)")
    pick = np.argmax(fits, axis=1)
    heading = rng.uniform(-np.pi, np.pi, n)
    return np.column_stack([xy[np.arange(n), pick], heading])


def situation_scenes(
    n_per_kind: int,
    seed: int,
    kinds: tuple[str, ...] = SITUATION_KINDS,
    config: SituationConfig = DEFAULT_SITUATIONS,
    world: WorldSpec = DEFAULT_WORLD,
) -> SituationScenes:
    """Draw ``n_per_kind`` scenes of each kind from ``seed`` (same seed, same scenes).

    Each kind draws from its own stream of the seed, so a kind's scenes do not depend on the
    other kinds asked for.

    Returns
    -------
    SituationScenes
    """
    n = as_count(n_per_kind, "n_per_kind", minimum=1)
    if not kinds:
        raise InputError("kinds must name at least one situation kind")
    streams = np.random.SeedSequence(as_seed(seed)).spawn(len(SITUATION_KINDS))
    poses, balls, codes = [], [], []
    for kind in kinds:
        code = SITUATION_KINDS.index(check_situation_kind(kind))
        rng = np.random.default_rng(streams[code])
        ball = _ball_positions(kind, n, rng, config, world)
        poses.append(_robot_poses(ball, rng, config, world))
        balls.append(ball)
        codes.append(np.full(n, code))
    return SituationScenes(
        robot_pose=np.concatenate(poses)[:, np.newaxis, :],
        ball_xy=np.concatenate(balls),
        kind=np.concatenate(codes),
    )


@dataclass(frozen=True, eq=False)
class SituationResults:
    """One condition's trials.

    Attributes
    ----------
    kind : numpy.ndarray of int, shape (S,)
        Index into :data:`SITUATION_KINDS`.
    scored : numpy.ndarray of bool, shape (S,)
        The trial's first goal, within the cap, is in the attacked goal.
    own_goal : numpy.ndarray of bool, shape (S,)
        The trial's first goal, within the cap, is in the goal the robot defends.
    time : numpy.ndarray of float, shape (S,)
        Seconds to that goal; NaN without one.
    """

    kind: np.ndarray
    scored: np.ndarray
    own_goal: np.ndarray
    time: np.ndarray


def play_situations(
    condition: Condition,
    scenes: SituationScenes,
    seed: int,
    *,
    recogniser: Recogniser | None = None,
    config: SituationConfig = DEFAULT_SITUATIONS,
    behaviour: BehaviourConfig = DEFAULT_BEHAVIOUR,
    trace: bool = False,
) -> tuple[SituationResults, MatchTrace | None]:
    """Play the scenes as one batch with the player of ``condition``.

    Parameters
    ----------
    condition : Condition
        The player and its method (``truth``: the true labels); no opponent.
    scenes : SituationScenes
        From :func:`situation_scenes`.
    seed : int
        The platform's seed (slip and sensor noise), shared by the conditions.
    recogniser : Recogniser, optional
        Fitted recogniser for the condition's method (default: fitted here; none for truth).
    config : SituationConfig
    behaviour : BehaviourConfig
        The player's tunables.
    trace : bool
        Also record scene 0 step by step for the match view (``linescan play --situation``).

    Returns
    -------
    SituationResults
    MatchTrace or None
        Scene 0's steps with ``trace``.
    """
    if not isinstance(condition, Condition) or condition.opponent:
        raise InputError("condition must be a Condition without an opponent")
    if not isinstance(scenes, SituationScenes):
        raise InputError(f"scenes must be SituationScenes; got {type(scenes).__name__}")
    if recogniser is None and condition.method != TRUTH:
        recogniser = fitted_recogniser(condition.method)
    n = scenes.kind.shape[0]
    platform = SimulatedPlatform(n, 1, seed=as_seed(seed))
    player = player_for(condition, platform, behaviour, None)
    observation = platform.place(scenes.robot_pose, scenes.ball_xy)
    cap_steps = max(1, round(config.cap / platform.description.control_period))
    side = np.zeros(n, dtype=np.int8)  # the first goal: +1 attacked, −1 defended
    at = np.full(n, np.nan)
    recorder = TraceRecorder(slice(0, 1)) if trace else None

    def before(loop: ControlLoop) -> bool:
        return bool((side != 0).all()) or loop.steps >= cap_steps

    def acted(loop: ControlLoop, now) -> None:
        if recorder is not None and side[0] == 0:
            recorder.add(platform, player, now.percept)

    def stepped(loop: ControlLoop, now) -> None:
        goal = platform.truth.scored
        first = (side == 0) & (goal != 0)
        side[first] = goal[first]
        at[first] = platform.truth.time

    hooks = LoopHooks(before=before, acted=acted, stepped=stepped)
    ControlLoop(platform, player, perceiver_for(recogniser, platform), hooks, observation).run()
    results = SituationResults(kind=scenes.kind.copy(), scored=side > 0, own_goal=side < 0, time=at)
    return results, None if recorder is None else recorder.trace()
