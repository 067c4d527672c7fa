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

Scenes are drawn by rejection: candidate poses and ball positions are proposed in vectorised
batches, traced (geometry only, which is cheap), and kept when what the camera sees is what the
scene's cell asks for. Every draw comes from one :class:`numpy.random.Generator` seeded by
``seed``, so the same seed gives the same bytes.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import asdict, dataclass, replace

import numpy as np

from linescan.data.frames import FrameSet
from linescan.errors import InputError
from linescan.labels import (
    POSITION_WORDS,
    DistanceClass,
    Label,
    Third,
    distance_class,
    image_third,
    label_runs_extent,
)
from linescan.validation import as_count, as_number, as_seed
from linescan.world import (
    DEFAULT_WORLD,
    WorldSpec,
    camera_position,
    field_contains,
    opponent_fits,
    points_ahead,
    render,
    sample_ball_positions,
    sample_robot_poses,
    trace,
)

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

    no_ball: float = 0.25
    border: float = 0.10
    goal_mouth: float = 0.15
    turning: float = 0.40
    turn_rate: tuple[float, float] = (0.5, 4.0)
    min_ball_distance: float = 0.05
    max_ball_distance: float = 0.90
    opponents: float = 0.0
    opponent_distance: tuple[float, float] = (0.10, 0.60)
    opponent_spread: float = 1.25

    def __post_init__(self) -> None:
        kinds = ("no_ball", "border", "goal_mouth")
        for name in (*kinds, "turning", "opponents"):
            value = as_number(getattr(self, name), name)
            if not 0.0 <= value <= 1.0:
                raise InputError(f"{name} must be a fraction in [0, 1]; got {value:g}")
        share = sum(getattr(self, k) for k in kinds)
        if share > 1.0 + 1e-9:
            raise InputError(
                f"no_ball + border + goal_mouth must be at most 1 (the rest is in-view);"
                f" got {share:g}"
            )
        try:
            low, high = (as_number(v, "turn_rate") for v in self.turn_rate)
        except (TypeError, ValueError):
            raise InputError(
                f"turn_rate must be a (low, high) pair of rad/s; got {self.turn_rate!r}"
            ) from None
        if not 0.0 < low <= high:
            raise InputError(f"turn_rate must be 0 < low <= high rad/s; got {self.turn_rate!r}")
        object.__setattr__(self, "turn_rate", (low, high))
        near = as_number(self.min_ball_distance, "min_ball_distance")
        far = as_number(self.max_ball_distance, "max_ball_distance")
        if not 0.0 < near < far:
            raise InputError(
                f"ball distances must be 0 < min_ball_distance < max_ball_distance; got"
                f" {near:g}, {far:g}"
            )
        try:
            low, high = (as_number(v, "opponent_distance") for v in self.opponent_distance)
        except (TypeError, ValueError):
            raise InputError(
                f"opponent_distance must be a (min, max) pair of metres; got"
                f" {self.opponent_distance!r}"
            ) from None
        if not 0.0 < low < high:
            raise InputError(
                f"opponent_distance must be 0 < min < max metres; got {self.opponent_distance!r}"
            )
        object.__setattr__(self, "opponent_distance", (low, high))
        as_number(self.opponent_spread, "opponent_spread", minimum=0.0, strict=True)


PAPER_TRAIN_SPEC = PaperTrainSpec()
PAPER_TEST_MIX = PaperTestMix()
#: ``opponent-test``: the large-test mix with an opponent in half of the frames.
OPPONENT_TEST_MIX = PaperTestMix(opponents=0.5)

#: Opponents of a set of seed s are drawn from ``SeedSequence(s, spawn_key=(OPPONENT_STREAM,))``,
#: apart from the scene stream, so that adding them leaves every other draw as it was.
OPPONENT_STREAM = 0x4F505030

#: Bound on rejection rounds, far above what any cell needs (a few rounds).
_MAX_ROUNDS = 200
#: Rounds an opponent is proposed ahead of the camera before anywhere on the field will do.
_OPPONENT_AHEAD_ROUNDS = 20


@dataclass(frozen=True)
class _Candidates:
    """A batch of proposed scenes and what their camera sees (geometry only)."""

    pose: np.ndarray  # (M, 3)
    ball_xy: np.ndarray  # (M, 2)
    labels: np.ndarray  # (M, 64)
    ball_extent: np.ndarray  # (M, 2)
    ball_distance: np.ndarray  # (M,), NaN where unseen

    @property
    def ball_seen(self) -> np.ndarray:
        return self.ball_extent[:, 0] >= 0

    @property
    def goal_seen(self) -> np.ndarray:
        return (self.labels == Label.GOAL).any(axis=1)

    @property
    def third(self) -> np.ndarray:
        centre = np.where(self.ball_seen, self.ball_extent.sum(axis=1) / 2.0, np.nan)
        # The thirds of this camera's image: its width is the labels'.
        return image_third(centre, replace(POSITION_WORDS, n_pixels=self.labels.shape[1]))


Proposer = Callable[[np.random.Generator, int, WorldSpec], tuple[np.ndarray, np.ndarray]]
Acceptor = Callable[[_Candidates], np.ndarray]


def _legal_ball(pose: np.ndarray, ball_xy: np.ndarray, world: WorldSpec) -> np.ndarray:
    """Ball wholly on the playing area and clear of the robot."""
    on_field = field_contains(ball_xy, clearance=world.ball.radius, world=world)
    gap = np.hypot(*(ball_xy - pose[:, :2]).T)
    return on_field & (gap > world.ball.radius + world.robot.radius)


def _trace_candidates(
    pose: np.ndarray, ball_xy: np.ndarray, world: WorldSpec, opponent: np.ndarray | None = None
) -> _Candidates:
    labels = trace(pose, ball_xy, opponent, world=world).labels
    extent = label_runs_extent(labels, Label.BALL, mode="span")
    distance = np.hypot(*(ball_xy - camera_position(pose, world)).T)
    distance = np.where(extent[:, 0] >= 0, distance, np.nan)
    return _Candidates(pose, ball_xy, labels, extent, distance)


def _draw(
    rng: np.random.Generator,
    n: int,
    propose: Proposer,
    accept: Acceptor,
    world: WorldSpec,
    what: str,
) -> tuple[np.ndarray, np.ndarray]:
    """Draw ``n`` (≥ 0) scenes that ``accept`` keeps, proposing in batches."""
    poses, balls, have = [np.empty((0, 3))], [np.empty((0, 2))], 0
    batch = max(64, 8 * n)
    rounds = 0
    while have < n:
        if rounds == _MAX_ROUNDS:
            raise InputError(
                f"could not draw {n} scenes of kind {what!r} in {_MAX_ROUNDS} rounds of"
                f" {batch} candidates; does the world leave room for them?"
            )
        rounds += 1
        pose, ball_xy = propose(rng, batch, world)
        legal = _legal_ball(pose, ball_xy, world) | np.isnan(ball_xy[:, 0])
        keep = legal & accept(_trace_candidates(pose, ball_xy, world))
        poses.append(pose[keep])
        balls.append(ball_xy[keep])
        have += int(keep.sum())
    return np.concatenate(poses)[:n], np.concatenate(balls)[:n]


def _face_a_goal(rng: np.random.Generator, pose: np.ndarray, world: WorldSpec) -> np.ndarray:
    """Turn each pose to look at a random point of a random goal mouth (± a third of the FOV)."""
    m = pose.shape[0]
    side = rng.choice([-1.0, 1.0], size=m)
    target = np.stack(
        [
            side * world.field.half_length,
            rng.uniform(-world.field.goal_half_width, world.field.goal_half_width, size=m),
        ],
        axis=1,
    )
    cam = camera_position(pose, world)
    heading = np.arctan2(target[:, 1] - cam[:, 1], target[:, 0] - cam[:, 0])
    out = pose.copy()
    out[:, 2] = heading + rng.uniform(-1, 1, size=m) * world.camera.fov / 6.0
    return out


def _elsewhere(rng: np.random.Generator, pose: np.ndarray, world: WorldSpec) -> np.ndarray:
    """Ball positions uniform over the playing area, clear of the walls and of the robot."""
    return sample_ball_positions(pose.shape[0], rng, world=world, avoid=pose)


def _no_ball_in_view(c: _Candidates) -> np.ndarray:
    return ~c.ball_seen


def _counts(n: int, fractions: dict[str, float]) -> dict[str, int]:
    """Split ``n`` frames by ``fractions`` (summing to 1) with largest-remainder rounding."""
    exact = {k: n * f for k, f in fractions.items()}
    counts = {k: int(np.floor(v)) for k, v in exact.items()}
    rest = n - sum(counts.values())
    for k in sorted(exact, key=lambda k: exact[k] - counts[k], reverse=True)[:rest]:
        counts[k] += 1
    return counts


def _frames(
    pose: np.ndarray,
    ball_xy: np.ndarray,
    turn_rate: np.ndarray,
    rng: np.random.Generator,
    camera_seed: int,
    world: WorldSpec,
    meta: dict,
    opponent_pose: np.ndarray | None = None,
) -> FrameSet:
    shot = render(
        pose,
        ball_xy,
        opponent_pose=opponent_pose,
        turn_rate=turn_rate,
        rng=rng,
        camera_seed=camera_seed,
        world=world,
    )
    return FrameSet(
        scanlines=shot.scanlines,
        labels=shot.labels,
        ball_distance=shot.ball_distance,
        ball_extent=shot.ball_extent,
        goal_extent=shot.goal_extent,
        robot_pose=shot.robot_pose,
        ball_xy=shot.ball_xy,
        turn_rate=shot.turn_rate,
        opponent_pose=opponent_pose,
        meta=meta,
        camera=world.camera.line,
    )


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


def _train_kinds(
    spec: PaperTrainSpec, world: WorldSpec
) -> list[tuple[str, int, Proposer, Acceptor]]:
    """paper-train's kinds of frame, in order: (name, count, how to propose, what to accept).

    Wall-ball, wall-goal, then the 9 ball-goal cells (near-left, near-centre, ..., far-right).
    """
    half_fov = world.camera.fov / 2.0
    d_range = (spec.min_ball_distance, spec.max_ball_distance)

    def ball_in_view(r: np.random.Generator, m: int, w: WorldSpec) -> tuple[np.ndarray, ...]:
        pose = sample_robot_poses(m, r, world=w)
        return pose, points_ahead(r, pose, d_range, half_fov, w)

    def goal_no_ball(r: np.random.Generator, m: int, w: WorldSpec) -> tuple[np.ndarray, ...]:
        pose = _face_a_goal(r, sample_robot_poses(m, r, world=w), w)
        return pose, _elsewhere(r, pose, w)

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
        for third in (Third.LEFT, Third.CENTRE, Third.RIGHT):

            def ball_before_goal(
                r: np.random.Generator, m: int, w: WorldSpec, _d: DistanceClass = dist
            ) -> tuple[np.ndarray, ...]:
                pose = _face_a_goal(r, sample_robot_poses(m, r, world=w), w)
                return pose, points_ahead(r, pose, bounds[_d], half_fov, w)

            def in_cell(c: _Candidates, _d: DistanceClass = dist, _t: Third = third) -> np.ndarray:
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
    poses, balls, categories = [], [], []
    kinds = _train_kinds(spec, world)
    for name, count, propose, accept in kinds:
        pose, ball_xy = _draw(rng, count, propose, accept, world, name)
        poses.append(pose)
        balls.append(ball_xy)
        categories += [name] * count
    pose, ball_xy = np.concatenate(poses), np.concatenate(balls)
    meta = _meta("paper-train", seed, camera_seed, categories, spec, world)
    return _frames(pose, ball_xy, np.zeros(len(pose)), rng, camera_seed, world, meta)


def _place_opponents(
    seed: int,
    pose: np.ndarray,
    ball_xy: np.ndarray,
    kind_ok: Callable[[np.ndarray, _Candidates], np.ndarray],
    mix: PaperTestMix,
    world: WorldSpec,
) -> np.ndarray | None:
    """Opponent poses (N, 3), NaN rows for frames without one; None when the mix has none.

    The frames that get an opponent are a random ``mix.opponents`` share. Each opponent is
    proposed ahead of the camera (distance in ``mix.opponent_distance``, bearing within
    ``mix.opponent_spread`` half fields of view) until it stands on the field, clear of the
    robot and the ball, and ``kind_ok(frames, candidates)`` still holds for its frame. A frame
    with no room ahead (the robot facing a near wall) gets its opponent anywhere on the field
    after ``_OPPONENT_AHEAD_ROUNDS`` tries.
    """
    if mix.opponents == 0.0:
        return None
    n = pose.shape[0]
    rng = np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(OPPONENT_STREAM,)))
    out = np.full((n, 3), np.nan)
    pending = np.sort(rng.choice(n, size=round(mix.opponents * n), replace=False))
    half_angle = mix.opponent_spread * world.camera.fov / 2.0
    for round_index in range(_MAX_ROUNDS):
        if pending.size == 0:
            return out
        here = pose[pending]
        if round_index < _OPPONENT_AHEAD_ROUNDS:
            xy = points_ahead(rng, here, mix.opponent_distance, half_angle, world)
            candidate = np.column_stack([xy, rng.uniform(-np.pi, np.pi, size=pending.size)])
        else:  # a robot facing a near wall has no room ahead: the opponent stands elsewhere
            candidate = sample_robot_poses(pending.size, rng, world=world)
            xy = candidate[:, :2]
        ball = ball_xy[pending]
        legal = opponent_fits(xy, here, ball, world)
        seen = _trace_candidates(here, ball, world, np.where(legal[:, None], candidate, np.nan))
        keep = legal & kind_ok(pending, seen)
        out[pending[keep]] = candidate[keep]
        pending = pending[~keep]
    raise InputError(
        f"could not place opponents in {pending.size} frame(s) in {_MAX_ROUNDS} rounds; does"
        " the world leave room for them?"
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
    half_fov = world.camera.fov / 2.0
    d_range = (mix.min_ball_distance, mix.max_ball_distance)

    def in_view(r: np.random.Generator, m: int, w: WorldSpec) -> tuple[np.ndarray, ...]:
        pose = sample_robot_poses(m, r, world=w)
        return pose, points_ahead(r, pose, d_range, half_fov, w)

    def at_border(r: np.random.Generator, m: int, w: WorldSpec) -> tuple[np.ndarray, ...]:
        pose = sample_robot_poses(m, r, world=w)
        return pose, points_ahead(r, pose, d_range, half_fov * 1.3, w)

    def nothing(r: np.random.Generator, m: int, w: WorldSpec) -> tuple[np.ndarray, ...]:
        pose = sample_robot_poses(m, r, world=w)
        return pose, _elsewhere(r, pose, w)

    def before_goal(r: np.random.Generator, m: int, w: WorldSpec) -> tuple[np.ndarray, ...]:
        pose = _face_a_goal(r, sample_robot_poses(m, r, world=w), w)
        side = np.sign(np.cos(pose[:, 2]))
        gx = side * (w.field.half_length - r.uniform(w.ball.radius, 0.12, size=m))
        gy = r.uniform(-1, 1, size=m) * w.field.goal_half_width
        return pose, np.stack([gx, gy], axis=1)

    def cut(c: _Candidates) -> np.ndarray:
        last_pixel = c.labels.shape[1] - 1
        return c.ball_seen & ((c.ball_extent[:, 0] == 0) | (c.ball_extent[:, 1] == last_pixel))

    def goal_both_sides(c: _Candidates) -> np.ndarray:
        goal = c.labels == Label.GOAL
        first, last = c.ball_extent[:, 0], c.ball_extent[:, 1]
        cols = np.arange(goal.shape[1])
        left = (goal & (cols < first[:, None])).any(axis=1)
        right = (goal & (cols > last[:, None])).any(axis=1)
        return c.ball_seen & left & right

    special = {"no-ball": mix.no_ball, "border": mix.border, "goal-mouth": mix.goal_mouth}
    counts = _counts(n, {"in-view": 1.0 - sum(special.values()), **special})
    kinds: list[tuple[str, Proposer, Acceptor]] = [
        ("in-view", in_view, lambda c: c.ball_seen),
        ("no-ball", nothing, _no_ball_in_view),
        ("border", at_border, cut),
        ("goal-mouth", before_goal, goal_both_sides),
    ]
    poses, balls, categories = [], [], []
    for kind, propose, accept in kinds:
        pose, ball_xy = _draw(rng, counts[kind], propose, accept, world, kind)
        poses.append(pose)
        balls.append(ball_xy)
        categories += [kind] * counts[kind]
    order = rng.permutation(n)
    pose, ball_xy = np.concatenate(poses)[order], np.concatenate(balls)[order]
    categories = [categories[i] for i in order]
    turning = np.zeros(n, dtype=bool)
    turning[rng.choice(n, size=round(mix.turning * n), replace=False)] = True
    speed = rng.uniform(*mix.turn_rate, size=n) * rng.choice([-1.0, 1.0], size=n)
    turn_rate = np.where(turning, speed, 0.0)
    accept_kind = {kind: accept for kind, _, accept in kinds}
    kind_of = np.asarray(categories)

    def kind_ok(frames: np.ndarray, seen: _Candidates) -> np.ndarray:
        ok = np.zeros(frames.size, dtype=bool)
        for kind, accept in accept_kind.items():
            mine = kind_of[frames] == kind
            ok[mine] = accept(seen)[mine]
        return ok

    opponent = _place_opponents(seed, pose, ball_xy, kind_ok, mix, world)
    meta = _meta(name, seed, camera_seed, categories, mix, world)
    return _frames(pose, ball_xy, turn_rate, rng, camera_seed, world, meta, opponent)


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
