"""Data larger than memory: ``generate`` and ``evaluate`` at 100,000 and 1,000,000 frames.

Each command runs as a child process (``python -m linescan ...``); its wall time and its peak
resident memory (``ru_maxrss`` of that child alone, from ``os.wait4``) are printed side by side
for the sizes asked, with the ratios of the largest size to the smallest: time should grow as
the frames (1M / 100k about 10), memory should not (every size under 500 MB). The files go to a
temporary folder, removed at the end.

With ``--whole``, the largest file is scored once more in one block (``evaluate --block N``,
the file held whole), beside the blocked run: the figures must be the same, and the memory is
what reading by blocks saves.

Run e.g. ``nice python benchmarks/large_data.py`` (``--frames 1000 10000`` for a quick look).
A script that prints, not a test.
"""

from __future__ import annotations

import argparse
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

#: The memory no size may reach (MB).
TARGET_MB = 500.0


def measure(command: list[str]) -> tuple[float, float, str]:
    """Run ``python -m linescan COMMAND``: wall seconds, peak resident MB and its stdout."""
    with tempfile.TemporaryFile("w+") as out, tempfile.TemporaryFile("w+") as err:
        started = time.perf_counter()
        argv = [sys.executable, "-m", "linescan", *command]
        child = subprocess.Popen(argv, stdout=out, stderr=err)
        _, status, usage = os.wait4(child.pid, 0)  # this child's own peak, not the others'
        seconds = time.perf_counter() - started
        child.returncode = os.waitstatus_to_exitcode(status)
        out.seek(0)
        err.seek(0)
        if child.returncode != 0:
            raise SystemExit(f"linescan {' '.join(command)} failed: {err.read().strip()}")
        return seconds, usage.ru_maxrss / 1024.0, out.read()


def _figures(table: str) -> list[str]:
    """The metric rows of ``evaluate``'s table (its title names the file and block)."""
    return [line for line in table.splitlines() if line.startswith("│")]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, nargs="+", default=[100_000, 1_000_000])
    parser.add_argument(
        "--method",
        default="fuzzy-v2",
        help="evaluate's --method (default fuzzy-v2: fast, so that reading and scoring, not "
        "recognition, is what is timed)",
    )
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument(
        "--whole", action="store_true", help="score the largest file in one block too"
    )
    args = parser.parse_args()
    sizes = sorted(args.frames)
    rows = {}
    with tempfile.TemporaryDirectory() as folder:
        for n in sizes:
            path = Path(folder) / f"large-test-{n}.npz"
            make = ["generate", "large-test", "-n", str(n), "--seed", str(args.seed)]
            generated = measure([*make, "--out", str(path), "-q"])
            scored = measure(["evaluate", str(path), "--method", args.method])
            rows[n] = (*generated[:2], *scored[:2], path.stat().st_size / 1e6)
            print(
                f"{n:>9,} frames: generate {generated[0]:7.1f} s {generated[1]:6.0f} MB | "
                f"evaluate {scored[0]:7.1f} s {scored[1]:6.0f} MB | file {rows[n][4]:6.1f} MB",
                flush=True,
            )
        if args.whole:
            path = Path(folder) / f"large-test-{sizes[-1]}.npz"
            blocked = _figures(scored[2])
            whole = measure(
                ["evaluate", str(path), "--method", args.method, "--block", str(sizes[-1])]
            )
            same = "the same" if _figures(whole[2]) == blocked else "DIFFERENT"
            print(
                f"{sizes[-1]:>9,} frames scored in one block: {whole[0]:7.1f} s"
                f" {whole[1]:6.0f} MB; figures {same} as by blocks"
            )
    if len(sizes) > 1:
        small, large = rows[sizes[0]], rows[sizes[-1]]
        print(
            f"ratios {sizes[-1]:,} / {sizes[0]:,} frames ({sizes[-1] / sizes[0]:g}x):"
            f" generate time {large[0] / small[0]:.1f}, memory {large[1] / small[1]:.2f};"
            f" evaluate time {large[2] / small[2]:.1f}, memory {large[3] / small[3]:.2f}"
        )
    peak = max(max(r[1], r[3]) for r in rows.values())
    verdict = "under" if peak < TARGET_MB else "OVER"
    print(f"peak memory {peak:.0f} MB: {verdict} the {TARGET_MB:.0f} MB target")


if __name__ == "__main__":
    main()
