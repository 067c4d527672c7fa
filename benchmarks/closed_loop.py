"""Speed of the closed loop: physics, rendering, recognition and behaviour together.

Two figures, printed side by side with their targets:

1. One robot against an empty goal on one core: simulated seconds per wall second (× real
   time, target ≥ 50), with the share of each stage (platform = physics + rendering + sensors,
   recognition, behaviour). Also a batch of 25 matches on one core, to show what batching buys.
2. ``linescan match`` with its defaults (50 episodes × 4 conditions × 120 s, 2 worker
   processes): wall time (target ≤ 180 s on 2 cores). ``--skip-study`` leaves it out.

Run it on an otherwise idle machine (``taskset -c 0`` for the first figure); this is a script
that prints, not a test.
"""

from __future__ import annotations

import argparse
import time

from linescan.behaviour import Player
from linescan.evaluation.match import run_match_study
from linescan.platform.simulated import SimulatedPlatform
from linescan.play.match import MatchConfig, fitted_recogniser

TARGET_REAL_TIME = 50.0
TARGET_STUDY_SECONDS = 180.0


def closed_loop(n_matches: int, seconds: float, method: str, seed: int = 0) -> dict[str, float]:
    """Wall seconds per stage for ``n_matches`` one-robot matches of ``seconds`` simulated."""
    recogniser = fitted_recogniser(method)
    platform = SimulatedPlatform(n_matches, 1, seed=seed, kickoff="random")
    player = Player(platform.description, platform.pitch)
    observation = platform.observe()
    spent = {"platform": 0.0, "recognition": 0.0, "behaviour": 0.0}
    steps = round(seconds / platform.description.control_period)
    for _ in range(steps):
        start = time.perf_counter()
        percept = recogniser.predict(observation.scanline)
        recognised = time.perf_counter()
        request = player.step(observation, percept)
        decided = time.perf_counter()
        observation = platform.step(request)
        spent["recognition"] += recognised - start
        spent["behaviour"] += decided - recognised
        spent["platform"] += time.perf_counter() - decided
    spent["simulated"] = seconds * n_matches
    return spent


def _report(name: str, spent: dict[str, float]) -> float:
    wall = spent["platform"] + spent["recognition"] + spent["behaviour"]
    speed = spent["simulated"] / wall
    shares = ", ".join(
        f"{stage} {100 * spent[stage] / wall:.0f} %"
        for stage in ("platform", "recognition", "behaviour")
    )
    print(f"{name:34s} {speed:8.1f} × real time   ({shares})")
    return speed


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seconds", type=float, default=60.0, help="simulated seconds per match")
    parser.add_argument("--method", default="best", help="recogniser (default best)")
    parser.add_argument("--skip-study", action="store_true", help="leave out linescan match")
    args = parser.parse_args()
    closed_loop(1, 2.0, args.method)  # warm the compiled kernels up
    one = _report("1 robot, 1 core", closed_loop(1, args.seconds, args.method))
    batch = _report("25 matches batched, 1 core", closed_loop(25, args.seconds / 5, args.method))
    print(
        f"target ≥ {TARGET_REAL_TIME:.0f} × real time for one robot:"
        f" {'met' if one >= TARGET_REAL_TIME else 'MISSED'} ({one:.1f});"
        f" batching gives {batch / one:.1f} × more"
    )
    if args.skip_study:
        return
    start = time.perf_counter()
    run_match_study(MatchConfig(), quiet=True)
    wall = time.perf_counter() - start
    robot_seconds = 50 * 120.0 * (3 + 2)  # conditions a, b, c with 1 robot, d with 2
    verdict = "met" if wall <= TARGET_STUDY_SECONDS else "MISSED"
    print(
        f"linescan match defaults (50 × 4 × 120 s, 2 workers): {wall:.0f} s wall,"
        f" {robot_seconds / wall:.0f} robot-seconds per second;"
        f" target ≤ {TARGET_STUDY_SECONDS:.0f} s: {verdict}"
    )


if __name__ == "__main__":
    main()
