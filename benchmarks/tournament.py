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
"""

from __future__ import annotations

import argparse
import os
import time
from concurrent.futures import ProcessPoolExecutor

from linescan.play.match import chunk_seed
from linescan.play.tournament import play_pairing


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


def main() -> None:
    """Run the batches and print their figures side by side."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration", type=float, default=12.0, help="simulated seconds")
    parser.add_argument("--workers", type=int, default=2, help="processes at once")
    args = parser.parse_args()
    print(f"cores {os.cpu_count()}, load average {os.getloadavg()[0]:.1f}")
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
