"""Speed of the simulated robot: physics, sensors and rendering, one robot and batched.

Run on one core, e.g. ``taskset -c 0 python benchmarks/physics.py``. Each robot drives random
wheel speeds (a new command every 10 steps, like a behaviour that changes its mind) from a random
kick-off. For one robot the script times each part of a control step on its own (the physics
sub-steps, the proximity sensors, the camera frame) and the whole
:meth:`SimulatedPlatform.step`, and prints them as multiples of real time (one step simulates
50 ms). Batched, it prints whole platform steps per second for M matches side by side. This is a
script that prints, not a test.
"""

from __future__ import annotations

import argparse
import time
from collections.abc import Callable

import numpy as np

from linescan.platform.simulated import SimulatedPlatform
from linescan.representations.robot import MotionRequest
from linescan.world import DEFAULT_WORLD, render
from linescan.world.physics import PhysicsBatch
from linescan.world.rules import random_scene
from linescan.world.sensors import proximity_readings

PERIOD = DEFAULT_WORLD.control.period
HOLD = 10  # steps a random command is held


def commands(n_steps: int, n_robots: int, seed: int) -> np.ndarray:
    """Random wheel speeds (n_steps, n_robots, 2), each held for HOLD steps."""
    rng = np.random.default_rng(seed)
    top = DEFAULT_WORLD.robot.max_wheel_speed
    held = rng.uniform(-0.3 * top, top, (n_steps // HOLD + 1, n_robots, 2))
    return np.repeat(held, HOLD, axis=0)[:n_steps]


def per_step(run: Callable[[int], None], n_steps: int, repeat: int) -> float:
    """Best seconds per step of ``run(i)`` over ``n_steps`` steps, of ``repeat`` runs."""
    best = np.inf
    for _ in range(repeat):
        start = time.perf_counter()
        for i in range(n_steps):
            run(i)
        best = min(best, (time.perf_counter() - start) / n_steps)
    return best


def one_robot(n_steps: int, repeat: int, seed: int) -> None:
    cmd = commands(n_steps, 1, seed)
    rng = np.random.default_rng(seed)

    physics = PhysicsBatch(1)
    physics.place(*random_scene(1, 1, rng))
    t_physics = per_step(lambda i: physics.step(cmd[i], rng), n_steps, repeat)

    pose = physics.robot_pose
    ball = physics.ball_xy
    t_ir = per_step(lambda i: proximity_readings(pose, ball, None, rng), n_steps, repeat)
    turn = np.array([3.0])
    t_render = per_step(
        lambda i: render(pose, ball, turn_rate=turn, rng=rng, clamp=True), n_steps, repeat
    )

    platform = SimulatedPlatform(seed=seed, kickoff="random")
    requests = [MotionRequest(c) for c in cmd]
    t_step = per_step(lambda i: platform.step(requests[i]), n_steps, repeat)

    print(f"one robot, {n_steps} steps, best of {repeat} (one step simulates {PERIOD * 1e3:g} ms):")
    for name, t in [
        ("physics (5 sub-steps)", t_physics),
        ("proximity sensors", t_ir),
        ("camera frame (turning)", t_render),
        ("whole platform step", t_step),
    ]:
        print(f"  {name:<24} {t * 1e6:8.1f} us/step = {PERIOD / t:7.0f}x real time")
    parts = t_physics + t_ir + t_render
    print(
        f"  parts add up to {parts * 1e6:.1f} us;"
        f" the step's own bookkeeping {(t_step - parts) * 1e6:.1f} us"
    )


def batched(n_matches: int, robots: int, n_steps: int, repeat: int, seed: int) -> float:
    platform = SimulatedPlatform(n_matches, robots, seed=seed, kickoff="random")
    cmd = commands(n_steps, platform.n_robots, seed)
    requests = [MotionRequest(c) for c in cmd]
    t = per_step(lambda i: platform.step(requests[i]), n_steps, repeat)
    print(
        f"batched: {n_matches} matches x {robots} robot(s): {t * 1e3:.2f} ms/step ="
        f" {1 / t:,.0f} platform steps/s = {n_matches / t:,.0f} match-steps/s"
        f" = {platform.n_robots / t:,.0f} robot-steps/s"
        f" ({platform.n_robots * PERIOD / t:,.0f}x real time summed over robots)"
    )
    return t


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=400, help="steps timed for one robot")
    parser.add_argument("--matches", type=int, default=100)
    parser.add_argument("--batch-steps", type=int, default=40)
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()

    one_robot(args.steps, args.repeat, args.seed)
    single = SimulatedPlatform(seed=args.seed, kickoff="random")
    requests = [MotionRequest(c) for c in commands(args.steps, 1, args.seed)]
    t_one = per_step(lambda i: single.step(requests[i]), args.steps, args.repeat)
    t_batch = batched(args.matches, 1, args.batch_steps, args.repeat, args.seed)
    batched(args.matches, 2, args.batch_steps, args.repeat, args.seed)
    print(
        f"batched / one-at-a-time speed ratio, 1 robot per match: "
        f"{t_one * args.matches / t_batch:.1f}x"
    )


if __name__ == "__main__":
    main()
