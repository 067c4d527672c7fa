"""``linescan/KheperaSot-v1``: one Khepera against an empty goal, seen through its K213 camera.

Observation: a ``Dict`` of the 64 grey levels (``scanline``, ``Box(0, 255, (64,), uint8)``) and
the odometry pose since the kick-off in the attack frame (``pose``: x, y, cos θ, sin θ), which
tells the attacked goal from the own goal; ``observe="all"`` adds the eight infra-red readings
and the two wheel encoder counters; ``observe="percept"`` is instead the flat float32 vector of
what perception gives the behaviours (:data:`~linescan.behaviour.features.PERCEPT_FEATURES`),
from the ``best`` recogniser or (``perceive="truth"``) the true labels. Action: the
two wheel speeds as shares of the top speed, ``Box(-1, 1, (2,), float32)``; values outside the
box are clipped (Gymnasium's convention for continuous actions), NaN or infinity is an
:class:`~linescan.errors.InputError`. Reward (:class:`~linescan.env.config.RewardSpec`): the
ball's progress towards the attacked goal (+x), a goal bonus, an own-goal penalty, and on
request a term for closing on the ball (``RewardSpec.move``). An episode
terminates on a goal and is truncated at ``EnvSpec.time_limit``.

Version history: v1, the observation carries the odometry pose in the attack frame (so the
default observation is a ``Dict``), ``observe="percept"``, ``RewardSpec.move``, and robots may
enter the goal boxes; v0, the scanline alone as a ``Box``, behind a barrier across each mouth.
"""

from __future__ import annotations

from typing import Any, ClassVar

import gymnasium as gym
import numpy as np

from linescan.env.config import EnvSpec
from linescan.env.episodes import (
    RENDER_MODES,
    Episodes,
    action_space,
    as_actions,
    check_arguments,
    observation_space,
)
from linescan.errors import InputError
from linescan.figures.topview import top_view
from linescan.validation import as_seed
from linescan.world.config import DEFAULT_WORLD, WorldSpec

__all__ = ["ENV_ID", "KheperaSotEnv"]

#: The id the environment is registered under on ``import linescan``.
ENV_ID = "linescan/KheperaSot-v1"

_SEED_BOUND = 2**63


class KheperaSotEnv(gym.Env):
    """One robot, one ball, an empty goal to score in.

    Parameters
    ----------
    render_mode : {None, "rgb_array"}
        ``"rgb_array"``: :meth:`render` returns a top view of the field, (H, W, 3) uint8.
    observe : {"scanline", "all", "percept"}
        A Dict with ``scanline`` and ``pose``, that Dict with ``proximity`` and ``encoders``
        too, or the flat feature vector (:data:`~linescan.behaviour.features.PERCEPT_FEATURES`).
    spec : EnvSpec
        Episode length, kick-off and reward numbers.
    world : WorldSpec
        The simulated world.
    perceive : {"best", "truth"}
        What ``observe="percept"`` perceives with: the ``best`` recogniser or the true labels.

    Raises
    ------
    InputError
        On an unknown render mode, observation or perceiver, or a bad spec or world.
    """

    metadata: ClassVar[dict[str, Any]] = {"render_modes": list(RENDER_MODES), "render_fps": 20}

    def __init__(
        self,
        render_mode: str | None = None,
        *,
        observe: str = "scanline",
        spec: EnvSpec = EnvSpec(),  # noqa: B008 (frozen, so a shared default is safe)
        world: WorldSpec = DEFAULT_WORLD,
        perceive: str = "best",
    ) -> None:
        checked = check_arguments(render_mode, spec, observe, world, perceive)
        self.render_mode, self.episode_spec, self.observe, self.world, self.perceive = checked
        self.observation_space = observation_space(self.observe, world)
        self.action_space = action_space()
        self.metadata = {**self.metadata, "render_fps": round(1.0 / world.control.period)}
        self._episodes: Episodes | None = None

    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[Any, dict[str, Any]]:
        """Start an episode; the same seed gives the same episode, byte for byte.

        Raises
        ------
        InputError
            On a seed that is not an integer in 0..``LIMITS.max_seed``.
        """
        super().reset(seed=None if seed is None else as_seed(seed, "seed"))
        platform_seed = int(self.np_random.integers(_SEED_BOUND))
        self._episodes = Episodes(
            1, platform_seed, self.episode_spec, self.observe, self.world, self.perceive
        )
        return self._first(self._episodes.observation()), self._info()

    def step(self, action: Any) -> tuple[Any, float, bool, bool, dict[str, Any]]:
        """One 50 ms control step."""
        if self._episodes is None:
            raise InputError("call reset() before step()")
        act = as_actions(action, (2,), "action")
        reward, terminated, truncated = self._episodes.step(act[np.newaxis])
        return (
            self._first(self._episodes.observation()),
            float(reward[0]),
            bool(terminated[0]),
            bool(truncated[0]),
            self._info(),
        )

    def render(self) -> np.ndarray | None:
        """The top view (``render_mode="rgb_array"``), else None."""
        if self.render_mode is None or self._episodes is None:
            return None
        truth = self._episodes.platform.truth
        return top_view(truth.robot_pose, truth.ball_xy[0], self.world)

    def _first(self, obs: Any) -> Any:
        if isinstance(obs, dict):
            return {key: value[0] for key, value in obs.items()}
        return obs[0]

    def _info(self) -> dict[str, Any]:
        truth = self._episodes.platform.truth
        return {
            "time": truth.time,
            "score": truth.score[0].copy(),
            "own_goals": int(truth.own_goals[0, 0]),
            "ball_xy": truth.ball_xy[0].copy(),
        }
