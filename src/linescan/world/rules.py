"""The laws of the game: the kick-off, the goal, the own goal and the goal conceded.

FIRA's KheperaSot laws as the simulator plays them, in one place (``docs/physics.md``):

- **Teams.** A match is one robot against an empty goal or two robots, 1 v 1
  (:data:`MAX_ROBOTS_PER_MATCH`); robot ``k`` of a match plays for team ``k``. Team 0 attacks the
  goal at +x, team 1 the goal at −x. A team's *attack frame* is the field turned so that +x points
  at the goal it attacks (:func:`to_attack_frame`); a controller is told its placements in it.
- **Kick-off.** The ball on the centre mark, each robot on its own half facing the goal it
  attacks (:func:`kickoff_scene`; the numbers are :class:`~linescan.world.config.KickoffSpec`'s).
  A match may instead start from a random scene (:func:`random_scene`). :data:`KICKOFFS` names
  the two, :func:`check_kickoff` (:data:`KICKOFF_CHECK`) refuses any other name and
  :func:`kickoff_placement` draws either. A placement is legal when every body is on the playing
  area and none overlaps (:func:`check_placement`). After a goal, play restarts from the rules'
  kick-off.
- **Goal.** The whole ball past the goal line, inside the mouth (:func:`goal_side`); it counts
  for the team that attacks that goal (:func:`scoring_team`), own goals included.
- **Own goal.** A goal whose last robot to start touching the ball plays for the defending team
  (:func:`credit_goals`).
- **Conceded.** A goal into the goal a team defends (:func:`goals_conceded`); for one team,
  :func:`goal_outcomes` tells its goals, its own goals and the goals it conceded without its
  touch.

Nothing here steps the physics (pymunk is not imported): the match's own code asks these
functions what the state it reached means.
"""

from __future__ import annotations

import math

import numpy as np

from linescan.errors import InputError
from linescan.validation import OneOf, as_count
from linescan.world.config import DEFAULT_WORLD, WorldSpec
from linescan.world.geometry import disc_fits, field_contains
from linescan.world.sampling import sample_ball_positions, sample_robot_poses

__all__ = [
    "KICKOFFS",
    "KICKOFF_CHECK",
    "MAX_ROBOTS_PER_MATCH",
    "attacked_side",
    "check_kickoff",
    "check_placement",
    "check_robots_per_match",
    "credit_goals",
    "from_attack_frame",
    "goal_outcomes",
    "goal_side",
    "goals_conceded",
    "kickoff_placement",
    "kickoff_scene",
    "random_scene",
    "scoring_team",
    "to_attack_frame",
]

#: One robot (against an empty goal) or two (1 v 1).
MAX_ROBOTS_PER_MATCH = 2

#: How the first kick-off of a match places the bodies: ``"rules"`` (ball on the centre mark,
#: robots on their own halves facing the goal they attack) or ``"random"`` (robots and ball
#: anywhere on the field). After a goal the restart is always the rules' kick-off.
KICKOFFS = ("rules", "random")

#: The check of a kick-off's name, for a config field that declares it
#: (``kickoff: str = checked("rules", KICKOFF_CHECK)``, :mod:`linescan.validation`).
KICKOFF_CHECK = OneOf(KICKOFFS)


def check_robots_per_match(robots_per_match: object) -> int:
    """The robots of a match: 1 (against an empty goal) or 2 (1 v 1).

    Raises
    ------
    InputError
        On anything else.
    """
    k = as_count(robots_per_match, "robots_per_match", minimum=1)
    if k > MAX_ROBOTS_PER_MATCH:
        raise InputError(f"robots_per_match must be 1 or 2; got {robots_per_match!r}")
    return k


def check_kickoff(kickoff: object, name: str = "kickoff") -> str:
    """A kick-off's name, one of :data:`KICKOFFS`.

    Parameters
    ----------
    kickoff : object
        What was given.
    name : str
        What to call it in the message (``"spec.kickoff"``, ``"--kickoff"``).

    Raises
    ------
    InputError
        On any other value, listing the known ones (:data:`KICKOFF_CHECK`).
    """
    KICKOFF_CHECK(kickoff, name)
    return str(kickoff)


def _wrap(angle: np.ndarray) -> np.ndarray:
    """Angles on [-π, π)."""
    return (np.asarray(angle) + math.pi) % (2.0 * math.pi) - math.pi


def to_attack_frame(pose: np.ndarray, team: np.ndarray | int) -> np.ndarray:
    """Field-frame poses in each team's attack frame (+x towards the goal the team attacks).

    Team 0 attacks +x, so its frame is the field frame; team 1's is the field turned by π.

    Parameters
    ----------
    pose : numpy.ndarray of float, shape (..., 3)
        ``(x, y, θ)`` on the field frame.
    team : int or numpy.ndarray of int broadcasting with ``pose[..., 0]``
        0 or 1.

    Returns
    -------
    numpy.ndarray of float, shape (..., 3)
    """
    pose = np.asarray(pose, dtype=float)
    flip = np.asarray(team) == 1
    sign = np.where(flip, -1.0, 1.0)
    out = np.empty(np.broadcast_shapes(pose.shape, (*np.shape(sign), 3)))
    out[..., 0] = sign * pose[..., 0]
    out[..., 1] = sign * pose[..., 1]
    out[..., 2] = _wrap(pose[..., 2] + np.where(flip, math.pi, 0.0))
    return out


def from_attack_frame(pose: np.ndarray, team: np.ndarray | int) -> np.ndarray:
    """The inverse of :func:`to_attack_frame` (a turn by π is its own inverse)."""
    return to_attack_frame(pose, team)


def _kickoff_rows(n: int, rng: np.random.Generator, world: WorldSpec) -> np.ndarray:
    """n rules' kick-off poses in the attack frame, shape (n, 3)."""
    kick = world.kickoff
    x = -rng.uniform(kick.min_back, kick.max_back, size=n)
    y = rng.uniform(-kick.half_spread, kick.half_spread, size=n)
    heading = rng.uniform(-kick.heading_jitter, kick.heading_jitter, size=n)
    return np.column_stack([x, y, heading])


def kickoff_scene(
    n_matches: int,
    robots_per_match: int,
    rng: np.random.Generator,
    world: WorldSpec = DEFAULT_WORLD,
) -> tuple[np.ndarray, np.ndarray]:
    """The rules' kick-off: ball on the centre mark, each robot on its own half facing its target.

    Robot ``k`` of a match is drawn in team ``k``'s attack frame
    (:class:`~linescan.world.config.KickoffSpec`), so the two robots of a 1 v 1 stand on
    opposite halves.

    Parameters
    ----------
    n_matches : int
        Matches to place.
    robots_per_match : int
        Robots K of each match (1 or 2).
    rng : numpy.random.Generator
        Draws every robot's x, then every y, then every heading.
    world : WorldSpec
        The kick-off's numbers (``world.kickoff``).

    Returns
    -------
    robot_pose : numpy.ndarray of float, shape (n_matches, robots_per_match, 3)
        Field frame.
    ball_xy : numpy.ndarray of float, shape (n_matches, 2)
    """
    rows = _kickoff_rows(n_matches * robots_per_match, rng, world)
    team = np.tile(np.arange(robots_per_match), n_matches)
    pose = from_attack_frame(rows, team).reshape(n_matches, robots_per_match, 3)
    return pose, np.zeros((n_matches, 2))


def random_scene(
    n_matches: int,
    robots_per_match: int,
    rng: np.random.Generator,
    world: WorldSpec = DEFAULT_WORLD,
) -> tuple[np.ndarray, np.ndarray]:
    """A random kick-off: robots and ball uniform over the field, clear of walls and each other.

    Robots keep ``robot.wall_clearance`` from the walls and headings are uniform (as the data
    sets' poses); the ball touches neither a wall nor a robot.

    Parameters
    ----------
    n_matches, robots_per_match, world
        As :func:`kickoff_scene`.
    rng : numpy.random.Generator
        Draws robot 0 of every match, then robot 1, then the balls.

    Returns
    -------
    robot_pose : numpy.ndarray of float, shape (n_matches, robots_per_match, 3)
    ball_xy : numpy.ndarray of float, shape (n_matches, 2)
    """
    robots: list[np.ndarray] = []
    for _ in range(robots_per_match):
        robots.append(sample_robot_poses(n_matches, rng, world, avoid=robots or None))
    ball = sample_ball_positions(n_matches, rng, world, avoid=robots)
    return np.stack(robots, axis=1), ball


def kickoff_placement(
    kickoff: str,
    n_matches: int,
    robots_per_match: int,
    rng: np.random.Generator,
    world: WorldSpec = DEFAULT_WORLD,
) -> tuple[np.ndarray, np.ndarray]:
    """The bodies of a kick-off of either kind: :func:`kickoff_scene` or :func:`random_scene`.

    Parameters
    ----------
    kickoff : {"rules", "random"}
        Which (:data:`KICKOFFS`; not checked here, see :func:`check_kickoff`).
    n_matches, robots_per_match, rng, world
        As :func:`kickoff_scene`.

    Returns
    -------
    robot_pose : numpy.ndarray of float, shape (n_matches, robots_per_match, 3)
    ball_xy : numpy.ndarray of float, shape (n_matches, 2)
    """
    scene = kickoff_scene if kickoff == "rules" else random_scene
    return scene(n_matches, robots_per_match, rng, world)


def check_placement(
    robot_pose: object, ball_xy: object, n_robots: int, world: WorldSpec = DEFAULT_WORLD
) -> tuple[np.ndarray, np.ndarray]:
    """A placement, checked legal: robot bodies on the playing area, the ball clear, no overlaps.

    Parameters
    ----------
    robot_pose : array_like of float, shape (M, n_robots, 3) (or (n_robots, 3) for M = 1)
    ball_xy : array_like of float, shape (M, 2) (or (2,))
    n_robots : int
        Robots per match.

    Returns
    -------
    robot_pose : numpy.ndarray of float, shape (M, n_robots, 3)
    ball_xy : numpy.ndarray of float, shape (M, 2)

    Raises
    ------
    InputError
        On a wrong shape, NaN or infinity, a body off the playing area, a ball crossing a wall or
        bodies overlapping.
    """
    try:
        pose = np.array(robot_pose, dtype=float)
        ball = np.array(ball_xy, dtype=float)
    except (TypeError, ValueError) as exc:
        raise InputError("robot_pose and ball_xy must be arrays of numbers") from exc
    if pose.ndim == 2:
        pose = pose[np.newaxis]
    if ball.ndim == 1:
        ball = ball[np.newaxis]
    if pose.ndim != 3 or pose.shape[1:] != (n_robots, 3):
        raise InputError(f"robot_pose must have shape (M, {n_robots}, 3); got {pose.shape}")
    if ball.shape != (pose.shape[0], 2):
        raise InputError(f"ball_xy must have shape ({pose.shape[0]}, 2); got {ball.shape}")
    if not (np.all(np.isfinite(pose)) and np.all(np.isfinite(ball))):
        raise InputError("robot_pose and ball_xy must be finite (no NaN or infinity)")
    robot_r, ball_r = world.robot.radius, world.ball.radius
    off = ~field_contains(pose[..., :2], robot_r, world)
    if np.any(off):
        m, k = np.argwhere(off)[0]
        raise InputError(
            f"robot_pose of match {m}, robot {k} ({pose[m, k, 0]:.4g}, {pose[m, k, 1]:.4g}) puts"
            " the robot's body outside the playing area"
        )
    bad = ~disc_fits(ball, ball_r, world)
    if np.any(bad):
        m = int(np.argmax(bad))
        raise InputError(
            f"ball_xy of match {m} ({ball[m, 0]:.4g}, {ball[m, 1]:.4g}) is off the field or"
            " crosses a wall"
        )
    gap = np.hypot(*(pose[..., :2] - ball[:, np.newaxis, :]).transpose(2, 0, 1))
    if np.any(gap < robot_r + ball_r):
        m, k = np.argwhere(gap < robot_r + ball_r)[0]
        raise InputError(f"ball_xy of match {m} overlaps robot {k}")
    if n_robots == MAX_ROBOTS_PER_MATCH:
        gap = np.hypot(*(pose[:, 0, :2] - pose[:, 1, :2]).T)
        if np.any(gap < 2.0 * robot_r):
            raise InputError(f"the robots of match {int(np.argmax(gap < 2 * robot_r))} overlap")
    return pose, ball


def goal_side(ball_xy: np.ndarray, world: WorldSpec = DEFAULT_WORLD) -> np.ndarray:
    """Which goal each ball is in: the whole ball past the goal line, inside the mouth.

    Parameters
    ----------
    ball_xy : numpy.ndarray of float, shape (M, 2)
        Ball centres on the field frame.
    world : WorldSpec
        The goal line (``field.half_length``), the mouth and the ball's radius.

    Returns
    -------
    numpy.ndarray of int8, shape (M,)
        +1 in the goal at +x (team 0 scores), −1 in the goal at −x (team 1 scores), 0 none.
    """
    xy = np.asarray(ball_xy, dtype=float)
    fld = world.field
    past = np.abs(xy[:, 0]) >= fld.half_length + world.ball.radius
    inside = np.abs(xy[:, 1]) <= fld.goal_half_width
    return np.where(past & inside, np.sign(xy[:, 0]), 0).astype(np.int8)


def attacked_side(team: np.ndarray | int) -> np.ndarray:
    """The goal a team attacks: +1 (the goal at +x) for team 0, −1 for team 1."""
    return np.where(np.asarray(team) == 0, 1, -1)


def scoring_team(side: np.ndarray) -> np.ndarray:
    """The team a goal counts for: team 0 for a ball in the goal at +x (side +1), else team 1.

    Parameters
    ----------
    side : numpy.ndarray of int, shape (G,)
        :func:`goal_side` of goals (±1).

    Returns
    -------
    numpy.ndarray of int64, shape (G,)
    """
    return np.where(np.asarray(side) > 0, 0, 1)


def credit_goals(
    side: np.ndarray, last_touch: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The goals of one step, who they count for and which were own goals.

    A goal counts for the team that attacks the goal the ball went in (own goals included); it
    is an own goal when the last robot to start touching the ball plays for the defending team
    (robot ``k`` plays for team ``k``; with one robot per match, a ball it last touched into the
    goal at −x).

    Parameters
    ----------
    side : numpy.ndarray of int, shape (M,)
        :func:`goal_side` of each match's ball: ±1 a goal, 0 none.
    last_touch : numpy.ndarray of int, shape (M,)
        Robot of each match that last started touching the ball, −1 none.

    Returns
    -------
    matches : numpy.ndarray of int64, shape (G,)
        The matches with a goal.
    scorer : numpy.ndarray of int64, shape (G,)
        The team each goal counts for (the defender is ``1 - scorer``).
    own : numpy.ndarray of bool, shape (G,)
        Whether it was an own goal of the defender.
    """
    matches = np.flatnonzero(side)
    scorer = scoring_team(np.asarray(side)[matches])
    last = np.asarray(last_touch)[matches]
    own = (last >= 0) & (last == 1 - scorer)
    return matches, scorer, own


def goals_conceded(score: np.ndarray, team: int) -> np.ndarray:
    """Goals into the goal ``team`` defends: the other team's goals, own goals included.

    Parameters
    ----------
    score : numpy.ndarray of int, shape (M, 2)
        Goals counted for team 0 and team 1 (``MatchTruth.score``).
    team : int
        0 or 1.

    Returns
    -------
    numpy.ndarray of int, shape (M,)
        A view of ``score``'s other column.
    """
    return score[:, 1 - team]


def goal_outcomes(
    scored: np.ndarray, own_goal: np.ndarray, team: int = 0
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """What one step's goals were for one team: its goals, its own goals, goals it conceded.

    Parameters
    ----------
    scored : numpy.ndarray of int, shape (M,)
        :func:`goal_side` of the step's goal in each match (``MatchTruth.scored``): ±1, 0 none.
    own_goal : numpy.ndarray of bool, shape (M,)
        Whether the step's goal was an own goal of ``team``.
    team : int
        0 or 1.

    Returns
    -------
    goal, own, conceded : numpy.ndarray of bool, shape (M,)
        A goal for ``team``; a goal into its own goal after its touch (an own goal); a goal into
        its own goal without its touch.
    """
    side = np.asarray(scored)
    attacked = attacked_side(team)
    against = side == -attacked
    own = np.asarray(own_goal, dtype=bool)
    return side == attacked, against & own, against & ~own
