"""Still scenes drawn by rejection and rendered into frame sets: the machinery of the protocols.

A scene is a robot pose, a ball position (NaN where there is none) and, optionally, an opponent
pose. :func:`draw_scenes` proposes candidate scenes in vectorised batches, traces them
(geometry only, which is cheap: :func:`trace_candidates`) and keeps those whose camera sees what
an acceptor asks for; :func:`place_opponents` adds opponents to drawn scenes the same way;
:func:`render_frames` renders the scenes into a :class:`~linescan.data.frames.FrameSet`.
:func:`face_a_goal` and :func:`balls_elsewhere` are the proposers' building blocks, and
:func:`split_counts` splits a set's frames among its kinds.

Every draw comes from the :class:`numpy.random.Generator` passed in, so the same generator state
gives the same scenes; :mod:`linescan.data.protocols` builds the paper's sets on these.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, replace

import numpy as np

from linescan.data.frames import FrameSet
from linescan.errors import InputError
from linescan.labels import POSITION_WORDS, Label, image_third, label_runs_extent
from linescan.world import (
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
    "Acceptor",
    "Proposer",
    "SceneCandidates",
    "balls_elsewhere",
    "draw_scenes",
    "face_a_goal",
    "place_opponents",
    "render_frames",
    "split_counts",
    "trace_candidates",
]

#: Bound on rejection rounds, far above what any cell needs (a few rounds).
_MAX_ROUNDS = 200
#: Rounds an opponent is proposed ahead of the camera before anywhere on the field will do.
_OPPONENT_AHEAD_ROUNDS = 20


@dataclass(frozen=True)
class SceneCandidates:
    """A batch of proposed scenes and what their camera sees (geometry only).

    Attributes
    ----------
    pose : numpy.ndarray, shape (M, 3)
        Robot poses (x, y, heading).
    ball_xy : numpy.ndarray, shape (M, 2)
        Ball positions, NaN rows where there is no ball.
    labels : numpy.ndarray, shape (M, n_pixels)
        The true label of each pixel.
    ball_extent : numpy.ndarray, shape (M, 2)
        First and last pixel of the ball's span, ``-1`` where the ball is not seen.
    ball_distance : numpy.ndarray, shape (M,)
        Camera-to-ball-centre distance (metres), NaN where the ball is not seen.
    """

    pose: np.ndarray
    ball_xy: np.ndarray
    labels: np.ndarray
    ball_extent: np.ndarray
    ball_distance: np.ndarray

    @property
    def ball_seen(self) -> np.ndarray:
        """Whether the ball is in view, shape (M,)."""
        return self.ball_extent[:, 0] >= 0

    @property
    def goal_seen(self) -> np.ndarray:
        """Whether a goal is in view, shape (M,)."""
        return (self.labels == Label.GOAL).any(axis=1)

    @property
    def third(self) -> np.ndarray:
        """The image third of the ball's centre (:class:`~linescan.labels.Third`), shape (M,)."""
        centre = np.where(self.ball_seen, self.ball_extent.sum(axis=1) / 2.0, np.nan)
        # The thirds of this camera's image: its width is the labels'.
        return image_third(centre, replace(POSITION_WORDS, n_pixels=self.labels.shape[1]))


#: ``propose(rng, m, world) -> (pose (m, 3), ball_xy (m, 2))``: ``m`` candidate scenes.
Proposer = Callable[[np.random.Generator, int, WorldSpec], tuple[np.ndarray, np.ndarray]]
#: ``accept(candidates) -> (M,) bool``: which candidates show what a kind of frame asks for.
Acceptor = Callable[[SceneCandidates], np.ndarray]


def _legal_ball(pose: np.ndarray, ball_xy: np.ndarray, world: WorldSpec) -> np.ndarray:
    """Ball wholly on the playing area and clear of the robot."""
    on_field = field_contains(ball_xy, clearance=world.ball.radius, world=world)
    gap = np.hypot(*(ball_xy - pose[:, :2]).T)
    return on_field & (gap > world.ball.radius + world.robot.radius)


def trace_candidates(
    pose: np.ndarray, ball_xy: np.ndarray, world: WorldSpec, opponent: np.ndarray | None = None
) -> SceneCandidates:
    """Trace proposed scenes: what each camera sees (geometry only, no rendering).

    Parameters
    ----------
    pose : numpy.ndarray, shape (M, 3)
        Robot poses.
    ball_xy : numpy.ndarray, shape (M, 2)
        Ball positions (NaN rows: no ball).
    world : WorldSpec
        The field and camera.
    opponent : numpy.ndarray, shape (M, 3), optional
        Opponent poses (NaN rows: no opponent).

    Returns
    -------
    SceneCandidates
    """
    labels = trace(pose, ball_xy, opponent, world=world).labels
    extent = label_runs_extent(labels, Label.BALL, mode="span")
    distance = np.hypot(*(ball_xy - camera_position(pose, world)).T)
    distance = np.where(extent[:, 0] >= 0, distance, np.nan)
    return SceneCandidates(pose, ball_xy, labels, extent, distance)


def draw_scenes(
    rng: np.random.Generator,
    n: int,
    propose: Proposer,
    accept: Acceptor,
    world: WorldSpec,
    what: str,
) -> tuple[np.ndarray, np.ndarray]:
    """Draw ``n`` scenes that ``accept`` keeps, proposing in batches.

    A candidate is kept when its ball (if any) lies wholly on the field, clear of the robot,
    and ``accept`` holds for it; batches of ``max(64, 8 n)`` candidates are proposed until
    ``n`` are kept.

    Parameters
    ----------
    rng : numpy.random.Generator
        Every draw.
    n : int
        Scenes wanted (≥ 0).
    propose : Proposer
        Candidate scenes.
    accept : Acceptor
        Which candidates to keep.
    world : WorldSpec
        The field and camera.
    what : str
        The kind of scene, for the error message.

    Returns
    -------
    pose : numpy.ndarray, shape (n, 3)
    ball_xy : numpy.ndarray, shape (n, 2)
        In the order they were kept.

    Raises
    ------
    InputError
        When 200 rounds of proposals do not give ``n`` scenes (a world without room for them).
    """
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
        keep = legal & accept(trace_candidates(pose, ball_xy, world))
        poses.append(pose[keep])
        balls.append(ball_xy[keep])
        have += int(keep.sum())
    return np.concatenate(poses)[:n], np.concatenate(balls)[:n]


def face_a_goal(rng: np.random.Generator, pose: np.ndarray, world: WorldSpec) -> np.ndarray:
    """Turn each pose to look at a random point of a random goal mouth (± a sixth of the FOV).

    Parameters
    ----------
    rng : numpy.random.Generator
    pose : numpy.ndarray, shape (M, 3)
        Robot poses; only their positions are used.
    world : WorldSpec

    Returns
    -------
    numpy.ndarray, shape (M, 3)
        The same positions with new headings.
    """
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


def balls_elsewhere(rng: np.random.Generator, pose: np.ndarray, world: WorldSpec) -> np.ndarray:
    """Ball positions uniform over the playing area, clear of the walls and of each robot.

    Parameters
    ----------
    rng : numpy.random.Generator
    pose : numpy.ndarray, shape (M, 3)
        The robots to keep clear of.
    world : WorldSpec

    Returns
    -------
    numpy.ndarray, shape (M, 2)
    """
    return sample_ball_positions(pose.shape[0], rng, world=world, avoid=pose)


def split_counts(n: int, fractions: dict[str, float]) -> dict[str, int]:
    """Split ``n`` frames by ``fractions`` (summing to 1) with largest-remainder rounding.

    Parameters
    ----------
    n : int
        Frames to split.
    fractions : dict of str to float
        Each kind's share, in the order the counts are returned; ties in the remainder go to
        the kind named first.

    Returns
    -------
    dict of str to int
        Whole counts summing to ``n``, each within one of ``n · fraction``.
    """
    exact = {k: n * f for k, f in fractions.items()}
    counts = {k: int(np.floor(v)) for k, v in exact.items()}
    rest = n - sum(counts.values())
    for k in sorted(exact, key=lambda k: exact[k] - counts[k], reverse=True)[:rest]:
        counts[k] += 1
    return counts


def _still_accepted(
    kinds: np.ndarray, seen: SceneCandidates, accept: dict[str, Acceptor]
) -> np.ndarray:
    """Whether each traced candidate shows what its kind asks for."""
    ok = np.zeros(kinds.size, dtype=bool)
    for kind, accepts in accept.items():
        mine = kinds == kind
        ok[mine] = accepts(seen)[mine]
    return ok


def place_opponents(
    rng: np.random.Generator,
    pose: np.ndarray,
    ball_xy: np.ndarray,
    kinds: np.ndarray,
    accept: dict[str, Acceptor],
    *,
    share: float,
    distance: tuple[float, float],
    spread: float,
    world: WorldSpec,
) -> np.ndarray:
    """Opponent poses for a share of drawn scenes, NaN rows for the frames without one.

    The frames that get an opponent are a random ``share`` of them. Each opponent is proposed
    ahead of the camera (camera distance in ``distance``, bearing within ``spread`` half fields
    of view) until it stands on the field, clear of the robot and the ball, and
    its frame still shows what its kind asks for (``accept``). A frame with no room ahead (the
    robot facing a near wall) gets its opponent anywhere on the field after 20 tries.
    No opponent changes what its frame's kind asks for (it does not hide the only ball of a
    frame that must show one).

    Parameters
    ----------
    rng : numpy.random.Generator
        Every draw (a stream apart from the scenes', so that they stay as they were).
    pose : numpy.ndarray, shape (N, 3)
        The scenes' robot poses.
    ball_xy : numpy.ndarray, shape (N, 2)
        Their balls (NaN rows: no ball).
    kinds : numpy.ndarray of str, shape (N,)
        Each frame's kind.
    accept : dict of str to Acceptor
        What each kind asks for, checked again with the opponent in the scene.
    share : float
        Fraction of the frames with an opponent.
    distance : tuple of float
        Range of the camera-to-opponent-centre distance (metres).
    spread : float
        Half-angle of the opponent's bearing from the heading, in half fields of view.
    world : WorldSpec

    Returns
    -------
    numpy.ndarray, shape (N, 3)

    Raises
    ------
    InputError
        When 200 rounds of proposals leave a frame without its opponent.
    """
    n = pose.shape[0]
    out = np.full((n, 3), np.nan)
    pending = np.sort(rng.choice(n, size=round(share * n), replace=False))
    half_angle = spread * world.camera.fov / 2.0
    for round_index in range(_MAX_ROUNDS):
        if pending.size == 0:
            return out
        here = pose[pending]
        if round_index < _OPPONENT_AHEAD_ROUNDS:
            xy = points_ahead(rng, here, distance, half_angle, world)
            candidate = np.column_stack([xy, rng.uniform(-np.pi, np.pi, size=pending.size)])
        else:  # a robot facing a near wall has no room ahead: the opponent stands elsewhere
            candidate = sample_robot_poses(pending.size, rng, world=world)
            xy = candidate[:, :2]
        ball = ball_xy[pending]
        legal = opponent_fits(xy, here, ball, world)
        seen = trace_candidates(here, ball, world, np.where(legal[:, None], candidate, np.nan))
        keep = legal & _still_accepted(kinds[pending], seen, accept)
        out[pending[keep]] = candidate[keep]
        pending = pending[~keep]
    raise InputError(
        f"could not place opponents in {pending.size} frame(s) in {_MAX_ROUNDS} rounds; does"
        " the world leave room for them?"
    )


def render_frames(
    pose: np.ndarray,
    ball_xy: np.ndarray,
    turn_rate: np.ndarray,
    rng: np.random.Generator,
    camera_seed: int,
    world: WorldSpec,
    meta: dict,
    opponent_pose: np.ndarray | None = None,
) -> FrameSet:
    """Render scenes into a labelled frame set (:func:`linescan.world.render`).

    Parameters
    ----------
    pose : numpy.ndarray, shape (N, 3)
        Robot poses.
    ball_xy : numpy.ndarray, shape (N, 2)
        Ball positions (NaN rows: no ball).
    turn_rate : numpy.ndarray, shape (N,)
        The robot's rate of turn during each exposure (rad/s; 0 for a still frame).
    rng : numpy.random.Generator
        The ball's texture and the read noise.
    camera_seed : int
        The camera's fixed-pattern noise.
    world : WorldSpec
        The field and camera.
    meta : dict
        The set's ``meta``.
    opponent_pose : numpy.ndarray, shape (N, 3), optional
        Opponent poses (NaN rows: none in that frame).

    Returns
    -------
    FrameSet
        Scanlines, labels and every truth array of the render, of the world's camera.
    """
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
