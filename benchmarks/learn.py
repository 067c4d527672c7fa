"""Training speed of ``linescan learn``: environment steps per second with PPO's updates, beside
the batched environment stepped alone.

Run as ``python benchmarks/learn.py`` on the 2-core machine (needs the ``[rl]`` extra). It
prints, side by side, for the percept observation perceived with ``best`` and with the true
labels:

- the batched ``KheperaSotVectorEnv(N, observe="percept")`` stepped alone with random actions
  (one BLAS thread, as training runs it);
- PPO (``train_ppo``, the shipped policy's numbers) on the same environment for ``--steps``
  steps, its updates included;

and the share of the environment's rate that training keeps. This is a script that prints, not
a test.
"""

from __future__ import annotations

import argparse
import functools

import numpy as np
from threadpoolctl import threadpool_limits

from linescan.cli.learn import make_env
from linescan.env import EnvSpec, RewardSpec
from linescan.training.ppo import LearnConfig, train_ppo
from timing import calls_per_second


def env_alone(num_envs: int, perceive: str, seconds: float) -> float:
    envs = make_env(0, num_envs, perceive, EnvSpec(reward=RewardSpec(move=5.0)))
    envs.reset(seed=0)
    actions = np.random.default_rng(0).uniform(-1, 1, (100, num_envs, 2))
    with threadpool_limits(1):
        return num_envs * calls_per_second(lambda k: envs.step(actions[k % 100]), seconds)


def training(num_envs: int, perceive: str, steps: int) -> float:
    spec = EnvSpec(reward=RewardSpec(move=5.0))
    factory = functools.partial(make_env, num_envs=num_envs, perceive=perceive, spec=spec)
    config = LearnConfig(steps=steps, envs=num_envs, rollout=128, batch_size=4096)
    return train_ppo(factory, config, perceive=perceive, quiet=True).steps_per_second


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--envs", type=int, default=128, help="sub-environments, batched")
    parser.add_argument("--steps", type=int, default=65_536, help="training steps per run")
    parser.add_argument("--seconds", type=float, default=10.0, help="time of the env alone")
    args = parser.parse_args()
    for perceive in ("best", "truth"):
        alone = env_alone(args.envs, perceive, args.seconds)
        trained = training(args.envs, perceive, args.steps)
        print(
            f"perceive={perceive!r}: env alone {alone:7,.0f} steps/s;"
            f" PPO with updates {trained:7,.0f} steps/s ({trained / alone:.0%} of the env's)"
        )


if __name__ == "__main__":
    main()
