"""Many ``KheperaSot-v1`` episodes in one batched simulator: a Gymnasium ``VectorEnv``.

``gymnasium.vector.SyncVectorEnv`` and ``AsyncVectorEnv`` step one environment (and render one
camera frame) at a time; :class:`KheperaSotVectorEnv` steps all its matches in one
:class:`~linescan.platform.simulated.SimulatedPlatform`, so that the cameras of every match are
rendered in one batched call. Sub-environments reset themselves on the step after they end
(Gymnasium's default ``NEXT_STEP`` autoreset): that step's action is ignored and it returns the
new episode's first observation with reward 0.
"""

from __future__ import annotations

from typing import Any, ClassVar

import numpy as np
from gymnasium.vector import AutoresetMode, VectorEnv
from gymnasium.vector.utils import batch_space

from linescan.env.config import EnvSpec
from linescan.env.episodes import (
    RENDER_MODES,
    Episodes,
    action_space,
    check_arguments,
    observation_space,
)
from linescan.errors import InputError
from linescan.figures.topview import top_view
from linescan.limits import LIMITS
from linescan.validation import as_count, as_seed
from linescan.world.config import DEFAULT_WORLD, WorldSpec

__all__ = ["KheperaSotVectorEnv"]

_SEED_BOUND = 2**63


class KheperaSotVectorEnv(VectorEnv):
    """``num_envs`` one-robot episodes stepped side by side in one batched simulator.

    Parameters
    ----------
    num_envs : int
        Number of sub-environments (≥ 1).
    render_mode : {None, "rgb_array"}
        ``"rgb_array"``: :meth:`render` returns a tuple of top views, one per sub-environment.
    observe, spec, world, perceive
        As :class:`~linescan.env.kheperasot.KheperaSotEnv`.
    """

    metadata: ClassVar[dict[str, Any]] = {
        "render_modes": list(RENDER_MODES),
        "autoreset_mode": AutoresetMode.NEXT_STEP,
    }

    def __init__(
        self,
        num_envs: int = 1,
        render_mode: str | None = None,
        *,
        observe: str = "scanline",
        spec: EnvSpec = EnvSpec(),  # noqa: B008 (frozen, so a shared default is safe)
        world: WorldSpec = DEFAULT_WORLD,
        perceive: str = "best",
    ) -> None:
        self.num_envs = as_count(num_envs, "num_envs", minimum=1, maximum=LIMITS.max_envs)
        checked = check_arguments(render_mode, spec, observe, world, perceive)
        self.render_mode, self.episode_spec, self.observe, self.world, self.perceive = checked
        self.single_observation_space = observation_space(self.observe, world)
        self.single_action_space = action_space()
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self._episodes: Episodes | None = None
        self._autoreset = np.zeros(self.num_envs, dtype=bool)

    def reset(
        self, *, seed: int | list[int] | None = None, options: dict[str, Any] | None = None
    ) -> tuple[Any, dict[str, Any]]:
        """Start an episode in every sub-environment; the same seed gives the same bytes.

        ``seed`` is one seed, or a list of one seed per sub-environment (Gymnasium's
        convention); a list of another length is refused.
        """
        if seed is None:
            entropy = np.random.SeedSequence().entropy
        elif isinstance(seed, list | tuple):
            if len(seed) != self.num_envs:
                raise InputError(
                    f"seed must be one seed or a list of {self.num_envs}, one per environment;"
                    f" got a list of {len(seed)}"
                )
            entropy = [as_seed(s, "seed") for s in seed]
        else:
            entropy = as_seed(seed, "seed")
        platform_seed = int(np.random.default_rng(entropy).integers(_SEED_BOUND))
        self._episodes = Episodes(
            self.num_envs,
            platform_seed,
            self.episode_spec,
            self.observe,
            self.world,
            self.perceive,
        )
        self._autoreset[:] = False
        return self._episodes.observation(), {}

    def step(self, actions: Any) -> tuple[Any, np.ndarray, np.ndarray, np.ndarray, dict]:
        """One control step of every sub-environment (batched)."""
        if self._episodes is None:
            raise InputError("call reset() before step()")
        reward, terminated, truncated = self._episodes.step(actions)
        restart = np.flatnonzero(self._autoreset)
        if restart.size:
            self._episodes.restart(restart)
            reward[restart] = 0.0
            terminated[restart] = False
            truncated[restart] = False
        self._autoreset = terminated | truncated
        return self._episodes.observation(), reward, terminated, truncated, {}

    def render(self) -> tuple[np.ndarray, ...] | None:
        """Top views of every sub-environment (``render_mode="rgb_array"``), else None."""
        if self.render_mode is None or self._episodes is None:
            return None
        truth = self._episodes.platform.truth
        return tuple(
            top_view(truth.robot_pose[i : i + 1], truth.ball_xy[i], self.world)
            for i in range(self.num_envs)
        )
