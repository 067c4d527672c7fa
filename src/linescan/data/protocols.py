"""The paper's data sets, generated from a seed (``docs/data.md``).

* ``paper-train`` — 110 stationary frames: 10 wall–ball, 10 wall–goal, and 10 ball–goal frames
  in each of the 9 cells {near, middle, far} × {left, centre, right}.
* ``paper-test`` — 100 frames of the robot and ball moving or stationary: about 40 % while the
  robot turns (motion blur), 25 % with no ball in view, some with the ball cut by the image
  border or in front of the goal mouth.
* ``large-test`` — the ``paper-test`` mix with 10,000 frames.
* ``opponent-test`` — the ``large-test`` mix with an opponent robot ahead of the camera in half
  of the frames (:data:`OPPONENT_TEST_MIX`).

Any test set can carry opponents (``PaperTestMix.opponents``). They are placed from a stream of
their own, so a set with opponents has the same robot poses, balls and turn rates as the set of
the same seed without them, and a mix without opponents draws exactly what it drew before the
option existed.

Scenes are drawn by rejection (:mod:`linescan.data.scenes`): candidate poses and ball positions
are proposed in vectorised batches, traced (geometry only, which is cheap), and kept when what
the camera sees is what the scene's cell asks for. Every draw comes from one
:class:`numpy.random.Generator` seeded by ``seed``, so the same seed gives the same bytes.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import asdict, dataclass

import numpy as np

from linescan.data.frames import FrameSet
from linescan.data.scenes import (
    Acceptor,
    Proposer,
    SceneCandidates,
    balls_elsewhere,
    draw_scenes,
    face_a_goal,
    place_opponents,
    render_frames,
    split_counts,
)
from linescan.errors import InputError
from linescan.labels import POSITION_WORDS, DistanceClass, Label, Third, distance_class
from linescan.validation import (
    POSITIVE,
    Interval,
    Number,
    as_count,
    as_number,
    as_seed,
    check_fields,
    checked,
)
from linescan.world import DEFAULT_WORLD, WorldSpec, points_ahead, sample_robot_poses

__all__ = [
    "DEFAULT_MIXES",
    "OPPONENT_STREAM",
    "OPPONENT_TEST_MIX",
    "PAPER_TEST_MIX",
    "PAPER_TRAIN_SPEC",
    "PROTOCOLS",
    "PaperTestMix",
    "PaperTrainSpec",
    "large_test",
    "opponent_test",
    "paper_test",
    "paper_train",
]


#: What a share of a test set's frames may be.
FRACTION = Number(0.0, 1.0, meaning="a fraction")


@dataclass(frozen=True)
class PaperTrainSpec:
    """The make-up of ``paper-train`` (the paper's section IV.1).

    Attributes
    ----------
    n_wall_ball, n_wall_goal : int
        Frames with the ball but no goal in view, and with the goal but no ball.
    n_per_cell : int
        Ball–goal frames in each of the 9 distance × third cells.
    min_ball_distance, max_ball_distance : float
        Camera-to-ball-centre distances proposed (metres); the near class starts at the min and
        the far class runs up to the max, so ``0 < min < 0.15`` and ``max > 0.40`` (the class
        boundaries of :data:`~linescan.labels.POSITION_WORDS`).

    Raises
    ------
    InputError
        On a count that is not an int ≥ 0, no frames at all, or distances that leave a
        distance class empty.
    """

    n_wall_ball: int = 10
    n_wall_goal: int = 10
    n_per_cell: int = 10
    min_ball_distance: float = 0.05
    max_ball_distance: float = 0.80

    def __post_init__(self) -> None:
        total = sum(as_count(getattr(self, k), k) for k in ("n_wall_ball", "n_wall_goal"))
        total += 9 * as_count(self.n_per_cell, "n_per_cell")
        if total == 0:
            raise InputError("PaperTrainSpec asks for no frames at all")
        low = as_number(self.min_ball_distance, "min_ball_distance")
        high = as_number(self.max_ball_distance, "max_ball_distance")
        words = POSITION_WORDS
        if not 0.0 < low < words.near_below:
            raise InputError(
                f"min_ball_distance must lie in (0, {words.near_below:g}) m, where the near class"
                f" ends; got {low:g}"
            )
        if not high > words.far_from:
            raise InputError(
                f"max_ball_distance must exceed {words.far_from:g} m, where the far class starts;"
                f" got {high:g}"
            )


@dataclass(frozen=True)
class PaperTestMix:
    """The make-up of ``paper-test`` and ``large-test`` (the paper's section V).

    Fractions are of the set's frames, rounded to whole frames by largest remainder.

    Attributes
    ----------
    no_ball : float
        Frames with no ball in view (the ball elsewhere on the field).
    border : float
        Frames with the ball cut by the image border.
    goal_mouth : float
        Frames with the ball in front of the goal mouth, the goal seen on both sides of it.
    turning : float
        Frames taken while the robot turns (drawn independently of the scene kind).
    turn_rate : tuple of float
        Range of |ω| (rad/s) of a turning frame; the sign is drawn at random. At 4 rad/s the
        20 ms exposure smears the image over about 8 pixels.
    min_ball_distance, max_ball_distance : float
        Camera-to-ball-centre distances proposed for a ball in view (metres).
    opponents : float
        Frames with an opponent robot on the field (drawn independently of the scene kind).
        It stands ahead of the camera, where it is usually in view, and never changes what the
        frame's kind asks for (it does not hide the only ball of an in-view frame).
    opponent_distance : tuple of float
        Range of the camera-to-opponent-centre distance (metres).
    opponent_spread : float
        Half-angle of the opponent's bearing from the heading, in units of half the field of
        view: 1 keeps its centre in the image, more lets some stand at or past the border.

    Raises
    ------
    InputError
        On a fraction outside [0, 1], kind fractions summing to more than 1, a turn-rate range
        that is not ``0 < low ≤ high``, ball or opponent distances that are not
        ``0 < min < max``, or an opponent spread that is not a positive number.
    """

    no_ball: float = checked(0.25, FRACTION)
    border: float = checked(0.10, FRACTION)
    goal_mouth: float = checked(0.15, FRACTION)
    turning: float = checked(0.40, FRACTION)
    turn_rate: tuple[float, float] = checked((0.5, 4.0), Interval(0.0, above=True))
    min_ball_distance: float = checked(0.05, POSITIVE)
    max_ball_distance: float = checked(0.90, POSITIVE)
    opponents: float = checked(0.0, FRACTION)
    opponent_distance: tuple[float, float] = checked(
        (0.10, 0.60), Interval(0.0, above=True, strict=True)
    )
    opponent_spread: float = checked(1.25, POSITIVE)

    def __post_init__(self) -> None:
        check_fields(self)
        share = self.no_ball + self.border + self.goal_mouth
        if share > 1.0 + 1e-9:
            raise InputError(
                f"no_ball + border + goal_mouth must be at most 1 (the rest is in-view);"
                f" got {share:g}"
            )
        near, far = self.min_ball_distance, self.max_ball_distance
        if not near < far:
            raise InputError(
                f"ball distances must be 0 < min_ball_distance < max_ball_distance; got"
                f" {near:g}, {far:g}"
            )
        for name in ("turn_rate", "opponent_distance"):
            object.__setattr__(self, name, tuple(float(v) for v in getattr(self, name)))


PAPER_TRAIN_SPEC = PaperTrainSpec()
PAPER_TEST_MIX = PaperTestMix()
#: ``opponent-test``: the large-test mix with an opponent in half of the frames.
OPPONENT_TEST_MIX = PaperTestMix(opponents=0.5)

#: Opponents of a set of seed s are drawn from ``SeedSequence(s, spawn_key=(OPPONENT_STREAM,))``,
#: apart from the scene stream, so that adding them leaves every other draw as it was.
OPPONENT_STREAM = 0x4F505030

#: Protocol fields left out of ``meta`` while the set has no opponents, so that a set made
#: without them keeps the bytes it had before the option existed.
_OPPONENT_FIELDS = ("opponents", "opponent_distance", "opponent_spread")


def camera_text(world: WorldSpec) -> str:
    """How ``meta["camera"]`` names the world's camera, e.g. ``"K213 (64 px, 36 deg, 256 grey
    levels), linescan.world"`` (the text sets made before other cameras carried)."""
    line = world.camera.line
    degrees = round(math.degrees(line.fov), 1)
    return (
        f"{line.name.upper()} ({line.n_pixels} px, {degrees:g} deg, {line.grey_levels} grey"
        " levels), linescan.world"
    )


def _meta(
    name: str, seed: int, camera_seed: int, categories: list[str], spec: object, world: WorldSpec
) -> dict:
    from linescan import __version__

    protocol = asdict(spec)
    if not protocol.get("opponents"):
        for key in _OPPONENT_FIELDS:
            protocol.pop(key, None)
    return {
        "generator": name,
        "seed": seed,
        "camera_seed": camera_seed,
        "camera": camera_text(world),
        "version": __version__,
        "protocol": protocol,
        "categories": categories,
    }


def _no_ball_in_view(c: SceneCandidates) -> np.ndarray:
    return ~c.ball_seen


def _robots(r: np.random.Generator, m: int, w: WorldSpec, facing_goal: bool) -> np.ndarray:
    """``m`` robot poses anywhere on the field, turned to face a goal when ``facing_goal``."""
    pose = sample_robot_poses(m, r, world=w)
    return face_a_goal(r, pose, w) if facing_goal else pose


def _ball_ahead(
    distances: tuple[float, float], half_angle: float, *, facing_goal: bool = False
) -> Proposer:
    """Robots (:func:`_robots`) with a ball ahead of each camera (:func:`points_ahead`)."""

    def propose(r: np.random.Generator, m: int, w: WorldSpec) -> tuple[np.ndarray, ...]:
        pose = _robots(r, m, w, facing_goal)
        return pose, points_ahead(r, pose, distances, half_angle, w)

    return propose


def _ball_elsewhere(*, facing_goal: bool = False) -> Proposer:
    """Robots (:func:`_robots`) with a ball out of each one's view (:func:`balls_elsewhere`)."""

    def propose(r: np.random.Generator, m: int, w: WorldSpec) -> tuple[np.ndarray, ...]:
        pose = _robots(r, m, w, facing_goal)
        return pose, balls_elsewhere(r, pose, w)

    return propose


def _train_kinds(
    spec: PaperTrainSpec, world: WorldSpec
) -> list[tuple[str, int, Proposer, Acceptor]]:
    """paper-train's kinds of frame, in order: (name, count, how to propose, what to accept).

    Wall-ball, wall-goal, then the 9 ball-goal cells (near-left, near-centre, ..., far-right).
    """
    half_fov = world.camera.fov / 2.0
    ball_in_view = _ball_ahead((spec.min_ball_distance, spec.max_ball_distance), half_fov)
    goal_no_ball = _ball_elsewhere(facing_goal=True)

    kinds: list[tuple[str, int, Proposer, Acceptor]] = [
        ("wall-ball", spec.n_wall_ball, ball_in_view, lambda c: c.ball_seen & ~c.goal_seen),
        ("wall-goal", spec.n_wall_goal, goal_no_ball, lambda c: c.goal_seen & ~c.ball_seen),
    ]
    words = POSITION_WORDS
    bounds = {
        DistanceClass.NEAR: (spec.min_ball_distance, words.near_below),
        DistanceClass.MIDDLE: (words.near_below, words.far_from),
        DistanceClass.FAR: (words.far_from, spec.max_ball_distance),
    }
    for dist in (DistanceClass.NEAR, DistanceClass.MIDDLE, DistanceClass.FAR):
        ball_before_goal = _ball_ahead(bounds[dist], half_fov, facing_goal=True)
        for third in (Third.LEFT, Third.CENTRE, Third.RIGHT):

            def in_cell(
                c: SceneCandidates, _d: DistanceClass = dist, _t: Third = third
            ) -> np.ndarray:
                return (
                    c.ball_seen
                    & c.goal_seen
                    & (distance_class(c.ball_distance) == _d)
                    & (c.third == _t)
                )

            name = f"{dist.name.lower()}-{third.name.lower()}"
            kinds.append((name, spec.n_per_cell, ball_before_goal, in_cell))

    return kinds


def paper_train(
    seed: int = 0,
    *,
    camera_seed: int = 0,
    spec: PaperTrainSpec = PAPER_TRAIN_SPEC,
    world: WorldSpec = DEFAULT_WORLD,
) -> FrameSet:
    """The paper's training set: 110 stationary frames.

    Parameters
    ----------
    seed : int
        Seeds every draw (scenes, ball texture, read noise); the same seed gives the same bytes.
    camera_seed : int
        The camera's fixed-pattern noise (the same camera for training and testing by default).
    spec : PaperTrainSpec
        How many frames of each kind.
    world : WorldSpec
        The field and camera.

    Returns
    -------
    FrameSet
        Frames in the order wall–ball, wall–goal, then the 9 cells (near-left, near-centre, …,
        far-right); ``meta["categories"]`` names each frame's cell.
    """
    seed = as_seed(seed, "seed")
    camera_seed = as_seed(camera_seed, "camera_seed")
    rng = np.random.default_rng(seed)
    pose, ball_xy, categories = _draw_kinds(rng, _train_kinds(spec, world), world)
    meta = _meta("paper-train", seed, camera_seed, categories, spec, world)
    return render_frames(pose, ball_xy, np.zeros(len(pose)), rng, camera_seed, world, meta)


def _draw_kinds(
    rng: np.random.Generator, kinds: list[tuple[str, int, Proposer, Acceptor]], world: WorldSpec
) -> tuple[np.ndarray, np.ndarray, list[str]]:
    """Scenes of each kind in turn: poses, balls and each frame's kind, in the kinds' order."""
    poses, balls, categories = [], [], []
    for name, count, propose, accept in kinds:
        pose, ball_xy = draw_scenes(rng, count, propose, accept, world, name)
        poses.append(pose)
        balls.append(ball_xy)
        categories += [name] * count
    return np.concatenate(poses), np.concatenate(balls), categories


def _test_kinds(mix: PaperTestMix, world: WorldSpec) -> list[tuple[str, Proposer, Acceptor]]:
    """The test sets' kinds of frame, in order: (name, how to propose, what to accept)."""
    half_fov = world.camera.fov / 2.0
    d_range = (mix.min_ball_distance, mix.max_ball_distance)
    in_view = _ball_ahead(d_range, half_fov)
    at_border = _ball_ahead(d_range, half_fov * 1.3)
    nothing = _ball_elsewhere()

    def before_goal(r: np.random.Generator, m: int, w: WorldSpec) -> tuple[np.ndarray, ...]:
        pose = _robots(r, m, w, facing_goal=True)
        side = np.sign(np.cos(pose[:, 2]))
        gx = side * (w.field.half_length - r.uniform(w.ball.radius, 0.12, size=m))
        gy = r.uniform(-1, 1, size=m) * w.field.goal_half_width
        return pose, np.stack([gx, gy], axis=1)

    def cut(c: SceneCandidates) -> np.ndarray:
        last_pixel = c.labels.shape[1] - 1
        return c.ball_seen & ((c.ball_extent[:, 0] == 0) | (c.ball_extent[:, 1] == last_pixel))

    def goal_both_sides(c: SceneCandidates) -> np.ndarray:
        goal = c.labels == Label.GOAL
        first, last = c.ball_extent[:, 0], c.ball_extent[:, 1]
        cols = np.arange(goal.shape[1])
        left = (goal & (cols < first[:, None])).any(axis=1)
        right = (goal & (cols > last[:, None])).any(axis=1)
        return c.ball_seen & left & right

    return [
        ("in-view", in_view, lambda c: c.ball_seen),
        ("no-ball", nothing, _no_ball_in_view),
        ("border", at_border, cut),
        ("goal-mouth", before_goal, goal_both_sides),
    ]


def _test_opponents(
    seed: int,
    pose: np.ndarray,
    ball_xy: np.ndarray,
    categories: list[str],
    accept: dict[str, Acceptor],
    mix: PaperTestMix,
    world: WorldSpec,
) -> np.ndarray | None:
    """The mix's opponents (NaN rows for frames without one), drawn from the opponent stream
    of ``seed`` so that they leave every other draw as it was; None when the mix has none."""
    if mix.opponents == 0.0:
        return None
    stream = np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(OPPONENT_STREAM,)))
    return place_opponents(
        stream,
        pose,
        ball_xy,
        np.asarray(categories),
        accept,
        share=mix.opponents,
        distance=mix.opponent_distance,
        spread=mix.opponent_spread,
        world=world,
    )


def _test_set(
    name: str, n: int, seed: int, camera_seed: int, mix: PaperTestMix, world: WorldSpec
) -> FrameSet:
    seed = as_seed(seed, "seed")
    camera_seed = as_seed(camera_seed, "camera_seed")
    n = as_count(n, "the number of frames n", minimum=1)
    fastest = world.camera.max_blur_turn_rate
    if mix.turning > 0 and mix.turn_rate[1] > fastest:
        raise InputError(
            f"mix.turn_rate reaches {mix.turn_rate[1]:g} rad/s, faster than the camera's"
            f" max_blur_turn_rate ({fastest:g} rad/s)"
        )
    rng = np.random.default_rng(seed)
    special = {"no-ball": mix.no_ball, "border": mix.border, "goal-mouth": mix.goal_mouth}
    counts = split_counts(n, {"in-view": 1.0 - sum(special.values()), **special})
    kinds = _test_kinds(mix, world)
    drawn = _draw_kinds(
        rng, [(k, counts[k], propose, accept) for k, propose, accept in kinds], world
    )
    order = rng.permutation(n)
    pose, ball_xy = drawn[0][order], drawn[1][order]
    categories = [drawn[2][i] for i in order]
    turning = np.zeros(n, dtype=bool)
    turning[rng.choice(n, size=round(mix.turning * n), replace=False)] = True
    speed = rng.uniform(*mix.turn_rate, size=n) * rng.choice([-1.0, 1.0], size=n)
    turn_rate = np.where(turning, speed, 0.0)
    accept_kind = {kind: accept for kind, _, accept in kinds}
    opponent = _test_opponents(seed, pose, ball_xy, categories, accept_kind, mix, world)
    meta = _meta(name, seed, camera_seed, categories, mix, world)
    return render_frames(pose, ball_xy, turn_rate, rng, camera_seed, world, meta, opponent)


def paper_test(
    seed: int = 0,
    *,
    n: int = 100,
    camera_seed: int = 0,
    mix: PaperTestMix = PAPER_TEST_MIX,
    world: WorldSpec = DEFAULT_WORLD,
) -> FrameSet:
    """The paper's test set: 100 frames of moving and stationary scenes.

    Parameters
    ----------
    seed : int
        Seeds every draw; the same seed gives the same bytes.
    n : int
        Number of frames.
    camera_seed : int
        The camera's fixed-pattern noise.
    mix : PaperTestMix
        The make-up of the set.
    world : WorldSpec
        The field and camera.

    Returns
    -------
    FrameSet
        Frames in random order; ``meta["categories"]`` names each frame's kind (``in-view``,
        ``no-ball``, ``border``, ``goal-mouth``); ``turn_rate`` is non-zero for turning frames.
    """
    return _test_set("paper-test", n, seed, camera_seed, mix, world)


def large_test(
    seed: int = 0,
    *,
    n: int = 10_000,
    camera_seed: int = 0,
    mix: PaperTestMix = PAPER_TEST_MIX,
    world: WorldSpec = DEFAULT_WORLD,
) -> FrameSet:
    """The ``paper-test`` mix with 10,000 frames, for figures with tight intervals.

    Parameters are those of :func:`paper_test`.
    """
    return _test_set("large-test", n, seed, camera_seed, mix, world)


def opponent_test(
    seed: int = 0,
    *,
    n: int = 10_000,
    camera_seed: int = 0,
    mix: PaperTestMix = OPPONENT_TEST_MIX,
    world: WorldSpec = DEFAULT_WORLD,
) -> FrameSet:
    """The ``large-test`` mix with an opponent robot ahead of the camera in half of the frames.

    Its robot poses, balls and turn rates are those of ``large_test(seed, n=n)``: only the
    opponents (and the noise they shift) differ, so that a method's figures on the two sets
    say what the opponent costs. Parameters are those of :func:`paper_test`;
    ``opponent_pose`` holds NaN rows for frames without an opponent.
    """
    return _test_set("opponent-test", n, seed, camera_seed, mix, world)


#: The still-frame protocols (as on the command line) and their generators; the ``episodes``
#: sequences are played, not drawn (:mod:`linescan.play.episodes`), and
#: :mod:`linescan.play.datasets` names every data set.
PROTOCOLS: dict[str, Callable[..., FrameSet]] = {
    "paper-train": paper_train,
    "paper-test": paper_test,
    "large-test": large_test,
    "opponent-test": opponent_test,
}

#: The mix each test protocol uses by default.
DEFAULT_MIXES = {
    "paper-test": PAPER_TEST_MIX,
    "large-test": PAPER_TEST_MIX,
    "opponent-test": OPPONENT_TEST_MIX,
}
