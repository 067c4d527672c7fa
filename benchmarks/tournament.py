"""Speed of the tournament: one batch with one BLAS thread and with the default threads.

Plays one batch of the tournament (``behaviours-best`` against ``chaser``, 25 kick-offs, both
recognising with ``best``) twice, side by side: with one BLAS thread, as
:func:`linescan.play.tournament.play_pairing` plays it by default, and with the BLAS library's
own number of threads (``blas_threads=None``). Prints each run's CPU seconds (this process and
its threads) and wall seconds, and the ratios; the goals of the two runs are printed too.

With ``--workers N`` it runs N such pairs of runs in N processes at once, as the tournament's
worker processes do (the default, 2, is the tournament's own). Run it on the shared machine as
it is; the wall times depend on the load, the CPU times less::

    python benchmarks/tournament.py                 # 2 processes, 12 simulated seconds
    python benchmarks/tournament.py --duration 120  # a whole default batch

With ``--scaling`` it instead plays the same pairing in this one process, with one BLAS thread
and the heap kept (``allocator.keep_heap``, as the tournament's workers play), as batches of 1,
5, 25 and 50 matches of ``--duration`` s, and prints each batch's milliseconds per control step
and the least-squares line through them: the fixed cost of a step, whatever the batch, and the
cost of each match in it::

    python benchmarks/tournament.py --scaling --duration 10
"""

from __future__ import annotations

import argparse
import os
import time
from concurrent.futures import ProcessPoolExecutor

import numpy as np

from linescan.allocator import keep_heap
from linescan.play.match import chunk_seed
from linescan.play.tournament import play_pairing
from linescan.world.config import DEFAULT_WORLD


def _one_run(duration: float, threads: int | None) -> tuple[float, float, int, int]:
    cpu, wall = time.process_time(), time.perf_counter()
    result = play_pairing(
        "behaviours-best", "chaser", 25, duration, chunk_seed(0, 0), blas_threads=threads
    )
    return (
        time.process_time() - cpu,
        time.perf_counter() - wall,
        int(result.goals_a.sum()),
        int(result.goals_b.sum()),
    )


def _pair(duration: float) -> list[tuple[float, float, int, int]]:
    play_pairing("behaviours-best", "chaser", 2, 1.0, 0)  # numba's compilation, the model's load
    return [_one_run(duration, 1), _one_run(duration, None)]


def _scaling(duration: float) -> None:
    """Milliseconds per step of one batch against its size, and the line through them."""
    keep_heap()
    play_pairing("behaviours-best", "chaser", 2, 1.0, 0)  # numba's compilation, the model's load
    sizes, costs = [1, 5, 25, 50], []
    print(f"behaviours-best v chaser, {duration:g} s, one process, one BLAS thread")
    print("matches  wall s  ms/step")
    for n in sizes:
        wall = time.perf_counter()
        result = play_pairing("behaviours-best", "chaser", n, duration, 1, blas_threads=1)
        wall = time.perf_counter() - wall
        steps = round(result.duration / DEFAULT_WORLD.control.period)
        costs.append(1e3 * wall / steps)
        print(f"{n:<7}  {wall:6.2f}  {costs[-1]:7.1f}")
    per_match, fixed = np.polyfit(sizes, costs, 1)
    print(f"ms/step ≈ {fixed:.1f} fixed + {per_match:.2f} per match")
    for n in (25, 50):
        share = fixed / (fixed + per_match * n)
        print(f"  at {n} matches the fixed part is {100 * share:.0f} % of a step")


def main() -> None:
    """Run the batches and print their figures side by side."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=12.0, help="simulated seconds")
    parser.add_argument("--workers", type=int, default=2, help="processes at once")
    parser.add_argument("--scaling", action="store_true", help="ms per step against batch size")
    args = parser.parse_args()
    print(f"cores {os.cpu_count()}, load average {os.getloadavg()[0]:.1f}")
    if args.scaling:
        _scaling(args.duration)
        return
    with ProcessPoolExecutor(max_workers=args.workers) as pool:
        runs = list(pool.map(_pair, [args.duration] * args.workers))
    print(f"one batch: 25 kick-offs × {args.duration:g} s, behaviours-best v chaser")
    print("process  BLAS threads  CPU s   wall s  goals A–B")
    for index, (one, default) in enumerate(runs):
        for label, (cpu, wall, goals_a, goals_b) in (("1", one), ("default", default)):
            print(f"{index:<7}  {label:<12}  {cpu:6.1f}  {wall:6.1f}  {goals_a}–{goals_b}")
        print(
            f"{index:<7}  default / 1:  CPU × {default[0] / one[0]:.1f},"
            f" wall × {default[1] / one[1]:.1f}"
        )


if __name__ == "__main__":
    main()
