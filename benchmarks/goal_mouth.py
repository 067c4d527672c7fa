"""A ball at rest in the goal mouth, short of the line, pushed straight from behind: does it go in?

One batch of trials on the simulated platform: a ball at rest at each of four depths in the
mouth of the goal at +x (its centre 0.50 to 0.555 m out; the whole ball is past the line from
0.558 m) and five places across it (y from −0.10 to +0.10 m), a robot 5 mm behind it on the
same line facing the goal, driving straight at each of six speeds from 0.05 to 0.30 m/s for at
most 10 s. Prints, per speed, the trials that scored and the median time to the goal, and the
deepest any robot's centre went (0.4975 m is a body touching the goal line; 0.5675 m one at
the box's back wall).

With ``--episodes N`` it plays instead N episodes of ``--seconds`` (default 120 s there) from
random kick-offs with the behaviours on the true labels (``play_matches``, seed ``--seed``:
the same episodes in every tree) and prints the goals of each, the episodes that never scored,
and where their ball lay at the end: in the goal mouth (|y| ≤ 0.15 m, within 0.075 m of the
goal line), against a wall or in a corner (within 0.02 m of one), or in the open.

It uses only public calls that older trees have too, so the same script measures them, e.g.
the one with a barrier across each mouth (``git archive <commit> src | tar -x -C /tmp/old``,
then ``PYTHONPATH=/tmp/old/src python benchmarks/goal_mouth.py``). A script that prints, not a
test.
"""

from __future__ import annotations

import argparse

import numpy as np

from linescan.platform.simulated import SimulatedPlatform
from linescan.play.match import TRUTH, Condition, play_matches
from linescan.representations.robot import MotionRequest
from linescan.world import DEFAULT_WORLD, field_contains

DEPTHS = (0.50, 0.52, 0.54, 0.555)
ACROSS = (-0.10, -0.05, 0.0, 0.05, 0.10)
SPEEDS = (0.05, 0.10, 0.15, 0.20, 0.25, 0.30)
#: Robot radius + ball radius + 5 mm: the robot's front 5 mm behind the ball.
BEHIND = 0.0275 + 0.033 + 0.005


def trials() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Every (speed, depth, across) trial: robot poses (n, 1, 3), balls (n, 2), speeds (n,)."""
    speed, depth, across = (a.ravel() for a in np.meshgrid(SPEEDS, DEPTHS, ACROSS, indexing="ij"))
    ball = np.column_stack([depth, across])
    pose = np.column_stack([depth - BEHIND, across, np.zeros_like(depth)])[:, np.newaxis, :]
    return pose, ball, speed


def where_it_lay(ball: np.ndarray) -> list[str]:
    """Where each ball (n, 2) lies: in a goal mouth, at a wall or corner, or in the open."""
    fld = DEFAULT_WORLD.field
    mouth = (np.abs(ball[:, 1]) <= fld.goal_half_width) & (
        np.abs(ball[:, 0]) >= fld.half_length - 0.075
    )
    wall = ~field_contains(ball, DEFAULT_WORLD.ball.radius + 0.02)
    return ["mouth" if m else "wall" if w else "open" for m, w in zip(mouth, wall, strict=True)]


def play_episodes(n: int, seconds: float, seed: int) -> None:
    """N episodes on the true labels: goals of each, and where the ball lay in those without."""
    final: list[np.ndarray] = []

    def on_step(platform: SimulatedPlatform, player: object, percept: object) -> None:
        final[:] = [platform.truth.ball_xy.copy()]

    result = play_matches(
        Condition("truth", "true labels", TRUTH), n, seconds, seed, on_step=on_step
    )
    goals = result.goals
    failed = np.flatnonzero(goals == 0)
    print(f"{n} episodes of {seconds:g} s on the true labels, seed {seed}, random kick-offs")
    print("goals per episode:", " ".join(str(g) for g in goals.tolist()))
    print(f"mean {goals.mean():.2f} goals an episode; {n - failed.size}/{n} episodes scored;")
    print(
        f"own goals {int(result.own_goals.sum())} in {np.count_nonzero(result.own_goals)} episodes"
    )
    lay = where_it_lay(final[0][failed]) if failed.size else []
    print(
        "never scored:", ", ".join(f"{i} ({w})" for i, w in zip(failed.tolist(), lay, strict=True))
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seed", type=int, default=0, help="the platform's seed")
    parser.add_argument("--seconds", type=float, help="most time per trial (10) or episode (120)")
    parser.add_argument("--episodes", type=int, help="play N episodes instead of the trials")
    args = parser.parse_args()
    if args.episodes is not None:
        play_episodes(args.episodes, args.seconds or 120.0, args.seed)
        return
    args.seconds = args.seconds or 10.0

    pose, ball, speed = trials()
    n = len(speed)
    platform = SimulatedPlatform(n, 1, seed=args.seed)
    platform.place(pose, ball)
    request = MotionRequest(np.column_stack([speed, speed]))
    period = platform.description.control_period
    scored_at = np.full(n, np.nan)
    deepest = np.full(n, -np.inf)
    for step in range(round(args.seconds / period)):
        platform.step(request)
        truth = platform.truth
        live = np.isnan(scored_at)
        deepest[live] = np.maximum(deepest[live], truth.robot_pose[live, 0])
        scored_at[live & (truth.scored > 0)] = (step + 1) * period
        if not np.isnan(scored_at).any():
            break

    print(f"{n} trials: ball at rest in the mouth, x {DEPTHS}, y {ACROSS}; robot behind it")
    print(f"{'speed m/s':>10s} {'scored':>8s} {'median s':>9s}")
    for v in SPEEDS:
        rows = speed == v
        hits = np.count_nonzero(~np.isnan(scored_at[rows]))
        median = np.nanmedian(scored_at[rows]) if hits else float("nan")
        print(f"{v:10.2f} {hits:4d}/{np.count_nonzero(rows):<3d} {median:9.2f}")
    total = np.count_nonzero(~np.isnan(scored_at))
    print(f"all: {total}/{n} scored; deepest robot centre x = {deepest.max():.4f} m")


if __name__ == "__main__":
    main()
