"""The open-field behaviours: avoid, dribble, approach, search (the wall play: ``wallplay``).

Each is a small class with a ``precondition`` (may it take control now?), a ``commitment`` (once
running, does it keep control?) and ``act`` (the wheel speeds it asks for), all batched over B
robots: every method returns one value per robot, and the arbiter picks each robot's rows.
"""

from __future__ import annotations

from abc import ABC, abstractmethod

import numpy as np

from linescan.behaviour.config import BehaviourConfig
from linescan.behaviour.situation import Situation
from linescan.modeling.odometry import wrap_angle
from linescan.representations.robot import PitchDescription, RobotDescription

__all__ = [
    "Approach",
    "Avoid",
    "Behaviour",
    "Dribble",
    "Search",
    "wheel_speeds",
]


def _clip(values: np.ndarray, low: object, high: object) -> np.ndarray:
    # np.clip without its dispatch overhead: these arrays are a few robots long.
    return np.minimum(np.maximum(values, low), high)


def wheel_speeds(
    forward: np.ndarray, turn_rate: np.ndarray, description: RobotDescription
) -> np.ndarray:
    """Left and right wheel speeds of a forward speed and a turn rate, within the top speed.

    Turning has priority: when both together ask too much, the forward speed gives way.

    Parameters
    ----------
    forward : numpy.ndarray of float, shape (B,)
        Forward speed of the centre, m/s.
    turn_rate : numpy.ndarray of float, shape (B,)
        Counter-clockwise turn rate, rad/s.

    Returns
    -------
    numpy.ndarray of float, shape (B, 2)
    """
    top = description.max_wheel_speed
    spin = _clip(0.5 * description.wheel_base * turn_rate, -top, top)
    room = top - np.abs(spin)
    drive = _clip(forward, -room, room)
    return np.column_stack([drive - spin, drive + spin])


class Behaviour(ABC):
    """A behaviour of the arbiter (see the module docstring).

    Parameters
    ----------
    config : BehaviourConfig
        The tunables.
    description : RobotDescription
        The robots' nominal numbers.
    pitch : PitchDescription
        The pitch.
    """

    #: Name used in logs and match records.
    name = "behaviour"

    def __init__(
        self, config: BehaviourConfig, description: RobotDescription, pitch: PitchDescription
    ) -> None:
        self.config = config
        self.description = description
        self.pitch = pitch
        self.started = np.zeros(0)

    @abstractmethod
    def precondition(self, situation: Situation) -> np.ndarray:
        """May the behaviour take control now? Shape (B,)."""

    @abstractmethod
    def commitment(self, situation: Situation) -> np.ndarray:
        """Once running, does it keep control? Shape (B,) (looser than the precondition)."""

    def start(self, situation: Situation, starting: np.ndarray) -> None:
        """Note the robots (mask of shape (B,)) that hand control to this behaviour now."""
        if self.started.shape != (len(situation),):
            self.started = np.full(len(situation), -np.inf)
        self.started[starting] = situation.time

    @abstractmethod
    def act(self, situation: Situation) -> np.ndarray:
        """Wheel speeds for every robot, shape (B, 2), m/s."""

    def _steer(self, bearing: np.ndarray, speed: float | np.ndarray) -> np.ndarray:
        """Turn towards ``bearing`` (rad, shape (B,)), driving slower the further off it is."""
        top = self.description.max_wheel_speed
        limit = self.config.max_turn_rate
        turn = _clip(self.config.turn_gain * bearing, -limit, limit)
        forward = speed * top * np.maximum(np.cos(bearing), 0.0) ** 2
        return wheel_speeds(forward, turn, self.description)


class Avoid(Behaviour):
    """Back away from a wall or an opponent, turning away from it, for ``avoid_time``.

    Precondition: while driving forward, a front proximity sensor reads an obstacle that no near
    ball explains, or a near opponent fills the middle of the image (turning on the spot beside
    a wall needs no avoiding); a wall is not avoided while the ball believed by a wall or in a
    corner (``Situation.zone``) is nearer than ``wall_play_distance``. Commitment: for
    ``avoid_time`` seconds.
    """

    name = "avoid"

    def precondition(self, situation: Situation) -> np.ndarray:
        driving = situation.speed > self.config.avoid_speed
        # Playing a ball by a wall, the robot drives along the wall on purpose.
        with np.errstate(invalid="ignore"):
            wall_play = (situation.zone != 0) & (
                situation.ball.distance < self.config.wall_play_distance
            )
        wall = situation.front_obstacle & ~wall_play
        return driving & (wall | situation.opponent_ahead)

    def commitment(self, situation: Situation) -> np.ndarray:
        return situation.time - self.started < self.config.avoid_time

    def start(self, situation: Situation, starting: np.ndarray) -> None:
        super().start(situation, starting)
        if not hasattr(self, "_away") or self._away.shape != (len(situation),):
            self._away = np.ones(len(situation))
        self._away[starting] = -situation.obstacle_side[starting]

    def act(self, situation: Situation) -> np.ndarray:
        top = self.description.max_wheel_speed
        back = np.where(situation.rear_obstacle, 0.0, -self.config.avoid_back_speed * top)
        turn = self._away * self.config.avoid_turn * 2.0 * top / self.description.wheel_base
        return wheel_speeds(back, turn, self.description)


class Dribble(Behaviour):
    """Push the ball towards the attacked goal.

    Precondition: the ball is in view, near, straight ahead, and robot, ball and push line are
    nearly in line (or the robot stands at the approach point, which near a wall is as close to
    the line as the pitch allows). Commitment: the ball was seen lately, is still near, and the
    line holds within a looser angle (a ball held against the front sensors counts as seen for
    ``contact_time``). Neither while the own-goal guard holds (``Situation.own_goal_ahead``: the
    line from the robot through the ball runs into the goal it defends). It heads a little off
    the ball, to the side away from the goal, so that the push turns the ball towards the goal.
    """

    name = "dribble"

    def precondition(self, situation: Situation) -> np.ndarray:
        ball, cfg = situation.ball, self.config
        # At the approach point the robot is as far behind the ball as the walls let it be
        # (near a wall the point is pulled onto the pitch, off the line): it pushes from there.
        arrived = situation.approach_arrived
        with np.errstate(invalid="ignore"):
            return (
                ball.seen
                & (ball.distance < cfg.dribble_distance)
                & (np.abs(ball.bearing) < cfg.dribble_bearing)
                & ((situation.alignment < cfg.dribble_alignment) | arrived)
                & ~situation.own_goal_ahead
            )

    def commitment(self, situation: Situation) -> np.ndarray:
        ball, cfg = situation.ball, self.config
        with np.errstate(invalid="ignore"):
            # A ball pressed against the front sensors fills the image and may go unrecognised.
            held = situation.front_contact & (ball.age < cfg.contact_time)
            return (
                ((ball.age < cfg.dribble_lost_time) | held)
                & (ball.distance < cfg.dribble_exit_distance)
                & (situation.alignment < cfg.dribble_exit_alignment)
                & ~situation.own_goal_ahead
            )

    def act(self, situation: Situation) -> np.ndarray:
        ball, cfg = situation.ball, self.config
        bearing = np.nan_to_num(ball.bearing)
        # Heading off the ball away from the goal side makes the contact push it goal-wards.
        lead = _clip(
            cfg.dribble_lead * wrap_angle(np.nan_to_num(situation.ball_to_goal) - bearing),
            -cfg.dribble_max_lead,
            cfg.dribble_max_lead,
        )
        return self._steer(bearing - lead, cfg.dribble_speed)


class Approach(Behaviour):
    """Go behind the ball, on the line from the attacked goal's centre through it, and face it.

    The approach point lies ``approach_offset`` behind the ball. When the straight way there
    passes nearer the ball than ``approach_clearance``, the robot first heads for a waypoint
    beside the ball on its own side, so that it curves round the ball instead of pushing it.
    Once at the point it turns on the spot to face the ball (then dribble takes over). With
    ``look_speed`` > 0, a ball lost from view while the robot stood or turned on the spot is
    first looked for: the robot turns towards it until it is in view again. Precondition and
    commitment: the ball is believed (seen within ``ball_memory`` seconds).
    """

    name = "approach"

    def precondition(self, situation: Situation) -> np.ndarray:
        return situation.ball.known & (situation.ball.age < self.config.ball_memory)

    def commitment(self, situation: Situation) -> np.ndarray:
        return self.precondition(situation)

    def start(self, situation: Situation, starting: np.ndarray) -> None:
        super().start(situation, starting)
        # A new approach has lost nothing yet.
        self._senses(len(situation))[starting] = 0.0

    def _senses(self, n: int) -> np.ndarray:
        """The robots' look senses (0: not looking), created for n robots when needed."""
        if not hasattr(self, "_sense") or self._sense.shape != (n,):
            self._sense = np.zeros(n)
        return self._sense

    def targets(self, situation: Situation) -> tuple[np.ndarray, np.ndarray]:
        """Where each robot heads now and whether it has arrived (see :func:`approach_targets`)."""
        return situation.approach_target, situation.approach_arrived

    def act(self, situation: Situation) -> np.ndarray:
        target, arrived = self.targets(situation)
        offset = target - situation.pose[:, :2]
        bearing = wrap_angle(np.arctan2(offset[:, 1], offset[:, 0]) - situation.pose[:, 2])
        drive = self._steer(bearing, self.config.cruise_speed)
        ball_bearing = np.nan_to_num(situation.ball.bearing)
        face = self._steer(ball_bearing, 0.0)
        look = self._look(situation, ball_bearing)
        # As fast as facing it would turn, and never slower than the search sweeps.
        cfg = self.config
        turn = np.maximum(
            np.minimum(cfg.turn_gain * np.abs(ball_bearing), cfg.max_turn_rate),
            cfg.search_turn_rate,
        )
        looking = wheel_speeds(np.zeros(len(situation)), look * turn, self.description)
        return np.where(
            (look != 0)[:, np.newaxis], looking, np.where(arrived[:, np.newaxis], face, drive)
        )

    def _look(self, situation: Situation, ball_bearing: np.ndarray) -> np.ndarray:
        """The sense to turn on the spot in (+1, −1; 0: drive on), shape (B,).

        A believed ball lost from view while the robot stood or turned on the spot is looked
        for before the robot drives on: it turns towards the believed bearing (or the side the
        ball track saw it leave by) until the ball is seen, and keeps that sense, so that a ball
        rolling on is caught up with.
        """
        seen = situation.ball.seen
        # Only a ball lost while standing or turning: driving round it loses it on purpose.
        standing = np.abs(situation.speed) < self.config.look_speed
        lost = ~seen & (np.abs(ball_bearing) > 0.5 * self.description.fov) & standing
        sense = np.where(ball_bearing < 0, -1.0, 1.0)
        if situation.track is not None:
            side = situation.track.left_side.astype(float)
            sense = np.where(side != 0, side, sense)
        current = self._senses(len(situation))
        self._sense = np.where(seen, 0.0, np.where(lost & (current == 0), sense, current))
        return self._sense


class Search(Behaviour):
    """Look for the ball: sweep on the spot, then drive towards the centre spot, and again.

    It turns towards the side where the ball was last believed, or, when the player runs the ball
    track, the side the ball left the view by. Always allowed; it never holds control against
    anything else.
    """

    name = "search"

    def precondition(self, situation: Situation) -> np.ndarray:
        return np.ones(len(situation), dtype=bool)

    def commitment(self, situation: Situation) -> np.ndarray:
        return np.zeros(len(situation), dtype=bool)

    def start(self, situation: Situation, starting: np.ndarray) -> None:
        super().start(situation, starting)
        if not hasattr(self, "_direction") or self._direction.shape != (len(situation),):
            self._direction = np.ones(len(situation))
        last = np.nan_to_num(situation.ball.bearing)
        direction = np.where(last < 0, -1.0, 1.0)
        if situation.track is not None:
            # The ball track knows on which side the ball left the view: turn that way.
            side = situation.track.left_side.astype(float)
            direction = np.where(side != 0, side, direction)
        self._direction[starting] = direction[starting]

    def act(self, situation: Situation) -> np.ndarray:
        cfg = self.config
        sweep_time = cfg.search_sweep / cfg.search_turn_rate
        # Rows this behaviour does not run (never started) get phase 0; the arbiter drops them.
        elapsed = np.nan_to_num(situation.time - self.started, posinf=0.0)
        phase = elapsed % (sweep_time + cfg.search_drive_time)
        sweep = wheel_speeds(
            np.zeros(len(situation)), self._direction * cfg.search_turn_rate, self.description
        )
        to_centre = -situation.pose[:, :2]
        bearing = wrap_angle(np.arctan2(to_centre[:, 1], to_centre[:, 0]) - situation.pose[:, 2])
        # Near the centre spot any direction will do: drive on.
        bearing = np.where(np.linalg.norm(to_centre, axis=1) < cfg.approach_offset, 0.0, bearing)
        drive = self._steer(bearing, cfg.cruise_speed)
        return np.where((phase < sweep_time)[:, np.newaxis], sweep, drive)
