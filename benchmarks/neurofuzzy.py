"""The neuro-fuzzy recogniser against the paper's best (FES version 2): accuracy, ablation, speed.

Run on one core (the machine is shared)::

    taskset -c 0 python benchmarks/neurofuzzy.py            # everything
    taskset -c 0 python benchmarks/neurofuzzy.py --no-speed # accuracy and ablation only

Prints ball presence / location / rate (%):

1. on ``paper-test(seed)``, fitted on ``paper-train(seed)``, seeds 0-9 (mean ± sd);
2. on ``large-test(1000)`` (10,000 frames), fitted on ``paper-train(0)``, with 95 % Wilson
   intervals; ``fuzzy-v2`` and the paper's FES v2 figures (83 / 79 / 95) beside it;
3. the ablation on ``large-test``: without the one-ball filter, with only (mean, std) features,
   and at the paper methods' edge threshold 0.2;
4. frames/s of ``predict`` on 100,000 frames in one batch, and the latency of one frame.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from linescan.data import large_test, paper_test, paper_train
from linescan.evaluation import score_set, summarise
from linescan.perception.edges import DEFAULT_EDGE_THRESHOLD, resolve_backend
from linescan.perception.neurofuzzy import NeuroFuzzyRecogniser
from linescan.perception.registry import make_recogniser
from timing import best_time, seconds_per_call

BALL_METRICS = ("ball_presence", "ball_location", "rate")
PAPER_FES_V2 = (83.0, 79.0, 95.0)
N_SEEDS = 10
N_SPEED_FRAMES = 100_000


def ball_figures(recogniser, frames) -> dict[str, object]:
    """The three ball metrics (``Metric`` records) of a fitted recogniser on a frame set."""
    metrics = summarise(score_set(frames, recogniser.predict(frames.scanlines)))
    return {m.name: m for m in metrics if m.name in BALL_METRICS}


def fitted(method: str, train, **params):
    if method == "neuro-fuzzy":
        return NeuroFuzzyRecogniser(**params).fit(train.scanlines, train.labels)
    return make_recogniser(method, **params).fit(train.scanlines, train.labels)


def over_seeds() -> None:
    print(f"paper-test, fitted on paper-train, seeds 0-{N_SEEDS - 1} (mean ± sd, %)")
    print(f"  {'method':14s}" + "".join(f"{m:>16s}" for m in BALL_METRICS) + "    fit s")
    for method in ("neuro-fuzzy", "fuzzy-v2"):
        values, fit_times = [], []
        for seed in range(N_SEEDS):
            train = paper_train(seed)
            start = time.perf_counter()
            params = {"seed": seed} if method == "neuro-fuzzy" else {}
            recogniser = fitted(method, train, **params)
            fit_times.append(time.perf_counter() - start)
            figures = ball_figures(recogniser, paper_test(seed))
            values.append([figures[m].value for m in BALL_METRICS])
        arr = np.array(values)
        mean, sd = arr.mean(axis=0), arr.std(axis=0, ddof=1)
        cells = "".join(f"{m:10.1f} ± {s:3.1f}" for m, s in zip(mean, sd, strict=True))
        print(f"  {method:14s}{cells}   {np.mean(fit_times):6.2f}")
    print(f"  {'paper FES v2':14s}" + "".join(f"{v:10.0f}      " for v in PAPER_FES_V2))


def on_large_test(frames, train) -> None:
    print(f"\nlarge-test(1000), {len(frames):,} frames, fitted on paper-train(0) (%, 95 % Wilson)")
    print(f"  {'method':34s}" + "".join(f"{m:>22s}" for m in BALL_METRICS))
    rows = [
        ("neuro-fuzzy", "neuro-fuzzy", {}),
        ("fuzzy-v2", "fuzzy-v2", {}),
        ("ablation: no one-ball filter", "neuro-fuzzy", {"one_ball": False}),
        ("ablation: mean+std features only", "neuro-fuzzy", {"features": "mean-std"}),
        (
            f"ablation: edge threshold {DEFAULT_EDGE_THRESHOLD}",
            "neuro-fuzzy",
            {"edge_threshold": DEFAULT_EDGE_THRESHOLD},
        ),
        (
            "ablation: mean+std, no filter",
            "neuro-fuzzy",
            {"features": "mean-std", "one_ball": False},
        ),
    ]
    for label, method, params in rows:
        figures = ball_figures(fitted(method, train, **params), frames)
        cells = "".join(
            f"{figures[m].value:8.1f} [{figures[m].low:4.1f}, {figures[m].high:4.1f}]"
            for m in BALL_METRICS
        )
        print(f"  {label:34s}{cells}")
    # paper-train is stationary; a training set with turning frames, like the robot's own data,
    # teaches the rules what motion blur does to a region (its own seed: no test frame in it).
    mixed = large_test(5000, n=1000)
    figures = ball_figures(fitted("neuro-fuzzy", mixed), frames)
    cells = "".join(
        f"{figures[m].value:8.1f} [{figures[m].low:4.1f}, {figures[m].high:4.1f}]"
        for m in BALL_METRICS
    )
    print(f"  {'fitted on large-test(5000), 1,000':34s}{cells}")
    print(f"  {'paper FES v2 (Table 2)':34s}" + "".join(f"{v:8.0f}{'':14s}" for v in PAPER_FES_V2))


def speed(frames, train) -> None:
    reps = -(-N_SPEED_FRAMES // len(frames))
    batch = np.tile(frames.scanlines, (reps, 1))[:N_SPEED_FRAMES]
    print(f"\nspeed: predict on {len(batch):,} frames in one batch; one frame, 2,000 calls")
    backends = ("auto",)
    for method, backend in [(m, b) for m in ("neuro-fuzzy", "fuzzy-v2") for b in backends]:
        recogniser = fitted(method, train, backend=backend)
        recogniser.predict(batch[:10])  # compile / warm up
        best = best_time(lambda r=recogniser: r.predict(batch))
        one = batch[0]
        latency = seconds_per_call(lambda r=recogniser, one=one: r.predict(one))
        print(
            f"  {method:14s} {len(batch) / best:12,.0f} frames/s  {latency * 1e6:7.1f} µs/frame"
            f"  (region kernels: {resolve_backend(recogniser.backend)})"
        )


def ceiling(frames) -> None:
    """Location a perfect region classifier would reach: each region given its majority label.

    Run on a validation set (``large_test(2000)``), not on the test set: this is what the
    default edge threshold was chosen by.
    """
    from linescan.perception.edges import find_regions, paint_regions
    from linescan.perception.neurofuzzy import CLASSES, region_targets
    from linescan.representations.percept import Percept
    from linescan.validation import as_scanlines

    print(
        f"\nceiling on a validation set (large-test seed 2000, {len(frames):,} frames): ball"
        " location (%) with every region labelled by its true majority"
    )
    x = as_scanlines(frames.scanlines)
    turning = frames.turn_rate != 0
    codes = np.array([int(c) for c in CLASSES], dtype=np.int8)
    for threshold in (0.15, DEFAULT_EDGE_THRESHOLD):
        regions = find_regions(x, threshold)
        oracle = codes[region_targets(regions, frames.labels)]
        scores = score_set(frames, Percept.from_labels(paint_regions(regions, oracle)))
        everything = 100 * scores.ball_location_ok.mean()
        blurred = 100 * scores.ball_location_ok[turning].mean()
        print(f"  edge threshold {threshold:.2f}: {everything:.1f} (turning frames {blurred:.1f})")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--no-speed", action="store_true", help="skip the speed measurement")
    args = parser.parse_args()
    over_seeds()
    frames, train = large_test(1000), paper_train(0)
    on_large_test(frames, train)
    ceiling(large_test(2000))
    if not args.no_speed:
        speed(frames, train)


if __name__ == "__main__":
    main()
