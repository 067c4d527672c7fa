"""A football player: modeling, situation, arbiter and behaviours behind one ``step``.

``Player.step(observation, percept)`` is the decision of the control loop
(:class:`linescan.control.loop.ControlLoop`): what the robot believes, which behaviour runs
(:data:`PRIORITY`, highest first) and the wheel speeds it asks for.
"""

from __future__ import annotations

from dataclasses import replace

import numpy as np

from linescan.behaviour.arbiter import Arbiter
from linescan.behaviour.behaviours import Approach, Avoid, Dribble, Search
from linescan.behaviour.config import DEFAULT_BEHAVIOUR, BehaviourConfig
from linescan.behaviour.features import ball_memory_for
from linescan.behaviour.situation import (
    ZONES,
    Situation,
    assess,
    flank_contact,
    front_contact,
    opponent_sightings,
)
from linescan.behaviour.wallplay import BackOut, Defend, Mouth, WallPush
from linescan.errors import InputError
from linescan.modeling.ball import BallBelief
from linescan.modeling.ball_track import BallTrackConfig, BallTracker
from linescan.modeling.landmarks import goal_heading_error, goal_position_fix
from linescan.modeling.odometry import Odometry, PoseBelief
from linescan.modeling.walls import into_pitch, pressing
from linescan.representations.percept import Percept
from linescan.representations.robot import (
    MotionRequest,
    Observation,
    PitchDescription,
    RobotDescription,
)

__all__ = ["BEHAVIOURS", "PRIORITY", "Player"]

#: The behaviours, highest priority first: the order the arbiter tries them in. The mouth push,
#: backing out and the push along a wall come before avoid: each drives where the IR reads a
#: wall or a post on purpose.
PRIORITY = (Mouth, BackOut, WallPush, Avoid, Dribble, Defend, Approach, Search)

#: Their names in that order: the codes of :attr:`Player.active`.
BEHAVIOURS = tuple(behaviour.name for behaviour in PRIORITY)


class Player:
    """The behaviours of B robots, each in its own attack frame.

    Parameters
    ----------
    description : RobotDescription
        The robots' nominal numbers (``Platform.description``).
    pitch : PitchDescription
        The pitch (``Platform.pitch``).
    config : BehaviourConfig
        The behaviours' tunables.
    ball_track : BallTrackConfig, optional
        Run the ball filter (:mod:`linescan.modeling.ball_track`): its track tells the search
        on which side the ball left the view.
    ball_memory : bool
        Keep the ball's position across frames by odometry (:class:`BallMemory`, the default).
        False judges each frame alone: the behaviours know the ball only while it is in view,
        and the search turns the same way every time (no ball model at all).
    keep_on_pitch : bool
        Move a believed position beyond the pitch's outline back onto it after each step
        (:func:`~linescan.modeling.walls.into_pitch`, the default). False keeps odometry's
        belief as it is: the players of the ``episodes`` data protocol, whose frames must not
        move when the behaviours are tuned.
    flank_check : bool
        Tell the ball memory which flank proximity sensors read contact, so that a pushed ball
        the recogniser labels in part is taken as filling the view
        (:func:`~linescan.modeling.ball.filling_the_view`, the default). False leaves it out:
        the ``episodes`` players, and the measurement of what it buys.

    Attributes
    ----------
    pose : PoseBelief or None
        The last believed poses.
    ball : BallBelief or None
        The last ball belief.
    situation : Situation or None
        The last situation the behaviours acted on.
    active : numpy.ndarray of int, shape (B,)
        Each robot's running behaviour, an index into :data:`BEHAVIOURS`.
    """

    def __init__(
        self,
        description: RobotDescription,
        pitch: PitchDescription,
        config: BehaviourConfig = DEFAULT_BEHAVIOUR,
        ball_track: BallTrackConfig | None = None,
        ball_memory: bool = True,
        keep_on_pitch: bool = True,
        flank_check: bool = True,
    ) -> None:
        if ball_track is not None and not isinstance(ball_track, BallTrackConfig):
            raise InputError(
                f"ball_track must be a BallTrackConfig or None; got {type(ball_track).__name__}"
            )
        #: The ball filter, when the player runs one (its track steers the search).
        self.tracker = None if ball_track is None else BallTracker(description, ball_track)
        if not isinstance(config, BehaviourConfig):
            raise InputError(f"config must be a BehaviourConfig; got {type(config).__name__}")
        self.description = description
        self.pitch = pitch
        self.config = config
        self.odometry = Odometry(description)
        self.ball_memory = ball_memory_for(description, pitch, config, keep=ball_memory)
        self.keep_on_pitch = bool(keep_on_pitch)
        self.flank_check = bool(flank_check)
        self.arbiter = Arbiter([behaviour(config, description, pitch) for behaviour in PRIORITY])
        self._pushing = [BEHAVIOURS.index(name) for name in ("mouth", "wall", "dribble")]
        self.pose: PoseBelief | None = None
        self.ball: BallBelief | None = None
        self.situation: Situation | None = None
        self.active = np.zeros(0, dtype=np.int64)
        self._dribbling = np.zeros(0, dtype=bool)
        self._opponent = np.zeros((0, 2))
        self._opponent_seen = np.zeros(0)

    def reset(self) -> None:
        """Forget everything believed: the next observation starts a new match."""
        self.odometry.reset()
        self.ball_memory.reset()
        if self.tracker is not None:
            self.tracker.reset()
        self.arbiter.reset()
        self.pose = self.ball = self.situation = None
        self.active = np.zeros(0, dtype=np.int64)
        self._dribbling = np.zeros(0, dtype=bool)
        self._opponent = np.zeros((0, 2))
        self._opponent_seen = np.zeros(0)

    @property
    def pushing(self) -> np.ndarray:
        """Whether each robot's last action was a push (dribble, wall push, mouth push): the
        robots whose front sensors, touching, hold the ball. Shape (B,)."""
        return self._dribbling.copy()

    def _believe_opponent(self, time: float, percept: Percept) -> tuple[np.ndarray, np.ndarray]:
        """The last sighting of an opponent per robot, and its age (∞: never seen)."""
        n = len(percept)
        if self._opponent_seen.shape != (n,):
            self._opponent = np.full((n, 2), np.nan)
            self._opponent_seen = np.full(n, -np.inf)
        sighting = opponent_sightings(percept, self.pose.pose, self.description)
        seen = np.all(np.isfinite(sighting), axis=1)
        self._opponent[seen] = sighting[seen]
        self._opponent_seen[seen] = time
        return self._opponent.copy(), time - self._opponent_seen

    def _travel_share(self, observation: Observation) -> np.ndarray:
        """The share of the counted travel to believe: ``slip_share`` where the body presses an
        obstacle (the last ball belief tells the ball from a wall), else 1."""
        forward = self.odometry.counted_travel(observation).mean(axis=1)
        n, cfg = len(observation), self.config
        ball = self.ball
        if ball is None or ball.position.shape[0] != n:
            distance = bearing = np.full(n, np.nan)
        else:
            distance, bearing = ball.distance, ball.bearing
        free = np.ones(n, dtype=bool)
        if self.situation is not None and len(self.situation) == n:
            free = self.situation.zone == ZONES.index("open")
        pressed = pressing(
            observation.proximity,
            forward,
            distance,
            bearing,
            self.description,
            reading=cfg.slip_reading,
            sector=cfg.front_sector,
            ball_reach=cfg.avoid_ball_distance,
            ball_radius=0.5 * cfg.ball_diameter,
            ball_free=free,
        )
        return np.where(pressed, cfg.slip_share, 1.0)

    def step(self, observation: Observation, percept: Percept) -> MotionRequest:
        """Believe, assess, choose and act for one control step.

        Parameters
        ----------
        observation : Observation
            The B robots' sensors.
        percept : Percept
            The recogniser's answer for ``observation.scanline`` (B frames).

        Returns
        -------
        MotionRequest
            Wheel speeds of shape (B, 2).
        """
        if self._dribbling.shape != (len(observation),):
            self._dribbling = np.zeros(len(observation), dtype=bool)
        if len(percept) != len(observation):
            raise InputError(f"the percept has {len(percept)} frames for {len(observation)} robots")
        self.pose = self.odometry.update(observation, self._travel_share(observation))
        # A seen goal re-anchors the heading, which drifts most when the wheels slip.
        error = goal_heading_error(
            percept, self.pose.pose, self.description, self.pitch, self.config.goal_trust
        )
        if np.isfinite(error).any():
            self.odometry.turn_by(-self.config.heading_correction * error)
            # With the heading so anchored, the posts' bearings fix the position too.
            fix = goal_position_fix(
                percept, self.odometry.pose, self.description, self.pitch, self.config.goal_trust
            )
            self.odometry.move_by(
                self.config.position_correction * (fix - self.odometry.pose[:, :2])
            )
            self.pose = replace(self.pose, pose=self.odometry.pose)
        # The wheels slip most against a wall, and odometry then believes the robot beyond it:
        # the pitch's outline bounds the body, so such a belief is pulled back onto it.
        if self.keep_on_pitch:
            believed = self.odometry.pose[:, :2]
            inside = into_pitch(believed, self.description.body_radius, self.pitch)
            if not np.array_equal(inside, believed, equal_nan=True):
                self.odometry.move_by(inside - believed)
                self.pose = replace(self.pose, pose=self.odometry.pose)
        self.ball = self.ball_memory.update(
            observation.time,
            percept,
            self.pose.pose,
            self.pose.placed,
            self.pose.turn_rate,
            # Only a robot pushing the ball holds it: others touch walls.
            touching=front_contact(observation, self.description, self.config) & self._dribbling,
            flank=(
                flank_contact(observation, self.description, self.config)
                if self.flank_check
                else None
            ),
        )
        self.situation = assess(
            observation,
            percept,
            self.pose,
            self.ball,
            self.description,
            self.pitch,
            self.config,
            opponent=self._believe_opponent(float(observation.time), percept),
        )
        if self.tracker is not None:
            self.situation = replace(
                self.situation, track=self.tracker.update(observation, percept)
            )
        speeds = self.arbiter.act(self.situation)
        self.active = self.arbiter.active.copy()
        # The pushes that hold the ball against the front sensors.
        self._dribbling = np.isin(self.active, self._pushing)
        return MotionRequest(speeds)
