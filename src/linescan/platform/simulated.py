"""The simulated Khepera: :class:`~linescan.representations.Platform` over the physics, batched.

:class:`SimulatedPlatform` runs M matches of K robots side by side (K = 1: one robot against an
empty goal; K = 2: 1 v 1). Robots are flattened match-major: robot ``k`` of match ``m`` is row
``m · K + k`` of every array; robot 0 of a match plays for team 0 and attacks the goal at +x,
robot 1 for team 1 and attacks −x. Each robot's ``placement`` is given in its own attack frame,
so the second team's robot sees the field turned by π, exactly as the first team's robot sees it.

One :meth:`~SimulatedPlatform.step` is one control period: the physics sub-stepped
(:class:`~linescan.world.physics.PhysicsBatch`), then the goals and kick-offs (the laws of
:mod:`linescan.world.rules`, whose :data:`~linescan.world.rules.KICKOFFS` name the kick-offs
:class:`SimulatedPlatform` takes), then the new
observation: every robot's camera frame in one :func:`~linescan.world.render.render` call (turn
rate from the body's rotation over the exposure, the other robot as its opponent), the proximity
readings and the encoders.

What a controller must not see — true poses, the ball, per-pixel labels, score and events — is on
:attr:`SimulatedPlatform.truth`, outside the interface, for evaluation and for the "perfect
perception" condition.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from linescan.errors import InputError
from linescan.representations.robot import (
    MotionRequest,
    Observation,
    PitchDescription,
    Platform,
    RobotDescription,
)
from linescan.validation import as_count, as_seed
from linescan.world.config import DEFAULT_WORLD, WorldSpec
from linescan.world.physics import PhysicsBatch
from linescan.world.render import Rendering, render
from linescan.world.rules import (
    MAX_ROBOTS_PER_MATCH,
    check_kickoff,
    check_placement,
    check_robots_per_match,
    credit_goals,
    kickoff_placement,
    kickoff_scene,
    to_attack_frame,
)
from linescan.world.sensors import Encoders, proximity_readings

__all__ = [
    "MatchTruth",
    "SimulatedPlatform",
    "pitch_description",
    "robot_description",
]


def robot_description(world: WorldSpec = DEFAULT_WORLD) -> RobotDescription:
    """What a controller of a robot of this world may know (nominal numbers)."""
    prox = world.proximity
    return RobotDescription(
        body_radius=world.robot.radius,
        wheel_base=world.robot.wheel_base,
        max_wheel_speed=world.robot.max_wheel_speed,
        pulse_length=world.odometry.pulse_length,
        control_period=world.control.period,
        proximity_angles=tuple(prox.angles),
        proximity_max=prox.max_reading,
        camera=world.camera.line,
    )


def pitch_description(world: WorldSpec = DEFAULT_WORLD) -> PitchDescription:
    """The pitch of this world as the rules give it."""
    fld = world.field
    return PitchDescription(
        length=fld.length,
        width=fld.width,
        goal_width=fld.goal_width,
        corner_cut=fld.corner_cut,
        goal_depth=fld.goal_depth,
    )


@dataclass(frozen=True, eq=False)
class MatchTruth:
    """The simulator's state after the latest step: for evaluation, never for a controller.

    Arrays over robots are match-major (B = M · K rows); over matches, M rows.

    Attributes
    ----------
    time : float
        Simulated seconds since the platform started.
    robot_pose : numpy.ndarray of float, shape (B, 3)
        Field-frame ``(x, y, θ)``, θ on [-π, π).
    robot_velocity : numpy.ndarray of float, shape (B, 3)
        ``(vx, vy, ω)``.
    ball_xy, ball_velocity : numpy.ndarray of float, shape (M, 2)
    labels : numpy.ndarray of int8, shape (B, n_pixels)
        True class of each pixel of the latest frames (at mid-exposure).
    rendering : Rendering
        The latest frames with all their ground truth (poses as rendered: clamped to contact).
    score : numpy.ndarray of int64, shape (M, 2)
        Goals credited to team 0 (ball in the goal at +x) and team 1 (goal at −x), own goals
        included.
    own_goals : numpy.ndarray of int64, shape (M, 2)
        Goals that team 0 (team 1) put into the goal it defends: the last robot to start
        touching the ball before it went in was that team's.
    scored : numpy.ndarray of int8, shape (M,)
        The goal of this step: +1 at +x, −1 at −x, 0 none (the match was then kicked off again).
    first_goal_time : numpy.ndarray of float, shape (M, 2)
        Time of each team's first goal, NaN before.
    last_touch : numpy.ndarray of int64, shape (M,)
        Robot (0 .. K-1) that last started touching the ball since the kick-off; −1 none.
    wall_collisions, robot_collisions : numpy.ndarray of int64, shape (B,)
        Contacts started with walls (with the other robot) since the start.
    stuck_time : numpy.ndarray of float, shape (B,)
        Seconds stuck (``EventSpec``).
    pushed : numpy.ndarray of bool, shape (B,)
        Robots that pushed against a wall or robot in this step.
    wheel_speeds : numpy.ndarray of float, shape (B, 2)
        Commanded wheel speeds after clipping and the acceleration limit, m/s.
    """

    time: float
    robot_pose: np.ndarray
    robot_velocity: np.ndarray
    ball_xy: np.ndarray
    ball_velocity: np.ndarray
    labels: np.ndarray
    rendering: Rendering
    score: np.ndarray
    own_goals: np.ndarray
    scored: np.ndarray
    first_goal_time: np.ndarray
    last_touch: np.ndarray
    wall_collisions: np.ndarray
    robot_collisions: np.ndarray
    stuck_time: np.ndarray
    pushed: np.ndarray
    wheel_speeds: np.ndarray


class SimulatedPlatform(Platform):
    """M simulated matches of K Kheperas behind the robot interface.

    Parameters
    ----------
    n_matches : int
        Matches M played side by side (≥ 1).
    robots_per_match : int
        K: 1 (one robot against an empty goal) or 2 (1 v 1).
    seed : int
        Drives every random draw (kick-offs, wheel slip, proximity noise, camera noise): the
        same seed gives the same bytes.
    kickoff : {"rules", "random"}
        The first kick-off of each match (:data:`linescan.world.rules.KICKOFFS`).
    camera_seed : int
        Seed of the cameras' fixed-pattern noise.
    world : WorldSpec
        Every number of the world.

    Raises
    ------
    InputError
        On a bad count, seed, kick-off name or world.
    """

    def __init__(
        self,
        n_matches: int = 1,
        robots_per_match: int = 1,
        *,
        seed: int = 0,
        kickoff: str = "rules",
        camera_seed: int = 0,
        world: WorldSpec = DEFAULT_WORLD,
    ) -> None:
        n_matches = as_count(n_matches, "n_matches", minimum=1)
        k = check_robots_per_match(robots_per_match)
        check_kickoff(kickoff)
        seed = as_seed(seed, "seed")
        self._camera_seed = as_seed(camera_seed, "camera_seed")
        if not isinstance(world, WorldSpec):
            raise InputError(f"world must be a WorldSpec; got {type(world).__name__}")
        self.world = world
        self.description = robot_description(world)
        self.pitch = pitch_description(world)
        self.seed = seed
        self.kickoff = kickoff
        self._physics = PhysicsBatch(n_matches, k, world)
        kick_s, slip_s, prox_s, cam_s = np.random.SeedSequence(seed).spawn(4)
        self._kick_rng = np.random.default_rng(kick_s)
        self._slip_rng = np.random.default_rng(slip_s)
        self._prox_rng = np.random.default_rng(prox_s)
        self._camera_rng = np.random.default_rng(cam_s)
        self._team = np.tile(np.arange(k), n_matches)
        b = n_matches * k
        self._encoders = Encoders(b, world)
        self._steps = 0
        self._score = np.zeros((n_matches, 2), dtype=np.int64)
        self._own_goals = np.zeros((n_matches, 2), dtype=np.int64)
        self._first_goal = np.full((n_matches, 2), np.nan)
        self._stuck_run = np.zeros(b)
        self._stuck_time = np.zeros(b)
        self._scored = np.zeros(n_matches, dtype=np.int8)
        self._pushed = np.zeros(b, dtype=bool)
        self._placed = np.zeros(b, dtype=bool)
        scene = kickoff_placement(kickoff, n_matches, k, self._kick_rng, world)
        self._place(np.arange(n_matches), *scene)
        self._sense(np.zeros((b, 3)), self._pose, self._ball)

    # --- the interface ----------------------------------------------------------------------

    @property
    def n_robots(self) -> int:
        """Robots B = M · K, match-major."""
        return self._physics.n_robots

    @property
    def n_matches(self) -> int:
        """Matches M."""
        return self._physics.n_matches

    @property
    def robots_per_match(self) -> int:
        """Robots K of each match."""
        return self._physics.robots_per_match

    def observe(self) -> Observation:
        """The latest observation (the same object until the next step)."""
        return self._observation

    def step(self, request: MotionRequest) -> Observation:
        """One control period of every match; the new observation.

        Parameters
        ----------
        request : MotionRequest
            Wheel speeds, shape (B, 2), m/s; clipped to ``±max_wheel_speed``.

        Raises
        ------
        InputError
            On a request that is not a MotionRequest, of the wrong shape or with NaN or infinity.
        """
        if not isinstance(request, MotionRequest):
            raise InputError(f"step needs a MotionRequest; got {type(request).__name__}")
        commanded = request.checked(self.n_robots, self.description.max_wheel_speed)
        start = self._pose
        motion = self._physics.step(commanded, self._slip_rng)
        self._steps += 1
        self._encoders.advance(motion.travel)
        self._pose, self._ball = motion.robot_pose, motion.ball_xy
        self._count_stuck(start, self._pose, motion.travel)
        self._pushed = motion.pushed
        self._placed[:] = False
        mid_pose = (motion.exposure_pose + self._pose) / 2.0
        turn = (self._pose[:, 2] - motion.exposure_pose[:, 2]) / self.world.camera.exposure_time
        mid_ball = (motion.exposure_ball + self._ball) / 2.0
        self._score_goals(motion.goal)
        kicked = np.flatnonzero(self._scored)
        if kicked.size:
            scene = kickoff_scene(kicked.size, self.robots_per_match, self._kick_rng, self.world)
            self._place(kicked, *scene)
            rows = self._rows(kicked)
            mid_pose[rows] = self._pose[rows]
            turn[rows] = 0.0
            mid_ball[kicked] = self._ball[kicked]
        limit = self.world.camera.max_blur_turn_rate
        self._sense(
            np.clip(turn, -limit, limit)[:, np.newaxis] * [0.0, 0.0, 1.0], mid_pose, mid_ball
        )
        return self._observation

    # --- outside the interface: the simulator's own controls ----------------------------------

    def place(
        self,
        robot_pose: np.ndarray,
        ball_xy: np.ndarray,
        *,
        matches: np.ndarray | None = None,
        ball_velocity: np.ndarray | None = None,
    ) -> Observation:
        """Put the robots and the ball of some matches at rest at given field-frame poses.

        The placed robots' ``placement`` rows of the returned observation (and of
        :meth:`observe` until the next step) give their poses in their attack frames.

        Parameters
        ----------
        robot_pose : array_like of float, shape (n, K, 3) (or (K, 3) for one match)
            Field-frame ``(x, y, θ)``; bodies on the playing area, not overlapping.
        ball_xy : array_like of float, shape (n, 2) (or (2,))
            Clear of every wall and robot.
        matches : array_like of int, shape (n,), optional
            Which matches (default: all, n = M).
        ball_velocity : array_like of float, shape (n, 2), optional
            The ball's velocity, m/s (default at rest).

        Raises
        ------
        InputError
            On a wrong shape, NaN, bodies off the field or overlapping, or unknown matches.
        """
        pose, ball = check_placement(robot_pose, ball_xy, self.robots_per_match, self.world)
        index = self._match_index(matches, pose.shape[0])
        velocity = None
        if ball_velocity is not None:
            velocity = np.array(ball_velocity, dtype=float).reshape(-1, 2)
            if velocity.shape != ball.shape or not np.all(np.isfinite(velocity)):
                raise InputError(f"ball_velocity must be finite with shape {ball.shape}")
        self._place(index, pose, ball, velocity)
        self._sense(np.zeros((self.n_robots, 3)), self._pose, self._ball)
        return self._observation

    def kick_off(
        self, matches: np.ndarray | None = None, *, kickoff: str | None = None
    ) -> Observation:
        """Start new episodes in some matches: a fresh kick-off, zeroed score and events.

        Parameters
        ----------
        matches : array_like of int, optional
            Which matches (default all).
        kickoff : {"rules", "random"}, optional
            Default: the platform's ``kickoff``.
        """
        kickoff = check_kickoff(self.kickoff if kickoff is None else kickoff)
        index = self._match_index(matches, None)
        scene = kickoff_placement(
            kickoff, index.size, self.robots_per_match, self._kick_rng, self.world
        )
        self._place(index, *scene)
        self._score[index] = 0
        self._own_goals[index] = 0
        self._first_goal[index] = np.nan
        rows = self._rows(index)
        self._stuck_run[rows] = 0.0
        self._stuck_time[rows] = 0.0
        self._physics.reset_events(index)
        self._sense(np.zeros((self.n_robots, 3)), self._pose, self._ball)
        return self._observation

    @property
    def truth(self) -> MatchTruth:
        """The simulator's state after the latest step (evaluation only; never a controller's).

        Built once per step, on first use; the arrays are the caller's to keep.
        """
        if self._truth is None:
            self._truth = self._snapshot()
        return self._truth

    def _snapshot(self) -> MatchTruth:
        physics = self._physics
        pose = self._pose.copy()
        pose[:, 2] = (pose[:, 2] + math.pi) % (2.0 * math.pi) - math.pi
        return MatchTruth(
            time=self._observation.time,
            robot_pose=pose,
            robot_velocity=physics.robot_velocity,
            ball_xy=self._ball.copy(),
            ball_velocity=physics.ball_velocity,
            labels=self._rendering.labels,
            rendering=self._rendering,
            score=self._score.copy(),
            own_goals=self._own_goals.copy(),
            scored=self._scored.copy(),
            first_goal_time=self._first_goal.copy(),
            last_touch=physics.last_touch,
            wall_collisions=physics.wall_collisions,
            robot_collisions=physics.robot_collisions,
            stuck_time=self._stuck_time.copy(),
            pushed=self._pushed.copy(),
            wheel_speeds=physics.wheel_speeds.copy(),
        )

    # --- the steps of a step ----------------------------------------------------------------

    def _rows(self, matches: np.ndarray) -> np.ndarray:
        k = self.robots_per_match
        return (np.asarray(matches)[:, np.newaxis] * k + np.arange(k)).reshape(-1)

    def _match_index(self, matches: object, n: int | None) -> np.ndarray:
        if matches is None:
            index = np.arange(self.n_matches)
        else:
            index = np.asarray(matches)
            if index.ndim == 0:
                index = index[np.newaxis]
            if (
                index.ndim != 1
                or not np.issubdtype(index.dtype, np.integer)
                or np.any((index < 0) | (index >= self.n_matches))
                or len(np.unique(index)) != len(index)
            ):
                raise InputError(
                    f"matches must be distinct integers in 0..{self.n_matches - 1}; got {matches!r}"
                )
        if n is not None and index.size != n:
            raise InputError(f"{n} scene(s) given for {index.size} match(es)")
        return index

    def _place(
        self,
        matches: np.ndarray,
        robot_pose: np.ndarray,
        ball_xy: np.ndarray,
        ball_velocity: np.ndarray | None = None,
    ) -> None:
        self._physics.place(robot_pose, ball_xy, matches, ball_velocity)
        rows = self._rows(matches)
        self._placed[rows] = True
        self._stuck_run[rows] = 0.0  # a placed robot starts a new run
        self._pose = self._physics.robot_pose
        self._ball = self._physics.ball_xy

    def _score_goals(self, side: np.ndarray) -> None:
        """Credit this step's goals (:func:`~linescan.world.rules.credit_goals`): ``side`` is the
        goal each ball was in during the step (:attr:`StepMotion.goal
        <linescan.world.physics.StepMotion.goal>`), ±1, 0 none."""
        self._scored = side
        if not side.any():
            return
        goals, scorer, own = credit_goals(side, self._physics.last_touch)
        defender = 1 - scorer
        self._score[goals, scorer] += 1
        self._own_goals[goals[own], defender[own]] += 1
        first = np.isnan(self._first_goal[goals, scorer])
        self._first_goal[goals[first], scorer[first]] = self._steps * self.world.control.period

    def _count_stuck(self, start: np.ndarray, end: np.ndarray, travel: np.ndarray) -> None:
        """Stuck: wheels driving, centre hardly moving; runs longer than ``stuck_after`` count."""
        events = self.world.events
        period = self.world.control.period
        commanded = np.abs(travel.mean(axis=1))
        moved = np.hypot(end[:, 0] - start[:, 0], end[:, 1] - start[:, 1])
        stuck = (commanded >= events.stuck_speed * period) & (
            moved < events.stuck_share * commanded
        )
        self._stuck_run = np.where(stuck, self._stuck_run + period, 0.0)
        counted = stuck & (self._stuck_run > events.stuck_after)
        # The step a run passes stuck_after adds the whole run; later steps add one period each.
        just_passed = self._stuck_run - period <= events.stuck_after
        self._stuck_time += np.where(counted, np.where(just_passed, self._stuck_run, period), 0.0)

    def _sense(self, turn: np.ndarray, robot_pose: np.ndarray, ball_xy: np.ndarray) -> None:
        """Render every camera, read the proximity sensors and encoders; the new observation.

        ``turn`` (B, 3) holds ω in its last column; ``robot_pose`` (B, 3) and ``ball_xy`` (M, 2)
        are the mid-exposure state the cameras see.
        """
        self._truth = None
        k = self.robots_per_match
        ball_per_robot = np.repeat(ball_xy, k, axis=0)
        if k == MAX_ROBOTS_PER_MATCH:
            # Each robot's opponent is the other robot of its match.
            opponent = robot_pose.reshape(-1, 2, 3)[:, ::-1].reshape(-1, 3)
        else:
            opponent = None
        self._rendering = render(
            robot_pose,
            ball_per_robot,
            opponent_pose=opponent,
            turn_rate=turn[:, 2],
            rng=self._camera_rng,
            camera_seed=self._camera_seed,
            clamp=True,
            world=self.world,
        )
        now = self._pose
        now_ball = np.repeat(self._ball, k, axis=0)
        others = None if opponent is None else now.reshape(-1, 2, 3)[:, ::-1, :2].reshape(-1, 1, 2)
        proximity = proximity_readings(now, now_ball, others, self._prox_rng, self.world)
        placement = np.full((self.n_robots, 3), np.nan)
        placed = self._placed
        placement[placed] = to_attack_frame(now[placed], self._team[placed])
        self._observation = Observation(
            time=self._steps * self.world.control.period,
            scanline=self._rendering.scanlines,
            proximity=proximity,
            encoders=self._encoders.counts.copy(),
            placement=placement,
        )
