"""Episodes of one robot against an empty goal, batched over matches: the environments' core.

Both :class:`~linescan.env.kheperasot.KheperaSotEnv` (one match) and
:class:`~linescan.env.vector.KheperaSotVectorEnv` (many matches in one batched simulator) are thin
Gymnasium wrappers over :class:`Episodes`, which knows the simulator only through
:class:`~linescan.platform.simulated.SimulatedPlatform`: observations come from the robot
interface, rewards from the platform's ``truth`` (the ball and the goals).
"""

from __future__ import annotations

import numpy as np
from gymnasium import spaces

from linescan.control.loop import ControlLoop
from linescan.env.config import EnvSpec
from linescan.errors import InputError
from linescan.platform.simulated import SimulatedPlatform
from linescan.representations.robot import MotionRequest, Observation
from linescan.validation import as_array
from linescan.world.config import DEFAULT_WORLD, WorldSpec
from linescan.world.rules import goal_outcomes

__all__ = [
    "OBSERVATIONS",
    "RENDER_MODES",
    "Episodes",
    "as_actions",
    "check_arguments",
    "observation_space",
]

#: What an observation holds: the scanline alone, or a Dict with the IR and the encoders too.
OBSERVATIONS = ("scanline", "all")

#: What ``render`` can draw besides nothing (None): the top view as an RGB array.
RENDER_MODES = ("rgb_array",)

_INT64 = np.iinfo(np.int64)


def check_arguments(
    render_mode: object, spec: object, observe: object, world: object
) -> tuple[str | None, EnvSpec, str, WorldSpec]:
    """Validate the environments' constructor arguments (one clear InputError each).

    Parameters
    ----------
    render_mode : {None, "rgb_array"}
        What ``render`` draws (:data:`RENDER_MODES`).
    spec : EnvSpec
        The episodes' numbers (it checks its own fields).
    observe : {"scanline", "all"}
        What an observation holds (:data:`OBSERVATIONS`).
    world : WorldSpec
        The simulated world.

    Returns
    -------
    (render_mode, spec, observe, world)
        As given, ``observe`` as a str.

    Raises
    ------
    InputError
        On an unknown render mode or observation, or a spec or world of another type.
    """
    if render_mode is not None and render_mode not in RENDER_MODES:
        known = " or ".join(repr(mode) for mode in RENDER_MODES)
        raise InputError(f"render_mode must be None or {known}; got {render_mode!r}")
    if not isinstance(spec, EnvSpec):
        raise InputError(f"spec must be an EnvSpec; got {type(spec).__name__}")
    if observe not in OBSERVATIONS:
        raise InputError(f"observe must be one of {', '.join(OBSERVATIONS)}; got {observe!r}")
    if not isinstance(world, WorldSpec):
        raise InputError(f"world must be a WorldSpec; got {type(world).__name__}")
    return render_mode, spec, str(observe), world


def observation_space(observe: str, world: WorldSpec = DEFAULT_WORLD) -> spaces.Space:
    """The observation space of one robot."""
    camera = world.camera
    scanline = spaces.Box(0, camera.max_level, shape=(camera.n_pixels,), dtype=np.uint8)
    if observe == "scanline":
        return scanline
    prox = world.proximity
    return spaces.Dict(
        {
            "scanline": scanline,
            "proximity": spaces.Box(0, prox.max_reading, shape=(prox.n_sensors,), dtype=np.int16),
            "encoders": spaces.Box(_INT64.min, _INT64.max, shape=(2,), dtype=np.int64),
        }
    )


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
    observe : {"scanline", "all"}
    world : WorldSpec
    """

    def __init__(self, n: int, seed: int, spec: EnvSpec, observe: str, world: WorldSpec) -> None:
        self.spec = spec
        self.observe = observe
        self.world = world
        self.platform = SimulatedPlatform(n, 1, seed=seed, kickoff=spec.kickoff, world=world)
        # The agent decides: the control loop only acts on its requests.
        self.loop = ControlLoop(self.platform)
        self.max_steps = max(1, round(spec.time_limit / world.control.period))
        self.steps = np.zeros(n, dtype=np.int64)
        self._ball_x = self.platform.truth.ball_xy[:, 0].copy()
        self._own_goals = np.zeros(n, dtype=np.int64)
        self._max_speed = world.robot.max_wheel_speed

    def observation(self, obs: Observation | None = None) -> np.ndarray | dict[str, np.ndarray]:
        """The batched observation, (N, 64) uint8 or a Dict of (N, ...) arrays."""
        obs = self.platform.observe() if obs is None else obs
        if self.observe == "scanline":
            return obs.scanline.copy()
        return {
            "scanline": obs.scanline.copy(),
            "proximity": obs.proximity.copy(),
            "encoders": obs.encoders.copy(),
        }

    def step(self, actions: object) -> tuple[object, np.ndarray, np.ndarray, np.ndarray]:
        """Drive every match one control step.

        Parameters
        ----------
        actions : array_like of float, shape (N, 2)
            Wheel speeds as shares of the top speed; clipped to [-1, 1].

        Returns
        -------
        observation, reward (N,) float64, terminated (N,) bool, truncated (N,) bool

        Raises
        ------
        InputError
            On a wrong shape or NaN / infinity.
        """
        act = np.clip(as_actions(actions, (len(self.steps), 2)), -1.0, 1.0)
        obs = self.loop.step(MotionRequest(act * self._max_speed))
        truth = self.platform.truth
        reward_spec = self.spec.reward
        scored = truth.scored.astype(np.int64)
        ball_x = truth.ball_xy[:, 0]
        reward = np.where(scored == 0, reward_spec.progress * (ball_x - self._ball_x), 0.0)
        goal, own_goal, conceded = goal_outcomes(scored, truth.own_goals[:, 0] > self._own_goals)
        reward += np.where(goal, reward_spec.goal, 0.0)
        reward += np.where(own_goal, reward_spec.own_goal, 0.0)
        reward += np.where(conceded, reward_spec.conceded, 0.0)
        self._ball_x = ball_x.copy()
        self._own_goals = truth.own_goals[:, 0].copy()
        self.steps += 1
        terminated = scored != 0
        truncated = (self.steps >= self.max_steps) & ~terminated
        return self.observation(obs), reward, terminated, truncated

    def restart(self, matches: np.ndarray) -> None:
        """New episodes in some matches (a fresh kick-off)."""
        self.platform.kick_off(matches)
        self.steps[matches] = 0
        self._ball_x[matches] = self.platform.truth.ball_xy[matches, 0]
        self._own_goals[matches] = 0
