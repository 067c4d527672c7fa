"""Search trials: the same lost-ball scenes played by every arm of the player.

A trial puts the robot on the field with the ball in view, lets the player take it in for a few
frames, then makes the ball leave the view (a scripted turn away from it, or the ball rolled
out of view); from the first frame with the ball out of view the player searches on its own
percepts, and the trial's search time runs until the ball is in view again (the simulator's
truth), capped. The script takes the wheels through the control loop's ``command`` hook
(:class:`~linescan.control.loop.LoopHooks`). :mod:`linescan.evaluation.search` plays the arms
and summarises them.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from linescan.behaviour import DEFAULT_BEHAVIOUR, BehaviourConfig
from linescan.behaviour.behaviours import wheel_speeds
from linescan.control.loop import ControlLoop, LoopHooks, LoopStep
from linescan.errors import InputError
from linescan.labels import Label
from linescan.modeling.ball_track import BallTrackConfig
from linescan.modeling.odometry import wrap_angle
from linescan.perception.base import Recogniser
from linescan.platform.simulated import SimulatedPlatform
from linescan.play.match import TRUTH, Condition, fitted_recogniser, perceiver_for, player_for
from linescan.representations.robot import MotionRequest
from linescan.validation import Interval, Number, as_count, as_seed, check_fields, checked

__all__ = [
    "DEFAULT_SEARCH_TRIALS",
    "TRIAL_KINDS",
    "SearchTrialConfig",
    "TrialResults",
    "TrialScenes",
    "play_search_trials",
    "trial_scenes",
]

#: How the ball leaves the view in a trial: the robot turns away, or the ball rolls away.
TRIAL_KINDS = ("turn", "roll")


@dataclass(frozen=True)
class SearchTrialConfig:
    """The scenes and clock of :func:`linescan.evaluation.search.run_search_trials`.

    A trial puts the robot on the field with the ball in view in front of it, lets the player
    watch it for ``watch_time`` (standing still, so that its model takes the ball in), then
    makes the ball leave the view: the robot turns away on the spot (``turn``), on past the
    ball's leaving by ``overturn``, or the ball rolls away sideways (``roll``). From then (the
    ball out of view, by the simulator's truth) the player runs on its own percepts until the
    ball is in view again, or ``cap`` seconds pass.

    Attributes
    ----------
    cap : float
        Seconds of search after which a trial counts as not found (> 0).
    watch_time : float
        Seconds the robot stands and watches the ball before it leaves the view.
    leave_limit : float
        Seconds the scripted leaving may take; a trial whose ball is still in view then is left
        out (counted).
    roll_share : float
        Share of the trials where the ball rolls away (the others: the robot turns away), 0..1.
    ball_box : tuple of float
        Half length and half width (m) of the central box the ball is placed in.
    distance : tuple of float
        Range of the robot's centre to the ball's centre, m.
    bearing : float
        The ball's bearing at the start is drawn in ``±bearing``, radians (inside the view).
    turn_rate : tuple of float
        Range of the scripted turn's rate, rad/s (its side is drawn, half each way).
    overturn : tuple of float
        Range of the angle the scripted turn goes on past the ball's leaving the view, radians.
    roll_speed : tuple of float
        Range of the rolled ball's speed, m/s, across the line of sight (its side drawn).
    """

    cap: float = checked(10.0, Number(0.0, above=True))
    watch_time: float = checked(0.15, Number(0.0))
    leave_limit: float = checked(3.0, Number(0.0, above=True))
    roll_share: float = checked(0.5, Number(0.0, 1.0))
    ball_box: tuple[float, float] = checked((0.3, 0.1), Interval(0.0, ordered=False))
    distance: tuple[float, float] = checked((0.1, 0.18), Interval(0.0))
    bearing: float = checked(0.15, Number(0.0))
    turn_rate: tuple[float, float] = checked((1.0, 3.0), Interval(0.0))
    overturn: tuple[float, float] = checked((0.3, 1.5), Interval(0.0))
    roll_speed: tuple[float, float] = checked((0.25, 0.45), Interval(0.0))

    def __post_init__(self) -> None:
        check_fields(self)


DEFAULT_SEARCH_TRIALS = SearchTrialConfig()


@dataclass(frozen=True)
class TrialScenes:
    """N seeded lost-ball scenes (the same for every arm).

    Attributes
    ----------
    robot_pose : numpy.ndarray of float, shape (N, 1, 3)
        Field-frame ``(x, y, θ)`` of the robot.
    ball_xy : numpy.ndarray of float, shape (N, 2)
    kind : numpy.ndarray of int, shape (N,)
        Index into :data:`TRIAL_KINDS`.
    side : numpy.ndarray of float, shape (N,)
        +1 or −1: the turn's sense (counter-clockwise +1), or the side the ball rolls to (left +1).
    turn_rate : numpy.ndarray of float, shape (N,)
        Signed scripted turn rate, rad/s (0 for a roll).
    overturn : numpy.ndarray of float, shape (N,)
        Seconds the scripted turn goes on after the ball left the view (0 for a roll).
    ball_velocity : numpy.ndarray of float, shape (N, 2)
        The ball's start velocity, m/s (0 for a turn).
    """

    robot_pose: np.ndarray
    ball_xy: np.ndarray
    kind: np.ndarray
    side: np.ndarray
    turn_rate: np.ndarray
    ball_velocity: np.ndarray
    overturn: np.ndarray


def trial_scenes(
    n_trials: int, seed: int, config: SearchTrialConfig = DEFAULT_SEARCH_TRIALS
) -> TrialScenes:
    """Draw ``n_trials`` lost-ball scenes from ``seed`` (same seed, same scenes).

    Returns
    -------
    TrialScenes
    """
    n = as_count(n_trials, "n_trials", minimum=1)
    rng = np.random.default_rng(as_seed(seed))
    half_length, half_width = config.ball_box
    ball = rng.uniform((-half_length, -half_width), (half_length, half_width), size=(n, 2))
    # The robot looks at the ball from a random direction, the ball a little off its axis.
    approach = rng.uniform(-np.pi, np.pi, n)
    distance = rng.uniform(*config.distance, n)
    bearing = rng.uniform(-config.bearing, config.bearing, n)
    robot_xy = ball - distance[:, np.newaxis] * np.column_stack(
        (np.cos(approach), np.sin(approach))
    )
    heading = approach - bearing
    kind = (rng.random(n) < config.roll_share).astype(np.int64)
    side = np.where(rng.random(n) < 0.5, -1.0, 1.0)
    rolls = kind == TRIAL_KINDS.index("roll")
    # A rolled ball starts on the far side of the view, so that it crosses it while watched.
    bearing = np.where(rolls, -side * np.abs(bearing), bearing)
    rate = rng.uniform(*config.turn_rate, n)
    turn_rate = np.where(rolls, 0.0, side * rate)
    overturn = np.where(rolls, 0.0, rng.uniform(*config.overturn, n) / rate)
    # Across the line of sight, to the robot's left for side +1.
    across = approach + 0.5 * np.pi
    speed = np.where(rolls, side * rng.uniform(*config.roll_speed, n), 0.0)
    velocity = speed[:, np.newaxis] * np.column_stack((np.cos(across), np.sin(across)))
    return TrialScenes(
        robot_pose=np.column_stack((robot_xy, heading))[:, np.newaxis, :],
        ball_xy=ball,
        kind=kind,
        side=side,
        turn_rate=turn_rate,
        ball_velocity=velocity,
        overturn=overturn,
    )


@dataclass(frozen=True, eq=False)
class TrialResults:
    """One arm's trials.

    Attributes
    ----------
    search_time : numpy.ndarray of float, shape (N,)
        Seconds from the player's taking over (the ball out of view, the scripted turn done) to
        the ball's being in view again, at most the cap; NaN for a trial left out (the ball not
        in view at the start, or never leaving it).
    found : numpy.ndarray of bool, shape (N,)
        The ball was back in view within the cap.
    exit_side : numpy.ndarray of float, shape (N,)
        Side of the view the ball left by (truth): +1 left, −1 right, NaN when left out.
    first_turn : numpy.ndarray of float, shape (N,)
        Sense of the robot's first turn after the ball left (+1 counter-clockwise, 0 none).
    """

    search_time: np.ndarray
    found: np.ndarray
    exit_side: np.ndarray
    first_turn: np.ndarray

    @property
    def valid(self) -> np.ndarray:
        """Trials that ran: the ball was in view and then left it."""
        return np.isfinite(self.search_time)


def play_search_trials(
    condition: Condition,
    scenes: TrialScenes,
    seed: int,
    *,
    recogniser: Recogniser | None = None,
    config: SearchTrialConfig = DEFAULT_SEARCH_TRIALS,
    ball_track: BallTrackConfig | None = None,
    behaviour: BehaviourConfig = DEFAULT_BEHAVIOUR,
) -> TrialResults:
    """Play the scenes as one batch with the player of ``condition``.

    Parameters
    ----------
    condition : Condition
        The player (its ball model) and its method (``truth``: the true labels).
    scenes : TrialScenes
        From :func:`trial_scenes`.
    seed : int
        The platform's seed (slip and sensor noise), shared by the arms.
    recogniser : Recogniser, optional
        Fitted recogniser for the condition's method (default: fitted here; none for truth).
    config : SearchTrialConfig
    ball_track : BallTrackConfig, optional
        The filter, for a condition with ``ball_track`` (default filter otherwise).
    behaviour : BehaviourConfig
        The player's tunables.

    Returns
    -------
    TrialResults
    """
    if not isinstance(condition, Condition) or condition.opponent:
        raise InputError("condition must be a Condition without an opponent")
    if not isinstance(scenes, TrialScenes):
        raise InputError(f"scenes must be TrialScenes; got {type(scenes).__name__}")
    if recogniser is None and condition.method != TRUTH:
        recogniser = fitted_recogniser(condition.method)
    n = scenes.kind.shape[0]
    platform = SimulatedPlatform(n, 1, seed=as_seed(seed))
    player = player_for(condition, platform, behaviour, ball_track)
    period = platform.description.control_period
    observation = platform.place(
        scenes.robot_pose, scenes.ball_xy, ball_velocity=scenes.ball_velocity
    )
    clock = _TrialClock(scenes, period, config)
    scripted_turn = wheel_speeds(np.zeros(n), scenes.turn_rate, platform.description)
    rolls = scenes.kind == TRIAL_KINDS.index("roll")
    first_turn = np.zeros(n)

    def before(loop: ControlLoop) -> bool:
        labels = platform.truth.labels
        clock.tick((labels == Label.BALL).any(axis=1), _truth_bearing(platform))
        return bool(clock.done.all())

    def command(loop: ControlLoop, now: LoopStep) -> MotionRequest:
        speeds = now.request.wheel_speeds
        # Until the player takes over, the script drives: stand and watch, then turn away (or
        # stand while the ball rolls away).
        scripted = ~clock.searching
        still = scripted & (clock.watching | rolls)
        speeds = np.where(still[:, np.newaxis], 0.0, speeds)
        speeds = np.where((scripted & ~still)[:, np.newaxis], scripted_turn, speeds)
        # The player's first turn of its own: which way it went to look.
        own = clock.searching & (first_turn == 0)
        first_turn[own] = np.sign(speeds[own, 1] - speeds[own, 0])
        return MotionRequest(speeds)

    hooks = LoopHooks(before=before, command=command)
    perceive = perceiver_for(recogniser, platform)
    ControlLoop(platform, player, perceive, hooks, observation).run()
    return clock.results(first_turn)


class _TrialClock:
    """Per trial, in control steps: the ball leaving the view, the player taking over, the ball
    found again (−1: not yet), all judged on the simulator's truth."""

    def __init__(self, scenes: TrialScenes, period: float, config: SearchTrialConfig) -> None:
        n = scenes.kind.shape[0]
        self.period = period
        self.watch_steps = round(config.watch_time / period)
        self.leave_steps = round(config.leave_limit / period)
        self.cap_steps = round(config.cap / period)
        self.overturn_steps = np.round(scenes.overturn / period).astype(np.int64)
        self.step = -1
        self.exit_at = np.full(n, -1)
        self.left_at = np.full(n, -1)
        self.found_at = np.full(n, -1)
        self.seen_at_start = np.zeros(n, dtype=bool)
        self.exit_side = np.full(n, np.nan)
        self.done = np.zeros(n, dtype=bool)
        self._bearing = np.zeros(n)

    @property
    def watching(self) -> np.ndarray:
        """Still in the watching time (every trial alike), shape (N,)."""
        return np.full(self.exit_at.shape, self.step < self.watch_steps)

    @property
    def searching(self) -> np.ndarray:
        """The player has taken over, shape (N,)."""
        return self.left_at >= 0

    def tick(self, in_view: np.ndarray, bearing: np.ndarray) -> None:
        """Take in one frame's truth: the ball in view (N,) and its bearing (N,), radians."""
        self.step += 1
        step = self.step
        if step == self.watch_steps:
            self.seen_at_start = in_view.copy()
        exiting = (step >= self.watch_steps) & (self.exit_at < 0) & ~in_view & self.seen_at_start
        # It left by the side where it was last in view.
        self.exit_side[exiting] = np.sign(self._bearing[exiting])
        self.exit_at[exiting] = step
        self._bearing = bearing
        taking_over = (
            (self.exit_at >= 0) & ~self.searching & (step - self.exit_at >= self.overturn_steps)
        )
        self.left_at[taking_over] = step
        searched = step - self.left_at
        waiting = self.searching & (self.found_at < 0)
        found = waiting & in_view & (searched > 0) & (searched <= self.cap_steps)
        self.found_at[found] = step
        capped = waiting & ~found & (searched >= self.cap_steps)
        never_left = (self.exit_at < 0) & (step > self.watch_steps + self.leave_steps)
        unseen = (step >= self.watch_steps) & ~self.seen_at_start
        self.done = (self.found_at >= 0) | capped | never_left | unseen

    def results(self, first_turn: np.ndarray) -> TrialResults:
        """The trials' figures; a trial whose ball was not in view, or never left it, is NaN."""
        valid = self.seen_at_start & self.searching
        found = valid & (self.found_at >= 0)
        elapsed = np.where(found, self.found_at - self.left_at, self.cap_steps) * self.period
        return TrialResults(
            search_time=np.where(valid, elapsed, np.nan),
            found=found,
            exit_side=np.where(valid, self.exit_side, np.nan),
            first_turn=np.where(valid, first_turn, 0.0),
        )


def _truth_bearing(platform: SimulatedPlatform) -> np.ndarray:
    """The ball's true bearing from each robot, radians in (−π, π], shape (M,)."""
    truth = platform.truth
    pose = truth.robot_pose
    offset = truth.ball_xy - pose[:, :2]
    return wrap_angle(np.arctan2(offset[:, 1], offset[:, 0]) - pose[:, 2])
