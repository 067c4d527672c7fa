"""PPO from a batched vector environment with Stable-Baselines3 (the optional ``[rl]`` extra).

:func:`train_ppo` trains SB3's PPO on environments made by a factory (``linescan learn`` gives
``KheperaSotVectorEnv`` with ``observe="percept"``), each a Gymnasium ``VectorEnv`` that steps all
its sub-environments in one batched simulator. The adapter (:mod:`linescan.training.sb3_vec`)
hands SB3 the batch as it is, so stepping stays batched; with ``processes > 1`` each process
steps one batched environment. The trained actor is exported to a
:class:`~linescan.behaviour.policy.Policy` (JSON, run with numpy alone).

Stable-Baselines3 and torch are imported only inside :func:`train_ppo` (:func:`require_rl`): the
base install never needs them. The same seed and config give the same policy, byte for byte
(one torch thread, deterministic algorithms, seeded environments).
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
from threadpoolctl import threadpool_limits

from linescan.behaviour.policy import Policy
from linescan.errors import InputError
from linescan.limits import LIMITS
from linescan.progress import Progress
from linescan.validation import Count, Number, Seed, check_fields, checked

__all__ = ["RL_INSTALL", "LearnConfig", "LearnResult", "require_rl", "train_ppo"]

#: How a user installs what training needs (torch's CPU build, then the extra).
RL_INSTALL = (
    "pip install torch --index-url https://download.pytorch.org/whl/cpu"
    " && pip install 'linescan[rl]'"
)

#: A factory of batched environments: ``make(index)`` for the index-th process.
EnvFactory = Callable[[int], Any]


@dataclass(frozen=True)
class LearnConfig:
    """The numbers of one PPO training run.

    Attributes
    ----------
    steps : int
        Environment steps in all (rounded up to whole rollouts).
    envs : int
        Sub-environments of each batched environment.
    processes : int
        Processes, each stepping one batched environment of ``envs``.
    seed : int
        Seeds the environments, the network's initialisation and the minibatches.
    rollout : int
        Steps of each sub-environment per rollout (SB3's ``n_steps``).
    batch_size : int
        Transitions of one gradient step.
    epochs : int
        Passes over each rollout.
    learning_rate, gamma, gae_lambda, clip_range, ent_coef : float
        PPO's numbers (SB3's names).
    hidden : int
        Units of each of the two hidden layers (tanh) of the actor and of the critic.
    """

    steps: int = checked(2_000_000, Count(1, LIMITS.max_env_steps))
    envs: int = checked(64, Count(1, LIMITS.max_envs))
    processes: int = checked(1, Count(1, LIMITS.max_processes))
    seed: int = checked(0, Seed())
    rollout: int = checked(128, Count(2, LIMITS.max_control_steps))
    batch_size: int = checked(2048, Count(2))
    epochs: int = checked(5, Count(1, LIMITS.max_epochs))
    learning_rate: float = checked(3e-4, Number(0.0, 1.0, above=True))
    gamma: float = checked(0.99, Number(0.0, 1.0))
    gae_lambda: float = checked(0.95, Number(0.0, 1.0))
    clip_range: float = checked(0.2, Number(0.0, 1.0, above=True))
    ent_coef: float = checked(0.0, Number(0.0, 1.0))
    hidden: int = checked(64, Count(1, LIMITS.max_units))

    def __post_init__(self) -> None:
        check_fields(self)
        if self.batch_size > self.rollout * self.envs * self.processes:
            raise InputError(
                f"batch_size ({self.batch_size}) must not exceed a rollout's transitions"
                f" (rollout × envs × processes = {self.rollout * self.envs * self.processes})"
            )


@dataclass(frozen=True, eq=False)
class LearnResult:
    """What a training run gives.

    Attributes
    ----------
    policy : Policy
        The trained actor, deterministic.
    curve_steps : numpy.ndarray of int64, shape (R,)
        Environment steps done at the end of each rollout.
    curve_return : numpy.ndarray of float, shape (R,)
        Mean return of the episodes that ended in that rollout (NaN with none).
    curve_scored : numpy.ndarray of float, shape (R,)
        Share of those episodes that ended with a goal.
    steps_per_second : float
        Environment steps a second over the whole run, updates included.
    seconds : float
        Wall time of the run.
    """

    policy: Policy
    curve_steps: np.ndarray
    curve_return: np.ndarray
    curve_scored: np.ndarray
    steps_per_second: float
    seconds: float


def require_rl() -> tuple[Any, Any]:
    """torch and stable_baselines3, or one clear error naming the extra to install.

    Raises
    ------
    InputError
        When either is not installed.
    """
    try:
        import stable_baselines3
        import torch
    except ImportError as exc:
        raise InputError(
            f"training needs the [rl] extra ({exc.name} is not installed): {RL_INSTALL}"
        ) from None
    return torch, stable_baselines3


def export_policy(model: Any, perceive: str) -> Policy:
    """The deterministic actor of an SB3 PPO ``MlpPolicy``: its policy net and action net."""
    import torch

    linears = [m for m in model.policy.mlp_extractor.policy_net if isinstance(m, torch.nn.Linear)]
    linears.append(model.policy.action_net)
    weights = tuple(m.weight.detach().double().numpy().copy() for m in linears)
    biases = tuple(m.bias.detach().double().numpy().copy() for m in linears)
    return Policy(weights, biases, activation="tanh", perceive=perceive)


def train_ppo(
    make_env: EnvFactory,
    config: LearnConfig,
    perceive: str = "best",
    quiet: bool = False,
) -> LearnResult:
    """Train PPO on batched environments; the exported policy and the learning curve.

    Parameters
    ----------
    make_env : callable
        ``make_env(i)``: the i-th process's batched environment (a Gymnasium ``VectorEnv`` of
        ``config.envs`` sub-environments, NEXT_STEP autoreset). Picklable with
        ``config.processes > 1``.
    config : LearnConfig
    perceive : {"best", "truth"}
        What the environments perceive with (recorded in the policy file).
    quiet : bool
        No progress bar.

    Raises
    ------
    InputError
        When the ``[rl]`` extra is missing or the config is not a LearnConfig.
    """
    if not isinstance(config, LearnConfig):
        raise InputError(f"config must be a LearnConfig; got {type(config).__name__}")
    torch, sb3 = require_rl()
    from linescan.training.sb3_vec import CurveCallback, batched_vec_env

    torch.set_num_threads(1)
    torch.use_deterministic_algorithms(True)
    venv = batched_vec_env(make_env, config.processes, config.seed)
    per_rollout = config.rollout * venv.num_envs
    total = -(-config.steps // per_rollout) * per_rollout
    model = sb3.PPO(
        "MlpPolicy",
        venv,
        n_steps=config.rollout,
        batch_size=config.batch_size,
        n_epochs=config.epochs,
        learning_rate=config.learning_rate,
        gamma=config.gamma,
        gae_lambda=config.gae_lambda,
        clip_range=config.clip_range,
        ent_coef=config.ent_coef,
        policy_kwargs={
            "net_arch": {"pi": [config.hidden] * 2, "vf": [config.hidden] * 2},
            "activation_fn": torch.nn.Tanh,
        },
        seed=config.seed,
        device="cpu",
        verbose=0,
    )
    start = time.perf_counter()
    # One BLAS thread: the batched recogniser's small products run 3x slower on two threads of
    # a busy machine (and a thread count is part of what makes the run repeatable).
    with threadpool_limits(1), Progress(quiet=quiet) as progress:
        task = progress.add_task("PPO", total=total)
        callback = CurveCallback(
            venv,
            lambda n: progress.advance(task, n),
            lambda text: progress.describe(task, text),
        )
        try:
            model.learn(total_timesteps=total, callback=callback)
        finally:
            venv.close()
    seconds = time.perf_counter() - start
    steps, returns, scored = callback.curve()
    return LearnResult(
        policy=export_policy(model, perceive),
        curve_steps=steps,
        curve_return=returns,
        curve_scored=scored,
        steps_per_second=float(model.num_timesteps / seconds),
        seconds=seconds,
    )
