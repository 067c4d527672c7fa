"""Stable-Baselines3 ``VecEnv`` adapters of batched Gymnasium vector environments.

Imported only by :func:`linescan.training.ppo.train_ppo`, once the ``[rl]`` extra is known to be
installed. :class:`BatchedVecEnv` hands SB3 a whole batched ``VectorEnv`` (one simulator for
every sub-environment) as one ``VecEnv``: SB3 sees ``num_envs`` environments and every step is
one batched call. :class:`SubprocBatchedVecEnv` runs one :class:`BatchedVecEnv` in each of
several processes (SB3's ``SubprocVecEnv`` pattern, each worker a batch) and joins them.

The environments reset a finished sub-environment on the next step (Gymnasium's ``NEXT_STEP``
autoreset): SB3 is told ``done`` on the step that ends an episode, with that step's observation
(the last of the episode; ``terminal_observation`` of a truncated one, which SB3 bootstraps
from). The step after, whose action the environment ignores, is the new episode's first
transition with reward 0: one idle transition per episode (1 of 1,200 in a 60-s episode).
"""

from __future__ import annotations

import multiprocessing as mp
from collections.abc import Callable
from typing import Any

import numpy as np
from stable_baselines3.common.callbacks import BaseCallback
from stable_baselines3.common.vec_env import VecEnv
from threadpoolctl import threadpool_limits

__all__ = ["BatchedVecEnv", "CurveCallback", "SubprocBatchedVecEnv", "batched_vec_env"]

#: Seeds of successive resets of one batched environment are this far apart.
_RESET_STRIDE = 1_000_003


class BatchedVecEnv(VecEnv):
    """One batched Gymnasium ``VectorEnv`` as an SB3 ``VecEnv`` (see the module's description).

    Parameters
    ----------
    env : gymnasium.vector.VectorEnv
        Box observations and actions, NEXT_STEP autoreset.
    seed : int
        Seed of the first reset (later resets: ``seed + k · 1,000,003``).
    """

    def __init__(self, env: Any, seed: int) -> None:
        self.env = env
        super().__init__(env.num_envs, env.single_observation_space, env.single_action_space)
        self._seed = seed
        self._resets = 0
        self._actions = np.zeros((env.num_envs, 2))
        self._returns = np.zeros(env.num_envs)
        self._finished: list[tuple[float, bool]] = []

    def reset(self) -> np.ndarray:
        obs, _ = self.env.reset(seed=self._seed + _RESET_STRIDE * self._resets)
        self._resets += 1
        self._returns[:] = 0.0
        return np.asarray(obs, dtype=np.float32)

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = np.asarray(actions)

    def step_wait(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[dict]]:
        obs, reward, terminated, truncated, _ = self.env.step(self._actions)
        obs = np.asarray(obs, dtype=np.float32)
        done = terminated | truncated
        self._returns += reward
        infos: list[dict] = [{} for _ in range(self.num_envs)]
        for i in np.flatnonzero(done):
            self._finished.append((float(self._returns[i]), bool(terminated[i] and reward[i] > 0)))
            self._returns[i] = 0.0
            if truncated[i]:
                infos[i] = {"TimeLimit.truncated": True, "terminal_observation": obs[i]}
        return obs, reward.astype(np.float32), done, infos

    def pop_finished(self) -> list[tuple[float, bool]]:
        """The (return, scored) of the episodes ended since the last call."""
        out, self._finished = self._finished, []
        return out

    def close(self) -> None:
        self.env.close()

    def get_attr(self, attr_name: str, indices: Any = None) -> list[Any]:
        return [getattr(self.env, attr_name)] * len(self._indices(indices))

    def set_attr(self, attr_name: str, value: Any, indices: Any = None) -> None:
        setattr(self.env, attr_name, value)

    def env_method(self, method_name: str, *args: Any, indices: Any = None, **kw: Any) -> list:
        return [getattr(self.env, method_name)(*args, **kw)] * len(self._indices(indices))

    def env_is_wrapped(self, wrapper_class: type, indices: Any = None) -> list[bool]:
        return [False] * len(self._indices(indices))

    def _indices(self, indices: Any) -> list[int]:
        if indices is None:
            return list(range(self.num_envs))
        return [indices] if isinstance(indices, int) else list(indices)


def _worker(remote: Any, make_env: Callable[[int], Any], index: int, seed: int) -> None:
    """One process's batched environment, answering the main process's commands."""
    threadpool_limits(1)
    venv = BatchedVecEnv(make_env(index), seed)
    while True:
        command, data = remote.recv()
        if command == "step":
            venv.step_async(data)
            remote.send(venv.step_wait())
        elif command == "reset":
            remote.send(venv.reset())
        elif command == "finished":
            remote.send(venv.pop_finished())
        else:
            venv.close()
            remote.close()
            return


class SubprocBatchedVecEnv(BatchedVecEnv):
    """Several processes, each stepping one batched environment, as one SB3 ``VecEnv``.

    Parameters
    ----------
    make_env : callable
        ``make_env(i)``: the i-th process's batched environment (picklable).
    processes : int
        Worker processes.
    seed : int
        Process i seeds its environment with ``seed + i``.
    """

    def __init__(self, make_env: Callable[[int], Any], processes: int, seed: int) -> None:
        context = mp.get_context("spawn")
        self._remotes, self._procs = [], []
        for i in range(processes):
            here, there = context.Pipe()
            proc = context.Process(target=_worker, args=(there, make_env, i, seed + i), daemon=True)
            proc.start()
            there.close()
            self._remotes.append(here)
            self._procs.append(proc)
        probe = make_env(0)
        self.env = probe  # render_mode and the other attributes SB3 asks for
        self._sizes = [probe.num_envs] * processes
        VecEnv.__init__(
            self, sum(self._sizes), probe.single_observation_space, probe.single_action_space
        )
        probe.close()
        self._actions = np.zeros((self.num_envs, 2))

    def reset(self) -> np.ndarray:
        for remote in self._remotes:
            remote.send(("reset", None))
        return np.concatenate([remote.recv() for remote in self._remotes])

    def step_wait(self) -> tuple[np.ndarray, np.ndarray, np.ndarray, list[dict]]:
        bounds = np.cumsum([0, *self._sizes])
        for remote, lo, hi in zip(self._remotes, bounds[:-1], bounds[1:], strict=True):
            remote.send(("step", self._actions[lo:hi]))
        parts = [remote.recv() for remote in self._remotes]
        obs, reward, done = (np.concatenate([p[k] for p in parts]) for k in range(3))
        return obs, reward, done, [info for p in parts for info in p[3]]

    def pop_finished(self) -> list[tuple[float, bool]]:
        for remote in self._remotes:
            remote.send(("finished", None))
        return [item for remote in self._remotes for item in remote.recv()]

    def close(self) -> None:
        for remote in self._remotes:
            remote.send(("close", None))
        for proc in self._procs:
            proc.join(timeout=10)


def batched_vec_env(make_env: Callable[[int], Any], processes: int, seed: int) -> BatchedVecEnv:
    """One batched environment in this process, or one per worker process."""
    if processes == 1:
        return BatchedVecEnv(make_env(0), seed)
    return SubprocBatchedVecEnv(make_env, processes, seed)


class CurveCallback(BaseCallback):
    """Counts steps for a progress bar and keeps the learning curve, one point per rollout.

    Parameters
    ----------
    venv : BatchedVecEnv
        The environments being trained on (their ended episodes).
    advance : callable
        ``advance(n)``: ``n`` more environment steps done.
    describe : callable, optional
        ``describe(text)``: the latest point of the curve, in words (for the progress bar).
    """

    def __init__(
        self,
        venv: BatchedVecEnv,
        advance: Callable[[int], None],
        describe: Callable[[str], None] | None = None,
    ) -> None:
        super().__init__(verbose=0)
        self.venv = venv
        self.advance = advance
        self.describe = describe
        self.points: list[tuple[int, float, float]] = []

    def _on_step(self) -> bool:
        self.advance(self.venv.num_envs)
        return True

    def _on_rollout_end(self) -> None:
        ended = self.venv.pop_finished()
        returns = [r for r, _ in ended]
        mean = float(np.mean(returns)) if returns else float("nan")
        scored = float(np.mean([s for _, s in ended])) if ended else float("nan")
        self.points.append((int(self.num_timesteps), mean, scored))
        if self.describe is not None:
            self.describe(f"PPO: return {mean:.2f}, scored {100 * scored:.0f} %")

    def curve(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Steps, mean return and share scored at the end of each rollout."""
        if not self.points:
            return np.zeros(0, dtype=np.int64), np.zeros(0), np.zeros(0)
        steps, returns, scored = zip(*self.points, strict=True)
        return np.array(steps, dtype=np.int64), np.array(returns), np.array(scored)
