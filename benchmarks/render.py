"""Speed of :func:`linescan.world.render`: batched frames per second, and against one at a time.

Run on one core, e.g. ``taskset -c 0 python benchmarks/render.py``. The scene mix is that of the
benchmark's ``large-test``: random poses (body ≥ 0.03 m from the walls), about 75 % of frames with
the ball placed in or near the field of view (about 63 % of all frames see it), the rest with the
ball elsewhere on the field or absent, and about 40 % taken while turning at |ω| up to 4 rad/s
(motion blur on). The one-at-a-time rate is measured on a sample of frames and extrapolated.
This is a script that prints, not a test.
"""

from __future__ import annotations

import argparse
import math
import time

import numpy as np

from linescan.world import (
    DEFAULT_WORLD,
    field_contains,
    render,
    sample_ball_positions,
    sample_robot_poses,
)

IN_VIEW_SHARE = 0.75
NO_BALL_SHARE = 0.10  # of all frames, taken from those not placed in view
TURNING_SHARE = 0.40
MAX_TURN_RATE = 4.0  # rad/s
VIEW_HALF_ANGLE = math.radians(20.0)  # a little wider than the 18° half field of view
BALL_RANGE = (0.06, 0.9)  # metres from the robot's centre


def scene_mix(n: int, seed: int) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Poses (n, 3), balls (n, 2) with NaN rows, turn rates (n,), like the large-test set."""
    rng = np.random.default_rng(seed)
    world = DEFAULT_WORLD
    pose = sample_robot_poses(n, rng, world)
    ball = sample_ball_positions(n, rng, world, avoid=pose)
    in_view = in_view_all = np.flatnonzero(rng.random(n) < IN_VIEW_SHARE)
    # Ball ahead of the robot; frames whose draw lands off the field keep their uniform ball.
    for _ in range(8):
        bearing = pose[in_view, 2] + rng.uniform(-VIEW_HALF_ANGLE, VIEW_HALF_ANGLE, in_view.size)
        reach = rng.uniform(*BALL_RANGE, in_view.size)
        cand = pose[in_view, :2] + reach[:, None] * np.column_stack(
            [np.cos(bearing), np.sin(bearing)]
        )
        ok = field_contains(cand, world.ball.radius, world) & (
            reach >= world.ball.radius + world.robot.radius
        )
        ball[in_view[ok]] = cand[ok]
        in_view = in_view[~ok]
    placed = np.zeros(n, dtype=bool)
    placed[in_view_all] = True
    placed[in_view] = False  # the few whose ball never landed on the field
    ball[~placed & (rng.random(n) < NO_BALL_SHARE / (1 - IN_VIEW_SHARE))] = np.nan
    turning = rng.random(n) < TURNING_SHARE
    omega = np.where(turning, rng.uniform(-MAX_TURN_RATE, MAX_TURN_RATE, n), 0.0)
    return pose, ball, omega


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=100_000)
    parser.add_argument("--single", type=int, default=2_000, help="frames rendered one by one")
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()

    pose, ball, omega = scene_mix(args.frames, args.seed)
    render(pose[:100], ball[:100], turn_rate=omega[:100], rng=1)  # warm caches
    times = []
    for _ in range(args.repeat):
        start = time.perf_counter()
        out = render(pose, ball, turn_rate=omega, rng=args.seed)
        times.append(time.perf_counter() - start)
    best = min(times)
    median = float(np.median(times))
    seen = np.mean(out.ball_extent[:, 0] >= 0)
    print(
        f"batched: {args.frames} frames, best of {args.repeat}: {best:.3f} s"
        f" = {args.frames / best:,.0f} frames/s; median {args.frames / median:,.0f} frames/s"
        f" (all runs: {', '.join(f'{t:.3f}' for t in times)} s)"
    )
    print(
        f"  mix: ball seen in {seen:.0%} of frames, turning in {np.mean(omega != 0):.0%},"
        f" goal seen in {np.mean(out.goal_extent[:, 0] >= 0):.0%}"
    )

    k = min(args.single, args.frames)
    start = time.perf_counter()
    for i in range(k):
        render(pose[i], ball[i], turn_rate=omega[i], rng=i)
    single = (time.perf_counter() - start) / k
    print(
        f"one at a time: {k} frames in {single * k:.3f} s = {1 / single:,.0f} frames/s;"
        f" extrapolated to {args.frames} frames: {single * args.frames:.1f} s"
    )
    print(f"batched / one-at-a-time speed ratio: {single * args.frames / best:,.0f}x")


if __name__ == "__main__":
    main()
