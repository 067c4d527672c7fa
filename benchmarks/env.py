"""Environment steps per second of ``linescan/KheperaSot-v1``: single, batched, and on 2 cores.

Run as ``python benchmarks/env.py`` on the 2-core machine. Random actions. It prints, side by
side:

- one ``KheperaSotEnv`` stepped in this process;
- ``gymnasium.vector.AsyncVectorEnv`` over 2 worker processes of single environments;
- one batched ``KheperaSotVectorEnv`` of N sub-environments in this process (one core);
- two batched ``KheperaSotVectorEnv`` of N/2 in two processes at once (both cores), counted
  together — the way to use 2 cores with the batched simulator;
- with ``--percept``, one batched ``KheperaSotVectorEnv(N, observe="percept")`` perceiving with
  the ``best`` recogniser and with the true labels, on one BLAS thread as ``linescan learn``
  runs it (the recogniser's forward pass is most of such a step).

This is a script that prints, not a test.
"""

from __future__ import annotations

import argparse
import multiprocessing as mp

import gymnasium as gym
import numpy as np

import linescan  # noqa: F401 (registers the environment)
from linescan.env import ENV_ID, KheperaSotVectorEnv
from timing import calls_per_second


def single_env(seconds: float) -> float:
    env = gym.make(ENV_ID)
    env.reset(seed=0)
    rng = np.random.default_rng(0)
    actions = rng.uniform(-1, 1, (1000, 2)).astype(np.float32)

    def step(k: int) -> None:
        _, _, terminated, truncated, _ = env.step(actions[k % 1000])
        if terminated or truncated:
            env.reset()

    return calls_per_second(step, seconds)


def async_env(seconds: float, workers: int) -> float:
    envs = gym.vector.AsyncVectorEnv([lambda: gym.make(ENV_ID) for _ in range(workers)])
    try:
        envs.reset(seed=0)
        rng = np.random.default_rng(0)
        actions = rng.uniform(-1, 1, (1000, workers, 2)).astype(np.float32)
        return workers * calls_per_second(lambda k: envs.step(actions[k % 1000]), seconds)
    finally:
        envs.close()


def batched_env(num_envs: int, seconds: float, seed: int = 0, **kwargs: str) -> float:
    envs = KheperaSotVectorEnv(num_envs, **kwargs)
    envs.reset(seed=seed)
    rng = np.random.default_rng(seed)
    actions = rng.uniform(-1, 1, (100, num_envs, 2))
    return num_envs * calls_per_second(lambda k: envs.step(actions[k % 100]), seconds)


def _worker(args: tuple[int, float, int]) -> float:
    return batched_env(*args)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=5.0, help="time per measurement")
    parser.add_argument("--num-envs", type=int, default=256, help="sub-environments, batched")
    parser.add_argument(
        "--percept", action="store_true", help="only the percept observation's rows"
    )
    args = parser.parse_args()
    if args.percept:
        percept_rows(args.num_envs, args.seconds)
        return

    one = single_env(args.seconds)
    print(f"one KheperaSotEnv, this process:            {one:9,.0f} env steps/s")
    asynchronous = async_env(args.seconds, 2)
    print(f"AsyncVectorEnv, 2 workers:                  {asynchronous:9,.0f} env steps/s")
    batch = batched_env(args.num_envs, args.seconds)
    print(f"KheperaSotVectorEnv({args.num_envs}), one core:       {batch:9,.0f} env steps/s")
    half = args.num_envs // 2
    with mp.get_context("spawn").Pool(2) as pool:
        rates = pool.map(_worker, [(half, args.seconds, 0), (half, args.seconds, 1)])
    both = sum(rates)
    print(f"2 x KheperaSotVectorEnv({half}), 2 processes: {both:9,.0f} env steps/s")
    print(
        f"ratios: batched one core / single {batch / one:.1f}x;"
        f" 2 processes batched / AsyncVectorEnv {both / asynchronous:.1f}x"
    )


def percept_rows(num_envs: int, seconds: float) -> None:
    from threadpoolctl import threadpool_limits

    rates = {}
    with threadpool_limits(1):
        for perceive in ("best", "truth"):
            rates[perceive] = batched_env(num_envs, seconds, observe="percept", perceive=perceive)
            print(
                f"KheperaSotVectorEnv({num_envs}, observe='percept', perceive={perceive!r}):"
                f" {rates[perceive]:9,.0f} env steps/s"
            )
    print(f"ratio: truth / best {rates['truth'] / rates['best']:.1f}x")


if __name__ == "__main__":
    main()
