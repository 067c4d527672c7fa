"""What the behaviours decide on: one named representation of the robots' situation.

:func:`assess` turns the platform's :class:`~linescan.representations.robot.Observation`, the
recogniser's :class:`~linescan.representations.percept.Percept` and the modeling beliefs into a
:class:`Situation`; every behaviour reads only that.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from linescan.behaviour.config import BehaviourConfig, middle_pixels, pixels_spanning
from linescan.labels import Label
from linescan.modeling.ball import BallBelief
from linescan.modeling.ball_track import BallTrack
from linescan.modeling.landmarks import label_span
from linescan.modeling.odometry import PoseBelief, wrap_angle
from linescan.modeling.walls import off_pitch, on_pitch
from linescan.optics import pixel_edges
from linescan.representations.percept import Percept
from linescan.representations.robot import Observation, PitchDescription, RobotDescription

__all__ = [
    "ZONES",
    "Situation",
    "approach_targets",
    "assess",
    "ball_zones",
    "contact_gap",
    "flank_contact",
    "flank_readings",
    "front_contact",
    "in_mouth",
    "opponent_sightings",
    "own_goal_ahead",
    "push_directions",
]

#: Where a believed ball lies (:func:`ball_zones`): the codes of :attr:`Situation.zone`.
ZONES = ("open", "wall", "corner", "mouth")


@dataclass(frozen=True, eq=False)
class Situation:
    """The situation of B robots at one control step.

    Attributes
    ----------
    time : float
        The observation's time, seconds.
    speed : numpy.ndarray of float, shape (B,)
        Forward speed over the last step (odometry), m/s.
    pose : numpy.ndarray of float, shape (B, 3)
        Believed ``(x, y, θ)`` in the attack frame (NaN rows are replaced by the centre spot
        facing +x, so that every behaviour can act).
    ball : BallBelief
        Where the ball is believed to be.
    goal_centre : numpy.ndarray of float, shape (2,)
        Where the attacked goal is aimed at, attack frame: its centre, a ball diameter behind
        the goal line.
    goal_bearing : numpy.ndarray of float, shape (B,)
        Bearing of the attacked goal's centre from the heading, radians, left positive: from the
        goal pixels when a goal is in view near where odometry expects the attacked one, else
        from odometry.
    goal_in_view : numpy.ndarray of bool, shape (B,)
        Whether ``goal_bearing`` comes from the camera.
    push_direction : numpy.ndarray of float, shape (B, 2)
        Unit vector (attack frame) the ball should be pushed along: towards the attacked goal's
        centre, turned (by the least multiple of ``push_turn_step``, at most 90°) where the
        approach point behind the ball would otherwise lie off the pitch (a ball by a wall is
        pushed along the wall).
    ball_to_goal : numpy.ndarray of float, shape (B,)
        ``push_direction`` as a bearing from the robot's heading (radians); NaN when the ball is
        unknown.
    alignment : numpy.ndarray of float, shape (B,)
        ``|ball_to_goal − ball.bearing|``: 0 when the robot stands behind the ball on its push
        line; NaN when the ball is unknown.
    approach_target : numpy.ndarray of float, shape (B, 2)
        Where the approach heads: the point behind the ball, or the waypoint beside it
        (:func:`approach_targets`).
    approach_arrived : numpy.ndarray of bool, shape (B,)
        The robot stands at the point behind the ball.
    front_contact : numpy.ndarray of bool, shape (B,)
        A front proximity sensor reads above the avoid level (a wall, a robot or the ball).
    front_obstacle : numpy.ndarray of bool, shape (B,)
        ``front_contact`` that no ball believed near and ahead (seen within ``contact_time``)
        explains.
    rear_obstacle : numpy.ndarray of bool, shape (B,)
        A rear proximity sensor reads above the avoid level.
    obstacle_side : numpy.ndarray of float, shape (B,)
        +1 when the obstacle is more to the left, −1 more to the right.
    opponent_ahead : numpy.ndarray of bool, shape (B,)
        The camera shows a near opponent (a wide ROBOT run) in the middle of the image.
    zone : numpy.ndarray of int, shape (B,)
        Where the believed ball lies, an index into :data:`ZONES` (:func:`ball_zones`).
    own_goal_ahead : numpy.ndarray of bool, shape (B,)
        The line from the robot through the ball runs into the goal it defends
        (:func:`own_goal_ahead`): no push.
    wedged : numpy.ndarray of bool, shape (B,)
        The body is within ``wedge_margin`` of a wall, the ball within ``wedge_distance``, and
        the robot is off the push line by more than ``dribble_alignment``: it stands between
        the ball and the wall.
    opponent : numpy.ndarray of float, shape (B, 2)
        Where an opponent was last seen, attack frame (NaN: never).
    opponent_age : numpy.ndarray of float, shape (B,)
        Seconds since then (∞: never).
    track : BallTrack or None
        The ball filter's answer (:mod:`linescan.modeling.ball_track`) when the player runs
        one: among others, the side the ball left the view by.
    """

    time: float
    speed: np.ndarray
    pose: np.ndarray
    ball: BallBelief
    goal_centre: np.ndarray
    goal_bearing: np.ndarray
    goal_in_view: np.ndarray
    push_direction: np.ndarray
    ball_to_goal: np.ndarray
    alignment: np.ndarray
    approach_target: np.ndarray
    approach_arrived: np.ndarray
    front_contact: np.ndarray
    front_obstacle: np.ndarray
    rear_obstacle: np.ndarray
    obstacle_side: np.ndarray
    opponent_ahead: np.ndarray
    zone: np.ndarray
    own_goal_ahead: np.ndarray
    wedged: np.ndarray
    opponent: np.ndarray
    opponent_age: np.ndarray
    track: BallTrack | None = None

    def __len__(self) -> int:
        return int(self.pose.shape[0])


def _seen_goal_bearing(percept: Percept, description: RobotDescription) -> np.ndarray:
    """Bearing of the middle of the goal pixels (the ball may split them); NaN when unseen."""
    if percept.labels is not None:
        first, last = label_span(np.asarray(percept.labels), Label.GOAL)
    elif percept.goal_extent is not None:
        extent = np.asarray(percept.goal_extent)
        first, last = extent[:, 0], extent[:, 1]
    else:
        return np.full(len(percept), np.nan)
    edges = pixel_edges(description)
    seen = first >= 0
    first, last = np.clip(first, 0, None), np.clip(last, 0, None)
    return np.where(seen, 0.5 * (edges[first] + edges[last + 1]), np.nan)


def _opponent_ahead(
    percept: Percept, config: BehaviourConfig, description: RobotDescription
) -> np.ndarray:
    if percept.labels is None:
        return np.zeros(len(percept), dtype=bool)
    labels = np.asarray(percept.labels)
    robot = labels == Label.ROBOT
    n, fov = description.n_pixels, description.fov
    ahead = robot[:, middle_pixels(config.avoid_cone, n, fov)].any(axis=1)
    return ahead & (robot.sum(axis=1) >= pixels_spanning(config.avoid_robot_width, n, fov))


def opponent_sightings(
    percept: Percept, pose: np.ndarray, description: RobotDescription
) -> np.ndarray:
    """Where each frame shows an opponent, attack frame, shape (B, 2) (NaN: none in view).

    The ROBOT pixels' middle gives its bearing and their span its distance, as for the ball
    (a body of ``body_radius`` spans ``2·asin(r/d)``); a robot cut by the image border is
    only a bound, taken as it is.
    """
    found = np.full((len(percept), 2), np.nan)
    if percept.labels is None:
        return found
    first, last = label_span(np.asarray(percept.labels), Label.ROBOT)
    seen = first >= 0
    if not seen.any():
        return found
    edges = pixel_edges(description)
    first, last = np.clip(first, 0, None), np.clip(last, 0, None)
    left, right = edges[first], edges[last + 1]
    bearing = 0.5 * (left + right)
    half = np.maximum(0.5 * np.abs(left - right), 1e-3)
    distance = description.body_radius / np.sin(np.minimum(half, 0.5 * np.pi))
    angle = pose[:, 2] + bearing
    xy = pose[:, :2] + distance[:, np.newaxis] * np.column_stack([np.cos(angle), np.sin(angle)])
    return np.where(seen[:, np.newaxis], xy, np.nan)


def _clip(values: np.ndarray, low: object, high: object) -> np.ndarray:
    # np.clip without its dispatch overhead: these arrays are a few robots long.
    return np.minimum(np.maximum(values, low), high)


def _turned(heading: np.ndarray, step: float) -> np.ndarray:
    """Unit vectors (B, K, 2) of ``heading`` turned by 0, +step, −step, +2·step … up to 90°."""
    n_steps = int(np.floor(0.5 * np.pi / step + 1e-9))
    turns = np.zeros(2 * n_steps + 1)
    turns[1::2] = step * np.arange(1, n_steps + 1)
    turns[2::2] = -turns[1::2]
    candidates = heading[:, np.newaxis] + turns[np.newaxis, :]
    return np.stack([np.cos(candidates), np.sin(candidates)], axis=-1)


def contact_gap(description: RobotDescription, config: BehaviourConfig) -> float:
    """Centre-to-centre distance of the tight approach point: touching plus ``push_gap``."""
    return description.body_radius + 0.5 * config.ball_diameter + config.push_gap


def push_directions(
    ball_xy: np.ndarray,
    goal_centre: np.ndarray,
    description: RobotDescription,
    pitch: PitchDescription,
    config: BehaviourConfig,
) -> np.ndarray:
    """The direction to push each ball: at the goal, turned as little as the walls require.

    Parameters
    ----------
    ball_xy : numpy.ndarray of float, shape (B, 2)
        Ball positions, attack frame.

    Returns
    -------
    numpy.ndarray of float, shape (B, 2)
        Unit vectors; towards the goal's centre when the approach point behind the ball is on
        the pitch, else the least turn (in steps of ``push_turn_step``, alternately either way,
        up to 90°) that puts it there; when none does, the least turn (in the finer steps of
        ``wall_turn_step``) whose tight point (:func:`contact_gap` behind the ball, the body
        ``wall_margin`` clear of the walls) fits; for a ball against a wall or in a corner
        (:func:`ball_zones`) that tight turn is taken first: it is pushed along the wall, not
        into it; when not even that fits, the turn that leaves the point least far off the
        pitch. A ball in the attacked goal's mouth
        (``mouth_depth``) is pushed straight over the line from where it lies, at the point of
        the goal's back level with it (inside the posts).
    """
    to_goal = goal_centre - ball_xy
    heading = np.arctan2(to_goal[:, 1], to_goal[:, 0])
    unit = _turned(heading, config.push_turn_step)
    behind = ball_xy[:, np.newaxis, :] - config.approach_offset * unit
    margin = description.body_radius + config.approach_tolerance
    # Candidates are in order of turn: argmin takes the least turn of the least excess.
    excess = np.round(off_pitch(behind, margin, pitch), 6)
    rows = np.arange(len(ball_xy))
    choice = unit[rows, np.argmin(excess, axis=1)]
    fine = _turned(heading, config.wall_turn_step)
    tight = ball_xy[:, np.newaxis, :] - contact_gap(description, config) * fine
    fits = off_pitch(tight, description.body_radius + config.wall_margin, pitch) <= 0.0
    # By a wall the tight point is preferred: the full offset fits only turned into the wall,
    # and a robot driving that line pins itself and the ball against it.
    by_wall = ball_zones(ball_xy, np.ones(len(ball_xy), dtype=bool), pitch, config) != ZONES.index(
        "open"
    )
    use_tight = ((excess.min(axis=1) > 0) | by_wall) & fits.any(axis=1)
    choice = np.where(use_tight[:, np.newaxis], fine[rows, np.argmax(fits, axis=1)], choice)
    mouth = in_mouth(ball_xy, pitch, config)
    inside = 0.5 * pitch.goal_width - 0.5 * config.ball_diameter
    aim = np.column_stack(
        [np.full(len(ball_xy), goal_centre[0]), np.clip(ball_xy[:, 1], -inside, inside)]
    )
    straight = aim - ball_xy
    straight /= np.maximum(np.linalg.norm(straight, axis=1, keepdims=True), 1e-9)
    return np.where(mouth[:, np.newaxis], straight, choice)


def in_mouth(ball_xy: np.ndarray, pitch: PitchDescription, config: BehaviourConfig) -> np.ndarray:
    """Whether balls (B, 2) lie in the attacked goal's mouth: within ``mouth_depth`` of its
    line, between the posts."""
    with np.errstate(invalid="ignore"):
        return (ball_xy[:, 0] > 0.5 * pitch.length - config.mouth_depth) & (
            np.abs(ball_xy[:, 1]) < 0.5 * pitch.goal_width
        )


def ball_zones(
    ball_xy: np.ndarray, known: np.ndarray, pitch: PitchDescription, config: BehaviourConfig
) -> np.ndarray:
    """Where each believed ball lies, an index into :data:`ZONES` (unknown balls: open).

    ``mouth`` as :func:`in_mouth`; ``corner`` within a ball radius plus ``corner_band`` of a
    45° corner wall or of the attacked end wall beside the mouth; ``wall`` within a ball radius
    plus ``wall_band`` of a side wall; ``open`` elsewhere.
    """
    radius = 0.5 * config.ball_diameter
    ball = np.nan_to_num(ball_xy)
    x, y = ball[:, 0], np.abs(ball[:, 1])
    diagonal = 0.5 * (pitch.length + pitch.width) - pitch.corner_cut
    by_cut = np.abs(x) + y > diagonal - np.sqrt(2.0) * (radius + config.corner_band)
    by_end = (x > 0.5 * pitch.length - radius - config.corner_band) & (y >= 0.5 * pitch.goal_width)
    by_side = y > 0.5 * pitch.width - radius - config.wall_band
    zone = np.where(by_side, ZONES.index("wall"), ZONES.index("open"))
    zone = np.where(by_cut | by_end, ZONES.index("corner"), zone)
    zone = np.where(in_mouth(ball, pitch, config), ZONES.index("mouth"), zone)
    return np.where(known, zone, ZONES.index("open"))


def own_goal_ahead(
    robot_xy: np.ndarray,
    ball_xy: np.ndarray,
    known: np.ndarray,
    pitch: PitchDescription,
    config: BehaviourConfig,
) -> np.ndarray:
    """The own-goal guard: whether the line from each robot through its ball runs on into the
    goal it defends (the mouth at ``x = −length/2`` widened by ``own_goal_margin``), shape (B,).
    """
    ball = np.nan_to_num(ball_xy)
    line = ball - robot_xy
    end = -0.5 * pitch.length
    with np.errstate(divide="ignore", invalid="ignore"):
        t = (end - ball[:, 0]) / line[:, 0]
        y = ball[:, 1] + t * line[:, 1]
    half = 0.5 * pitch.goal_width + config.own_goal_margin
    return known & (line[:, 0] < 0) & (t >= 0) & (np.abs(y) < half)


def _proximity(
    observation: Observation, description: RobotDescription
) -> tuple[np.ndarray, np.ndarray]:
    """The readings as shares of ``proximity_max`` (B, S) and the sensors' angles off the
    heading in ``[-π, π)`` (S,)."""
    readings = np.asarray(observation.proximity, dtype=np.float64) / description.proximity_max
    return readings, wrap_angle(np.asarray(description.proximity_angles))


def front_contact(
    observation: Observation, description: RobotDescription, config: BehaviourConfig
) -> np.ndarray:
    """Whether a front proximity sensor reads above ``avoid_reading``, shape (B,)."""
    readings, angles = _proximity(observation, description)
    front = np.abs(angles) < config.front_sector
    return (readings[:, front] >= config.avoid_reading).any(axis=1)


def flank_readings(
    observation: Observation, description: RobotDescription, config: BehaviourConfig
) -> np.ndarray:
    """The highest reading (a share of ``proximity_max``) of the sensors on the left and on the
    right of the heading within ``front_sector`` (not straight ahead), shape (B, 2); −∞ for a
    side without such a sensor."""
    readings, angles = _proximity(observation, description)
    front = np.abs(angles) < config.front_sector
    sides = [front & (angles > 0), front & (angles < 0)]
    return np.column_stack([np.where(side, readings, -np.inf).max(axis=1) for side in sides])


def flank_contact(
    observation: Observation, description: RobotDescription, config: BehaviourConfig
) -> np.ndarray:
    """Whether a flank sensor (:func:`flank_readings`) on the left and on the right reads
    above ``avoid_reading``, shape (B, 2)."""
    return flank_readings(observation, description, config) >= config.avoid_reading


def approach_targets(
    pose: np.ndarray,
    ball_xy: np.ndarray,
    push_direction: np.ndarray,
    config: BehaviourConfig,
    description: RobotDescription,
    pitch: PitchDescription,
) -> tuple[np.ndarray, np.ndarray]:
    """Where each robot heads to get behind the ball, and whether it is there.

    The approach point lies ``approach_offset`` behind the believed ball on its push line
    (``push_direction``: towards the attacked goal's centre unless a wall is in the way). When
    the straight way there passes nearer the ball than ``approach_clearance``
    (and the robot is not already behind the ball), the robot heads for a waypoint beside and a
    little behind the ball on its own side instead, from which the way to the point is clear.

    Parameters
    ----------
    pose : numpy.ndarray of float, shape (B, 3)
    ball_xy, push_direction : numpy.ndarray of float, shape (B, 2)

    Returns
    -------
    target : numpy.ndarray of float, shape (B, 2)
        The approach point or the waypoint, attack frame.
    arrived : numpy.ndarray of bool, shape (B,)
        The robot is within ``approach_tolerance`` of the approach point.
    """
    cfg = config
    ball = np.nan_to_num(ball_xy)
    robot = pose[:, :2]
    axis = np.nan_to_num(push_direction)
    normal = np.column_stack([-axis[:, 1], axis[:, 0]])
    margin = description.body_radius + cfg.approach_tolerance
    half = np.array([0.5 * pitch.length, 0.5 * pitch.width]) - margin
    point = _clip(ball - cfg.approach_offset * axis, -half, half)
    # Where the full offset does not fit, the farthest point on the line that does (tight).
    offsets = np.linspace(cfg.approach_offset, contact_gap(description, cfg), 8)
    along_line = ball[:, np.newaxis, :] - offsets[np.newaxis, :, np.newaxis] * axis[:, np.newaxis]
    fits = off_pitch(along_line, description.body_radius + cfg.wall_margin, pitch) <= 0.0
    tight = along_line[np.arange(len(ball)), np.argmax(fits, axis=1)]
    full_fits = on_pitch(ball - cfg.approach_offset * axis, margin, pitch)
    point = np.where((~full_fits & fits.any(axis=1))[:, np.newaxis], tight, point)
    offset = robot - ball
    side = np.where(np.einsum("ij,ij->i", offset, normal) >= 0, 1.0, -1.0)
    along = np.einsum("ij,ij->i", offset, axis)
    # Nearest approach to the ball of the straight path robot -> point.
    path = point - robot
    length2 = np.maximum(np.einsum("ij,ij->i", path, path), 1e-12)
    t = _clip(np.einsum("ij,ij->i", ball - robot, path) / length2, 0.0, 1.0)
    miss = np.linalg.norm(robot + t[:, np.newaxis] * path - ball, axis=1)
    # A tight point lies nearer the ball than the clearance: passing no nearer than it is clear.
    clearance = np.minimum(cfg.approach_clearance, np.linalg.norm(point - ball, axis=1) - 0.005)
    blocked = (miss < clearance) & (along > -cfg.approach_offset)
    # Beside the ball on the robot's side: level with it while the robot is goal-side of it
    # (so that the way there passes the ball), then beside and behind it.
    back = np.where(along > 0, 0.0, cfg.approach_clearance)
    waypoint = _clip(
        ball
        + (side * cfg.approach_clearance * 1.2)[:, np.newaxis] * normal
        - back[:, np.newaxis] * axis,
        -half,
        half,
    )
    target = np.where(blocked[:, np.newaxis], waypoint, point)
    arrived = np.linalg.norm(point - robot, axis=1) < cfg.approach_tolerance
    return target, arrived


def _obstacles(
    observation: Observation,
    ball: BallBelief,
    description: RobotDescription,
    config: BehaviourConfig,
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """What the proximity sensors say, each shape (B,): a front sensor in contact
    (:func:`front_contact`), an obstacle ahead that the believed ball does not explain, one
    behind, and the side (+1 left, −1 right) the readings lean to."""
    readings, wrapped = _proximity(observation, description)
    rear = np.abs(wrapped) > np.pi - config.front_sector
    # A ball filling the whole image may not be recognised: the belief explains the sensors.
    with np.errstate(invalid="ignore"):
        ball_explains = (
            (ball.age < config.contact_time)
            & (ball.distance < config.avoid_ball_distance)
            & (np.abs(ball.bearing) < config.front_sector)
        )
    contact = front_contact(observation, description, config)
    lateral = readings @ np.sin(np.asarray(description.proximity_angles))
    return (
        contact,
        contact & ~ball_explains,
        (readings[:, rear] >= config.avoid_reading).any(axis=1),
        np.where(lateral >= 0, 1.0, -1.0),
    )


def assess(
    observation: Observation,
    percept: Percept,
    pose: PoseBelief,
    ball: BallBelief,
    description: RobotDescription,
    pitch: PitchDescription,
    config: BehaviourConfig,
    opponent: tuple[np.ndarray, np.ndarray] | None = None,
) -> Situation:
    """Gather what the behaviours need into a :class:`Situation` (every array over B robots).

    ``opponent`` is the believed opponent, ``(position (B, 2), age (B,))`` (default: none).
    """
    believed = pose.pose.copy()
    unknown = ~np.all(np.isfinite(believed), axis=1)
    believed[unknown] = 0.0
    # Aim a ball diameter into the goal: a ball past the goal line is still pushed on, not back.
    goal_centre = np.array([0.5 * pitch.length + config.ball_diameter, 0.0])
    to_goal = goal_centre - believed[:, :2]
    odometry_goal = wrap_angle(np.arctan2(to_goal[:, 1], to_goal[:, 0]) - believed[:, 2])
    seen_goal = _seen_goal_bearing(percept, description)
    trusted = np.isfinite(seen_goal) & (
        np.abs(wrap_angle(seen_goal - odometry_goal)) < config.goal_trust
    )
    goal_bearing = np.where(trusted, seen_goal, odometry_goal)

    push = push_directions(np.nan_to_num(ball.position), goal_centre, description, pitch, config)
    push = np.where(ball.known[:, np.newaxis], push, np.nan)
    ball_to_goal = wrap_angle(np.arctan2(push[:, 1], push[:, 0]) - believed[:, 2])
    target, arrived = approach_targets(believed, ball.position, push, config, description, pitch)
    alignment = np.abs(wrap_angle(ball_to_goal - ball.bearing))

    front_contact, front_obstacle, rear_obstacle, obstacle_side = _obstacles(
        observation, ball, description, config
    )
    n = len(believed)
    if opponent is None:
        opponent = (np.full((n, 2), np.nan), np.full(n, np.inf))
    robot = believed[:, :2]
    with np.errstate(invalid="ignore"):
        near_wall = off_pitch(robot, description.body_radius + config.wedge_margin, pitch) > 0
        to_ball = np.nan_to_num(ball.position) - robot
        off_line = np.abs(
            wrap_angle(
                np.arctan2(to_ball[:, 1], to_ball[:, 0]) - np.arctan2(push[:, 1], push[:, 0])
            )
        )
        wedged = (
            ball.known
            & near_wall
            & (np.linalg.norm(to_ball, axis=1) < config.wedge_distance)
            & (off_line > config.dribble_alignment)
        )
    return Situation(
        time=float(observation.time),
        speed=np.nan_to_num(pose.speed),
        pose=believed,
        ball=ball,
        goal_centre=goal_centre,
        goal_bearing=goal_bearing,
        goal_in_view=trusted,
        push_direction=push,
        ball_to_goal=ball_to_goal,
        alignment=alignment,
        approach_target=target,
        approach_arrived=arrived,
        front_contact=front_contact,
        front_obstacle=front_obstacle,
        rear_obstacle=rear_obstacle,
        obstacle_side=obstacle_side,
        opponent_ahead=_opponent_ahead(percept, config, description),
        zone=ball_zones(ball.position, ball.known, pitch, config),
        own_goal_ahead=own_goal_ahead(robot, ball.position, ball.known, pitch, config),
        wedged=wedged,
        opponent=opponent[0],
        opponent_age=opponent[1],
    )
