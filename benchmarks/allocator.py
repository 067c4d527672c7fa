"""Speed of a batch of matches with glibc's default heap and with ``allocator.keep_heap``.

Plays the same batch (the ``1v1`` condition of ``linescan match``: 25 matches, both robots on
``best``, one BLAS thread, as a worker of the match plays a chunk) in fresh processes, one
with the C allocator as it starts and one that first calls ``keep_heap``, alternating, ``--runs``
times each. Prints each process's wall, user and system seconds, the medians and their ratios,
and the goals (the same in every run: the allocator changes no result)::

    python benchmarks/allocator.py              # 3 runs each, 30 simulated seconds
    python benchmarks/allocator.py --runs 5 --duration 60
"""

from __future__ import annotations

import argparse
import os
import resource
import statistics
import subprocess
import sys
import time

_CHILD = """
import sys
from threadpoolctl import threadpool_limits
if sys.argv[1] == "keep":
    from linescan.allocator import keep_heap
    assert keep_heap()
from linescan.play.match import chunk_seed, conditions_for, play_matches
with threadpool_limits(limits=1, user_api="blas"):
    result = play_matches(conditions_for("best")["1v1"], 25, float(sys.argv[2]), chunk_seed(0, 0))
print(int(result.goals.sum()), int(result.conceded.sum()))
"""


def _run(mode: str, duration: float) -> tuple[float, float, float, str]:
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    start = time.perf_counter()
    out = subprocess.run(
        [sys.executable, "-c", _CHILD, mode, str(duration)],
        check=True,
        capture_output=True,
        text=True,
    ).stdout.strip()
    wall = time.perf_counter() - start
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return wall, after.ru_utime - before.ru_utime, after.ru_stime - before.ru_stime, out


def main() -> None:
    """Run the processes in turn and print their figures side by side."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--runs", type=int, default=3, help="processes of each kind")
    parser.add_argument("--duration", type=float, default=30.0, help="simulated seconds")
    args = parser.parse_args()
    print(f"cores {os.cpu_count()}, load average {os.getloadavg()[0]:.1f}")
    print(f"one batch: 1v1, 25 matches × {args.duration:g} s, in turn, {args.runs} runs each")
    print("heap      wall s  user s  sys s  goals, conceded")
    runs: dict[str, list[tuple[float, float, float, str]]] = {"default": [], "keep": []}
    for _ in range(args.runs):
        for mode, kept in runs.items():
            kept.append(_run(mode, args.duration))
            wall, user, system, goals = kept[-1]
            print(f"{mode:<8}  {wall:6.1f}  {user:6.1f}  {system:5.1f}  {goals}")
    medians = {
        mode: [statistics.median(run[i] for run in kept) for i in range(3)]
        for mode, kept in runs.items()
    }
    for mode, (wall, user, system) in medians.items():
        print(f"median {mode:<8}  wall {wall:6.1f}  user {user:6.1f}  sys {system:5.1f}")
    keep, default = medians["keep"], medians["default"]
    print(
        f"keep / default:  wall × {keep[0] / default[0]:.2f},  user × {keep[1] / default[1]:.2f},"
        f"  sys × {keep[2] / max(default[2], 1e-9):.2f}"
    )


if __name__ == "__main__":
    main()
