"""``linescan learn``: train a PPO policy on the batched environment (the ``[rl]`` extra)."""

from __future__ import annotations

import argparse
from typing import Any


def add_parser(subparsers: argparse._SubParsersAction) -> None:
    """Register ``linescan learn``."""
    parser = subparsers.add_parser(
        "learn",
        help="train a PPO policy on the percept observation (needs the [rl] extra)",
        description=(
            "Train PPO (Stable-Baselines3) on the batched linescan/KheperaSot-v1 environment"
            " with observe='percept', export the actor to a policy JSON file that numpy runs"
            " (linescan match --conditions policy plays the shipped one) and print the"
            " training speed. Needs pip install 'linescan[rl]' (torch's CPU build)."
        ),
    )
    parser.add_argument("--out", required=True, metavar="FILE", help="the policy file (.json)")
    parser.add_argument("--png", metavar="FILE", help="draw the learning curve (.png)")
    parser.add_argument("--steps", type=int, default=2_000_000, help="environment steps")
    parser.add_argument("--envs", type=int, default=64, help="sub-environments per process")
    parser.add_argument("--processes", type=int, default=1, help="processes (default 1)")
    parser.add_argument("--seed", type=int, default=0, help="seed (default 0)")
    parser.add_argument(
        "--perceive", choices=("best", "truth"), default="best", help="percept (default best)"
    )
    parser.add_argument(
        "--move", type=float, default=5.0, help="reward per metre closed on the ball (default 5)"
    )
    parser.add_argument(
        "--time-limit", type=float, default=60.0, help="episode seconds (default 60)"
    )
    parser.add_argument("--rollout", type=int, default=128, help="steps per env per rollout")
    parser.add_argument("--batch-size", type=int, default=2048, help="minibatch (default 2048)")
    parser.add_argument("--epochs", type=int, default=5, help="passes per rollout (default 5)")
    parser.add_argument("--gamma", type=float, default=0.995, help="discount (default 0.995)")
    parser.add_argument("--lr", type=float, default=3e-4, help="learning rate (default 3e-4)")
    parser.add_argument("--quiet", "-q", action="store_true", help="no progress bar")
    parser.set_defaults(func=run)


def make_env(index: int, num_envs: int, perceive: str, spec: Any) -> Any:
    """The batched percept environment of one training process (picklable by name)."""
    from linescan.env import KheperaSotVectorEnv

    return KheperaSotVectorEnv(num_envs, observe="percept", perceive=perceive, spec=spec)


def run(args: argparse.Namespace) -> int:
    """Train, write the policy (and the curve) and print the figures."""
    import functools

    import numpy as np

    from linescan.env import EnvSpec, RewardSpec
    from linescan.training.ppo import LearnConfig, require_rl, train_ppo
    from linescan.validation import check_output

    out = check_output(args.out, "--out", (".json",))
    png = None if args.png is None else check_output(args.png, "--png", (".png",), [out])
    spec = EnvSpec(time_limit=args.time_limit, reward=RewardSpec(move=args.move))
    config = LearnConfig(
        steps=args.steps,
        envs=args.envs,
        processes=args.processes,
        seed=args.seed,
        rollout=args.rollout,
        batch_size=args.batch_size,
        epochs=args.epochs,
        gamma=args.gamma,
        learning_rate=args.lr,
    )
    require_rl()
    factory = functools.partial(make_env, num_envs=args.envs, perceive=args.perceive, spec=spec)
    result = train_ppo(factory, config, perceive=args.perceive, quiet=args.quiet)
    result.policy.save(out)
    if png is not None:
        from linescan.figures.learning import plot_learning_curve

        title = f"PPO, percept from {args.perceive}, seed {args.seed}"
        plot_learning_curve(
            result.curve_steps, result.curve_return, result.curve_scored, png, title
        )
    last = result.curve_scored[-5:]
    ended = last[np.isfinite(last)]
    share = f"{100 * float(ended.mean()):.0f} %" if ended.size else "none ended"
    print(
        f"{int(result.curve_steps[-1]) if result.curve_steps.size else 0:,} steps in"
        f" {result.seconds:.0f} s: {result.steps_per_second:,.0f} steps/s with the updates;"
        f" episodes that scored in the last 5 rollouts: {share}"
    )
    print(f"wrote {out}" + ("" if png is None else f" and {png}"))
    return 0
