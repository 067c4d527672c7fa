"""What perception gives the behaviours, as one flat vector per robot: a learned policy's input.

:class:`PerceptFeatures` turns an :class:`~linescan.representations.robot.Observation` and the
recogniser's :class:`~linescan.representations.percept.Percept` into a float32 row per robot, in
the order of :data:`PERCEPT_FEATURES`. It keeps the two beliefs the behaviours keep: the pose in
the attack frame by odometry since the last placement (:class:`~linescan.modeling.odometry.
Odometry`), which tells the attacked goal from the own goal, and the ball's last sighting
(:class:`~linescan.modeling.ball.BallMemory`, built as :class:`~linescan.behaviour.player.Player`
builds it). The same encoder feeds the Gymnasium environment's ``observe="percept"`` and
:class:`~linescan.behaviour.policy.PolicyPlayer` at match time, so that a policy sees in a match
exactly what it was trained on.

Every feature is scaled to about [-1, 1]; a bearing is radians over π (left positive), a
distance metres over the pitch's length, a position over the pitch's half length and half width.
A feature with nothing to say (the ball unseen, no goal in view) is 0, beside a 0/1 flag.
"""

from __future__ import annotations

import numpy as np

from linescan.behaviour.config import DEFAULT_BEHAVIOUR, BehaviourConfig, pixels_spanning
from linescan.labels import Label
from linescan.modeling.ball import BallBelief, BallMemory
from linescan.modeling.landmarks import label_span
from linescan.modeling.odometry import Odometry, PoseBelief, wrap_angle
from linescan.optics import pixel_edges
from linescan.representations.percept import Percept
from linescan.representations.robot import Observation, PitchDescription, RobotDescription

__all__ = [
    "BALL_AGE_SCALE",
    "PERCEIVERS",
    "PERCEPT_FEATURES",
    "PerceptFeatures",
    "ball_memory_for",
    "extent_bearing",
    "pose_features",
]

#: What a percept may come from in a learned policy's training: the ``best`` recogniser or the
#: simulator's true labels.
PERCEIVERS = ("best", "truth")

#: Seconds of ball age that map to 1 (older sightings and none at all are 1).
BALL_AGE_SCALE = 5.0

#: The names of the features, in the order of the vector's columns (the observation layout).
PERCEPT_FEATURES = (
    # The ball in this frame: in view, its bearing, its apparent width (share of the image).
    "ball_seen",
    "ball_bearing",
    "ball_width",
    # The remembered ball (BallMemory): known, bearing and distance from the robot, its place
    # in the attack frame and the age of the sighting.
    "ball_known",
    "ball_belief_bearing",
    "ball_belief_distance",
    "ball_x",
    "ball_y",
    "ball_age",
    # Goal pixels in view (either goal) and their middle's bearing.
    "goal_seen",
    "goal_bearing",
    # The goals by odometry: bearing of the attacked goal's and of the own goal's centre.
    "attack_goal_bearing",
    "own_goal_bearing",
    # Robot (opponent) pixels in view, their middle's bearing and width.
    "robot_seen",
    "robot_bearing",
    "robot_width",
    # The eight infra-red readings over their contact reading.
    "ir0",
    "ir1",
    "ir2",
    "ir3",
    "ir4",
    "ir5",
    "ir6",
    "ir7",
    # The pose by odometry in the attack frame, and the odometry's speed and turn rate.
    "x",
    "y",
    "cos_heading",
    "sin_heading",
    "speed",
    "turn_rate",
)


def ball_memory_for(
    description: RobotDescription,
    pitch: PitchDescription,
    config: BehaviourConfig = DEFAULT_BEHAVIOUR,
    keep: bool = True,
) -> BallMemory:
    """The ball memory of the behaviours' tunables (the one :class:`Player` keeps)."""
    return BallMemory(
        description,
        config.ball_diameter,
        pixels_spanning(config.ball_min_width, description.n_pixels, description.fov),
        pitch_half=(0.5 * pitch.length, 0.5 * pitch.width),
        mouth_half_width=0.5 * pitch.goal_width,
        gate=config.ball_gate,
        confirm=config.ball_confirm,
        max_turn_rate=config.sighting_turn_rate,
        vanish_time=config.ball_vanish_time,
        keep=keep,
    )


def extent_bearing(
    first: np.ndarray, last: np.ndarray, description: RobotDescription
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Seen flag, bearing of the middle (radians, left positive; 0 unseen) and width (share of
    the image; 0 unseen) of pixel runs ``first..last`` (-1 where none)."""
    first, last = np.asarray(first), np.asarray(last)
    seen = first >= 0
    edges = pixel_edges(description)
    lo = np.clip(first, 0, description.n_pixels - 1)
    hi = np.clip(last, 0, description.n_pixels - 1)
    bearing = np.where(seen, 0.5 * (edges[lo] + edges[hi + 1]), 0.0)
    width = np.where(seen, (hi - lo + 1) / description.n_pixels, 0.0)
    return seen, bearing, width


def _extent(percept: Percept, extent: np.ndarray | None, label: int) -> np.ndarray:
    """First and last pixel of a label's run, (N, 2), from the percept's extent or labels."""
    if extent is not None:
        return np.asarray(extent)
    if percept.labels is not None:
        return np.stack(label_span(np.asarray(percept.labels), label), axis=1)
    return np.full((len(percept), 2), -1)


def _bearing_to(pose: np.ndarray, x: float) -> np.ndarray:
    """Bearing (radians, left positive) of the point ``(x, 0)`` from each pose."""
    return wrap_angle(np.arctan2(-pose[:, 1], x - pose[:, 0]) - pose[:, 2])


def pose_features(pose: np.ndarray, pitch: PitchDescription) -> np.ndarray:
    """``(x, y, cos θ, sin θ)`` of attack-frame poses (B, 3), x and y over the pitch's half
    sides and clipped to [-1.5, 1.5]; NaN poses (never placed) read as the centre facing +x."""
    pose = np.where(np.isfinite(pose), pose, 0.0)
    x = np.clip(pose[:, 0] / (0.5 * pitch.length), -1.5, 1.5)
    y = np.clip(pose[:, 1] / (0.5 * pitch.width), -1.5, 1.5)
    return np.stack([x, y, np.cos(pose[:, 2]), np.sin(pose[:, 2])], axis=1)


class PerceptFeatures:
    """The feature vectors of B robots, step by step (see the module's description).

    Parameters
    ----------
    description : RobotDescription
        The robots' nominal numbers.
    pitch : PitchDescription
        The pitch.
    config : BehaviourConfig
        The behaviours' tunables (the ball memory's numbers).

    Attributes
    ----------
    pose : PoseBelief or None
        The last believed poses.
    ball : BallBelief or None
        The last ball belief.
    """

    def __init__(
        self,
        description: RobotDescription,
        pitch: PitchDescription,
        config: BehaviourConfig = DEFAULT_BEHAVIOUR,
    ) -> None:
        self.description = description
        self.pitch = pitch
        self.odometry = Odometry(description)
        self.ball_memory = ball_memory_for(description, pitch, config)
        self.pose: PoseBelief | None = None
        self.ball: BallBelief | None = None

    @property
    def size(self) -> int:
        """Length of one robot's vector: ``len(PERCEPT_FEATURES)``."""
        return len(PERCEPT_FEATURES)

    def reset(self) -> None:
        """Forget everything believed: the next observation starts a new match."""
        self.odometry.reset()
        self.ball_memory.reset()
        self.pose = self.ball = None

    def update(self, observation: Observation) -> PoseBelief:
        """Only the odometry (for the observation modes without a percept)."""
        self.pose = self.odometry.update(observation)
        return self.pose

    def encode(self, observation: Observation, percept: Percept) -> np.ndarray:
        """Take in one observation and its percept; the feature rows, (B, F) float32.

        Call it once per observation: it moves the beliefs on.
        """
        pose = self.update(observation)
        self.ball = ball = self.ball_memory.update(
            observation.time, percept, pose.pose, pose.placed, pose.turn_rate
        )
        d, pitch = self.description, self.pitch
        known = ball.known
        ball_extent = _extent(percept, percept.ball_extent, Label.BALL)
        ball_seen, ball_bearing, ball_width = extent_bearing(
            ball_extent[:, 0], ball_extent[:, 1], d
        )
        ball_seen = ball_seen & np.asarray(percept.ball_seen, dtype=bool)
        goal = _extent(percept, percept.goal_extent, Label.GOAL)
        goal_seen, goal_bearing, _ = extent_bearing(goal[:, 0], goal[:, 1], d)
        robot = _extent(percept, percept.robot_extent, Label.ROBOT)
        robot_seen, robot_bearing, robot_width = extent_bearing(robot[:, 0], robot[:, 1], d)
        at = np.where(np.isfinite(pose.pose), pose.pose, 0.0)
        position = np.where(known[:, np.newaxis], ball.position, 0.0)
        columns = [
            ball_seen,
            np.where(ball_seen, ball_bearing, 0.0) / np.pi,
            ball_width,
            known,
            np.where(known, ball.bearing, 0.0) / np.pi,
            np.clip(np.where(known, ball.distance, 0.0) / pitch.length, 0.0, 1.5),
            position[:, 0] / (0.5 * pitch.length),
            position[:, 1] / (0.5 * pitch.width),
            np.minimum(ball.age, BALL_AGE_SCALE) / BALL_AGE_SCALE,
            goal_seen,
            goal_bearing / np.pi,
            _bearing_to(at, 0.5 * pitch.length) / np.pi,
            _bearing_to(at, -0.5 * pitch.length) / np.pi,
            robot_seen,
            robot_bearing / np.pi,
            robot_width,
        ]
        prox = np.asarray(observation.proximity, dtype=np.float64) / d.proximity_max
        top_turn = 2.0 * d.max_wheel_speed / d.wheel_base
        motion = np.stack(
            [
                np.clip(pose.speed / d.max_wheel_speed, -1.5, 1.5),
                np.clip(pose.turn_rate / top_turn, -1.5, 1.5),
            ],
            axis=1,
        )
        out = np.concatenate(
            [np.stack(columns, axis=1), prox, pose_features(pose.pose, pitch), motion], axis=1
        )
        return np.nan_to_num(out, nan=0.0, posinf=0.0, neginf=0.0).astype(np.float32)
