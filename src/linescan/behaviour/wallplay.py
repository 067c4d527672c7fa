"""Play where the walls are: the ball in the goal mouth, against a side wall, in a corner; and
the defence of the own goal.

Each is a :class:`~linescan.behaviour.behaviours.Behaviour` of the arbiter, batched over B robots
and reading only the :class:`~linescan.behaviour.situation.Situation` (camera, IR, odometry and
the beliefs made from them):

* :class:`Mouth` — a ball in the attacked goal's mouth is pushed straight over the line from
  where it lies, without stopping for the posts and the goal's back that the IR reads;
* :class:`BackOut` — a robot wedged between the ball and a wall (in a corner, or by the wall
  after the ball ran off along it) backs out past the ball, so that the approach takes it from
  the open side;
* :class:`WallPush` — a ball against a wall or in a corner is pushed along the wall from the
  tight approach point, heading at the ball turned a little away from the wall, which keeps
  the ball on its line;
* :class:`Defend` — when an opponent is believed nearer the ball, the robot goes between the
  ball and the goal it defends.
"""

from __future__ import annotations

import numpy as np

from linescan.behaviour.behaviours import Behaviour, Dribble, wheel_speeds
from linescan.behaviour.situation import ZONES, Situation
from linescan.modeling.odometry import wrap_angle

__all__ = ["BackOut", "Defend", "Mouth", "WallPush"]


def _bearing_to(situation: Situation, points: np.ndarray) -> np.ndarray:
    """Bearing of points (B, 2) from each robot's heading, radians."""
    offset = points - situation.pose[:, :2]
    return wrap_angle(np.arctan2(offset[:, 1], offset[:, 0]) - situation.pose[:, 2])


class Mouth(Dribble):
    """Push a ball in the attacked goal's mouth straight over the line from where it lies.

    Precondition: the ball is believed in the mouth (``Situation.zone``), seen within
    ``contact_time``, nearer than ``dribble_distance``, and the robot stands behind it (at least
    half ``approach_offset`` short of it along x) on its push line (straight in,
    :func:`~linescan.behaviour.situation.push_directions`) within ``dribble_alignment``.
    Commitment: for ``mouth_time`` while the ball is believed near: the
    posts and the goal's back read as obstacles, and avoiding them left the ball on the line.
    It pushes as dribble does (heading a little off the ball, away from the goal side).
    """

    name = "mouth"

    def precondition(self, situation: Situation) -> np.ndarray:
        ball, cfg = situation.ball, self.config
        with np.errstate(invalid="ignore"):
            return (
                (situation.zone == ZONES.index("mouth"))
                & (ball.age < cfg.contact_time)
                & (ball.distance < cfg.dribble_distance)
                & (situation.alignment < cfg.dribble_alignment)
                # Behind it: a robot beside the ball by the end wall would push it along the line.
                & (situation.pose[:, 0] < ball.position[:, 0] - 0.5 * cfg.approach_offset)
            )

    def commitment(self, situation: Situation) -> np.ndarray:
        with np.errstate(invalid="ignore"):
            near = situation.ball.distance < self.config.dribble_exit_distance
        return near & (situation.time - self.started < self.config.mouth_time)


class BackOut(Behaviour):
    """Get out from between the ball and a wall, towards the open side.

    Precondition: ``Situation.wedged`` (the body near a wall, the ball near, the robot off its
    push line) and the rear sensors clear. Commitment: for ``back_time``, unless the rear
    sensors read a wall. It drives towards the approach target (the open side of the ball):
    forwards when the target lies ahead, else backwards, turning the rear towards it, at
    ``avoid_back_speed``; then the approach curves round the ball from there.
    """

    name = "back-out"

    def precondition(self, situation: Situation) -> np.ndarray:
        return situation.wedged & ~situation.rear_obstacle

    def commitment(self, situation: Situation) -> np.ndarray:
        running = situation.time - self.started < self.config.back_time
        return running & ~situation.rear_obstacle

    def act(self, situation: Situation) -> np.ndarray:
        cfg, top = self.config, self.description.max_wheel_speed
        # Out towards where the approach heads (the open side): forwards when that lies ahead,
        # else backwards, turning the rear towards it.
        bearing = _bearing_to(situation, situation.approach_target)
        ahead = np.abs(bearing) <= 0.5 * np.pi
        error = np.where(ahead, bearing, wrap_angle(bearing - np.pi))
        limit = cfg.max_turn_rate
        turn = np.clip(cfg.turn_gain * error, -limit, limit)
        speed = cfg.avoid_back_speed * top * np.cos(error) ** 2
        return wheel_speeds(np.where(ahead, speed, -speed), turn, self.description)


class WallPush(Behaviour):
    """Push a ball against a wall (or in a corner) along the wall, heading on the push line.

    Precondition: the ball is believed against a side wall or in a corner (``Situation.zone``),
    seen within ``contact_time``, nearer than ``dribble_distance``, the robot at the approach
    point or on the push line within ``dribble_alignment``, and the own-goal guard clear.
    Commitment: the ball believed within ``wall_exit_distance`` and within ``front_sector`` of the
    heading, on the line within ``dribble_exit_alignment``, the guard clear. It heads at the
    ball as the camera sees it, turned ``wall_lean`` away from the wall, instead of dribble's
    lead: the wall keeps the ball on its line, and heading into the wall (dribble's lead, or
    steering on odometry's heading, which drifts while the body rubs the wall) pinned robot
    and ball against it.
    """

    name = "wall"

    def precondition(self, situation: Situation) -> np.ndarray:
        ball, cfg = situation.ball, self.config
        by_wall = (situation.zone == ZONES.index("wall")) | (
            situation.zone == ZONES.index("corner")
        )
        with np.errstate(invalid="ignore"):
            return (
                by_wall
                & (ball.age < cfg.contact_time)
                & (ball.distance < cfg.dribble_distance)
                & (np.abs(ball.bearing) < cfg.dribble_bearing)
                & ((situation.alignment < cfg.dribble_alignment) | situation.approach_arrived)
                & ~situation.own_goal_ahead
            )

    def commitment(self, situation: Situation) -> np.ndarray:
        ball, cfg = situation.ball, self.config
        with np.errstate(invalid="ignore"):
            return (
                (ball.age < cfg.contact_time)
                & (ball.distance < cfg.wall_exit_distance)
                & (np.abs(ball.bearing) < cfg.front_sector)
                & (situation.alignment < cfg.dribble_exit_alignment)
                & ~situation.own_goal_ahead
            )

    def act(self, situation: Situation) -> np.ndarray:
        cfg = self.config
        # At the ball as the camera sees it (odometry's heading drifts while the body rubs
        # the wall), turned a little away from the wall.
        line = np.nan_to_num(situation.ball.bearing)
        # The wall's side: the side of the ball's y in the attack frame, seen along the push
        # (left positive).
        push = np.nan_to_num(situation.push_direction)
        ball_y = np.nan_to_num(situation.ball.position[:, 1])
        wall_side = np.sign(push[:, 0] * ball_y) * np.where(np.abs(push[:, 0]) > 0.5, 1.0, 0.0)
        return self._steer(line - cfg.wall_lean * wall_side, cfg.dribble_speed)


class Defend(Behaviour):
    """Go between the ball and the goal the robot defends while an opponent is nearer the ball.

    Precondition: the ball believed (within ``ball_memory``), an opponent seen within
    ``opponent_memory`` and believed nearer the ball than the robot by ``defend_margin``.
    Commitment: the same, without the margin. It drives to the point ``defend_offset`` from the
    ball towards the centre of the defended goal, then faces the ball.
    """

    name = "defend"

    def _opponent_nearer(self, situation: Situation, margin: float) -> np.ndarray:
        ball, cfg = situation.ball, self.config
        position = np.nan_to_num(ball.position)
        with np.errstate(invalid="ignore"):
            theirs = np.linalg.norm(situation.opponent - position, axis=1)
            ours = np.linalg.norm(situation.pose[:, :2] - position, axis=1)
            return (
                ball.known
                & (ball.age < cfg.ball_memory)
                & (situation.opponent_age < cfg.opponent_memory)
                & (theirs + margin < ours)
            )

    def precondition(self, situation: Situation) -> np.ndarray:
        return self._opponent_nearer(situation, self.config.defend_margin)

    def commitment(self, situation: Situation) -> np.ndarray:
        return self._opponent_nearer(situation, 0.0)

    def targets(self, situation: Situation) -> tuple[np.ndarray, np.ndarray]:
        """The guard point of each robot and whether it stands there."""
        ball = np.nan_to_num(situation.ball.position)
        own_goal = np.array([-0.5 * self.pitch.length, 0.0])
        towards = own_goal - ball
        towards /= np.maximum(np.linalg.norm(towards, axis=1, keepdims=True), 1e-9)
        point = ball + self.config.defend_offset * towards
        arrived = np.linalg.norm(point - situation.pose[:, :2], axis=1) < (
            self.config.approach_tolerance
        )
        return point, arrived

    def act(self, situation: Situation) -> np.ndarray:
        point, arrived = self.targets(situation)
        drive = self._steer(_bearing_to(situation, point), self.config.cruise_speed)
        face = self._steer(np.nan_to_num(situation.ball.bearing), 0.0)
        return np.where(arrived[:, np.newaxis], face, drive)
