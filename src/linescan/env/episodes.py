"""Episodes of one robot against an empty goal, batched over matches: the environments' core.

Both :class:`~linescan.env.kheperasot.KheperaSotEnv` (one match) and
:class:`~linescan.env.vector.KheperaSotVectorEnv` (many matches in one batched simulator) are thin
Gymnasium wrappers over :class:`Episodes`, which knows the simulator only through
:class:`~linescan.platform.simulated.SimulatedPlatform`: observations come from the robot
interface (and, with ``observe="percept"``, from what a recogniser or the true labels make of
it, through :class:`~linescan.behaviour.features.PerceptFeatures`), rewards from the platform's
``truth`` (the ball and the goals).
"""

from __future__ import annotations

import functools

import numpy as np
from gymnasium import spaces

from linescan.behaviour.features import (
    PERCEIVERS,
    PERCEPT_FEATURES,
    PerceptFeatures,
    pose_features,
)
from linescan.control.loop import ControlLoop, Perceive
from linescan.env.config import EnvSpec
from linescan.errors import InputError
from linescan.perception.base import Recogniser
from linescan.platform.simulated import MatchTruth, SimulatedPlatform
from linescan.play.match import TRUTH, fitted_recogniser, perceiver_for
from linescan.representations.robot import MotionRequest, Observation
from linescan.validation import as_array
from linescan.world.config import DEFAULT_WORLD, WorldSpec
from linescan.world.rules import goal_outcomes

__all__ = [
    "OBSERVATIONS",
    "PERCEIVERS",
    "POSE_FIELDS",
    "RENDER_MODES",
    "Episodes",
    "as_actions",
    "check_arguments",
    "observation_space",
]

#: What an observation holds: a Dict of the scanline and the odometry pose, that Dict with the
#: IR and the encoders too, or the flat feature vector of what perception gives the behaviours.
OBSERVATIONS = ("scanline", "all", "percept")

#: The columns of the ``pose`` entry: odometry since the kick-off, in the attack frame.
POSE_FIELDS = ("x", "y", "cos_heading", "sin_heading")

#: What ``render`` can draw besides nothing (None): the top view as an RGB array.
RENDER_MODES = ("rgb_array",)

#: Bound of every feature of the ``percept`` observation and of the ``pose`` entry.
FEATURE_BOUND = 1.5

_INT64 = np.iinfo(np.int64)


def check_arguments(
    render_mode: object, spec: object, observe: object, world: object, perceive: object = "best"
) -> tuple[str | None, EnvSpec, str, WorldSpec, str]:
    """Validate the environments' constructor arguments (one clear InputError each).

    Parameters
    ----------
    render_mode : {None, "rgb_array"}
        What ``render`` draws (:data:`RENDER_MODES`).
    spec : EnvSpec
        The episodes' numbers (it checks its own fields).
    observe : {"scanline", "all", "percept"}
        What an observation holds (:data:`OBSERVATIONS`).
    world : WorldSpec
        The simulated world.
    perceive : {"best", "truth"}
        What ``observe="percept"`` perceives with (:data:`PERCEIVERS`).

    Returns
    -------
    (render_mode, spec, observe, world, perceive)
        As given, ``observe`` and ``perceive`` as str.

    Raises
    ------
    InputError
        On an unknown render mode, observation or perceiver, or a spec or world of another
        type.
    """
    if render_mode is not None and render_mode not in RENDER_MODES:
        known = " or ".join(repr(mode) for mode in RENDER_MODES)
        raise InputError(f"render_mode must be None or {known}; got {render_mode!r}")
    if not isinstance(spec, EnvSpec):
        raise InputError(f"spec must be an EnvSpec; got {type(spec).__name__}")
    if observe not in OBSERVATIONS:
        raise InputError(f"observe must be one of {', '.join(OBSERVATIONS)}; got {observe!r}")
    if perceive not in PERCEIVERS:
        raise InputError(f"perceive must be one of {', '.join(PERCEIVERS)}; got {perceive!r}")
    if not isinstance(world, WorldSpec):
        raise InputError(f"world must be a WorldSpec; got {type(world).__name__}")
    return render_mode, spec, str(observe), world, str(perceive)


def observation_space(observe: str, world: WorldSpec = DEFAULT_WORLD) -> spaces.Space:
    """The observation space of one robot.

    ``"percept"``: ``Box(-1.5, 1.5, (F,), float32)`` in the order of
    :data:`~linescan.behaviour.features.PERCEPT_FEATURES`. Otherwise a Dict with the scanline
    and ``pose`` (:data:`POSE_FIELDS`, float32: x and y over the pitch's half sides, the
    heading's cosine and sine), and with ``"all"`` the IR readings and the encoders too.
    """
    if observe == "percept":
        bound = FEATURE_BOUND
        return spaces.Box(-bound, bound, shape=(len(PERCEPT_FEATURES),), dtype=np.float32)
    camera = world.camera
    entries: dict[str, spaces.Space] = {
        "scanline": spaces.Box(0, camera.max_level, shape=(camera.n_pixels,), dtype=np.uint8),
        "pose": spaces.Box(
            -FEATURE_BOUND, FEATURE_BOUND, shape=(len(POSE_FIELDS),), dtype=np.float32
        ),
    }
    if observe == "all":
        prox = world.proximity
        entries["proximity"] = spaces.Box(
            0, prox.max_reading, shape=(prox.n_sensors,), dtype=np.int16
        )
        entries["encoders"] = spaces.Box(_INT64.min, _INT64.max, shape=(2,), dtype=np.int64)
    return spaces.Dict(entries)


@functools.lru_cache(maxsize=4)
def _recogniser(method: str, world: WorldSpec) -> Recogniser | None:
    # Loaded once per process: every environment of a vector or a trainer shares it.
    return fitted_recogniser(method, world)


def as_actions(actions: object, shape: tuple[int, ...], name: str = "actions") -> np.ndarray:
    """Validate actions: finite numbers of ``shape``, as float64.

    Raises
    ------
    InputError
        Naming ``name``: not numbers (an integer too large for a float among them), a wrong
        shape, NaN or infinity.
    """
    act = as_array(actions, name, dtype=np.float64)
    if act.shape != shape:
        raise InputError(f"{name} must have shape {shape}; got {act.shape}")
    if not np.all(np.isfinite(act)):
        raise InputError(f"{name} must be finite numbers; got NaN or infinity")
    return act


def action_space() -> spaces.Box:
    """The two wheel speeds as shares of the top speed, in [-1, 1]."""
    return spaces.Box(-1.0, 1.0, shape=(2,), dtype=np.float32)


class Episodes:
    """N one-robot matches with episode counters, rewards and kick-offs.

    Parameters
    ----------
    n : int
        Matches (environments).
    seed : int
        Seed of the platform (every draw).
    spec : EnvSpec
    observe : {"scanline", "all", "percept"}
    world : WorldSpec
    perceive : {"best", "truth"}
        What ``observe="percept"`` perceives with.
    """

    def __init__(
        self,
        n: int,
        seed: int,
        spec: EnvSpec,
        observe: str,
        world: WorldSpec,
        perceive: str = "best",
    ) -> None:
        self.spec = spec
        self.observe = observe
        self.world = world
        self.platform = SimulatedPlatform(n, 1, seed=seed, kickoff=spec.kickoff, world=world)
        # The agent decides: the control loop only acts on its requests.
        self.loop = ControlLoop(self.platform)
        self.features = PerceptFeatures(self.platform.description, self.platform.pitch)
        self.perceive: Perceive | None = None
        if observe == "percept":
            recogniser = _recogniser("best" if perceive == "best" else TRUTH, world)
            self.perceive = perceiver_for(recogniser, self.platform)
        self.max_steps = max(1, round(spec.time_limit / world.control.period))
        self.steps = np.zeros(n, dtype=np.int64)
        truth = self.platform.truth
        self._ball_x = truth.ball_xy[:, 0].copy()
        self._gap = self._ball_gap(truth)
        self._own_goals = np.zeros(n, dtype=np.int64)
        self._max_speed = world.robot.max_wheel_speed

    @staticmethod
    def _ball_gap(truth: MatchTruth) -> np.ndarray:
        # Centre to centre, robot to ball: the move term's distance.
        return np.hypot(*(truth.ball_xy - truth.robot_pose[:, :2]).T)

    def observation(self) -> np.ndarray | dict[str, np.ndarray]:
        """The batched observation of the platform's latest: (N, F) float32 or a Dict of (N, ...)
        arrays. Call it once per platform observation (it moves the odometry on)."""
        obs: Observation = self.platform.observe()
        if self.perceive is not None:
            return self.features.encode(obs, self.perceive(obs))
        pose = self.features.update(obs).pose
        out = {
            "scanline": obs.scanline.copy(),
            "pose": pose_features(pose, self.platform.pitch).astype(np.float32),
        }
        if self.observe == "all":
            out["proximity"] = obs.proximity.copy()
            out["encoders"] = obs.encoders.copy()
        return out

    def step(self, actions: object) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Drive every match one control step (then ask :meth:`observation`).

        Parameters
        ----------
        actions : array_like of float, shape (N, 2)
            Wheel speeds as shares of the top speed; clipped to [-1, 1].

        Returns
        -------
        reward (N,) float64, terminated (N,) bool, truncated (N,) bool

        Raises
        ------
        InputError
            On a wrong shape or NaN / infinity.
        """
        act = np.clip(as_actions(actions, (len(self.steps), 2)), -1.0, 1.0)
        self.loop.step(MotionRequest(act * self._max_speed))
        truth = self.platform.truth
        reward_spec = self.spec.reward
        scored = truth.scored.astype(np.int64)
        ball_x = truth.ball_xy[:, 0]
        reward = np.where(scored == 0, reward_spec.progress * (ball_x - self._ball_x), 0.0)
        gap = self._ball_gap(truth)
        if reward_spec.move != 0.0:
            reward += np.where(scored == 0, reward_spec.move * (self._gap - gap), 0.0)
        goal, own_goal, conceded = goal_outcomes(scored, truth.own_goals[:, 0] > self._own_goals)
        reward += np.where(goal, reward_spec.goal, 0.0)
        reward += np.where(own_goal, reward_spec.own_goal, 0.0)
        reward += np.where(conceded, reward_spec.conceded, 0.0)
        self._ball_x = ball_x.copy()
        self._gap = gap
        self._own_goals = truth.own_goals[:, 0].copy()
        self.steps += 1
        terminated = scored != 0
        truncated = (self.steps >= self.max_steps) & ~terminated
        return reward, terminated, truncated

    def rebase(self) -> None:
        """Take the ball and the robots where they are now as the next step's reference (after
        :meth:`SimulatedPlatform.place <linescan.platform.simulated.SimulatedPlatform.place>`)."""
        truth = self.platform.truth
        self._ball_x = truth.ball_xy[:, 0].copy()
        self._gap = self._ball_gap(truth)

    def restart(self, matches: np.ndarray) -> None:
        """New episodes in some matches (a fresh kick-off)."""
        self.platform.kick_off(matches)
        self.steps[matches] = 0
        truth = self.platform.truth
        self._ball_x[matches] = truth.ball_xy[matches, 0]
        self._gap[matches] = self._ball_gap(truth)[matches]
        self._own_goals[matches] = 0
