"""The ball's distance from its extent: error, distance class, and speed.

Run on one core (the machine is shared)::

    taskset -c 0 python benchmarks/distance.py

Prints, on ``large-test(1000)`` (10,000 frames):

1. from the true extents (the estimator alone): the median |error| in cm of whole balls (clear
   of the image border) nearer than 0.40 m, with its 95 % order-statistic interval, and their
   90th percentile; the distance-class accuracy over the balls it gives a class for, how many
   that is, and the accuracy counting a refused (cut) ball as wrong; the same by distance class
   and for turning / stationary frames;
2. from the extents each recogniser finds (fitted on ``paper-train(0)``): the same figures as the
   benchmark reports them (``ball_distance_error``, ``ball_distance_given``,
   ``distance_class``);
3. frames/s of the estimator on 100,000 extents in one batch, and the time of one frame, side by
   side with a recogniser's predict.
"""

from __future__ import annotations

import time

import numpy as np

from linescan.data import large_test, paper_train
from linescan.evaluation import median_interval_normal, score_set, summarise
from linescan.labels import POSITION_WORDS, DistanceClass, distance_class
from linescan.perception.distance import estimate_ball_distance
from linescan.perception.registry import RECOGNISERS, make_recogniser
from timing import seconds_per_call

N_SPEED = 100_000
CM = 100.0


def true_extents(frames) -> None:
    found = estimate_ball_distance(frames.ball_extent)
    extent, truth = frames.ball_extent, frames.ball_distance
    seen = extent[:, 0] >= 0
    whole = seen & (extent[:, 0] > 0) & (extent[:, 1] < 63)
    with np.errstate(invalid="ignore"):
        judged = whole & (truth < POSITION_WORDS.far_from)
    error = np.abs(found.distance - truth)[judged] * CM
    low, high = median_interval_normal(error)
    print("1. from the true extents (the estimator alone)")
    print(
        f"   whole balls < 0.40 m: n = {judged.sum()}, median error {np.median(error):.2f} cm"
        f" [{low:.2f}, {high:.2f}], 90th percentile {np.percentile(error, 90):.2f} cm,"
        f" max {error.max():.2f} cm"
    )
    true_class = distance_class(truth)
    given = seen & (found.distance_class != DistanceClass.UNKNOWN)
    right = found.distance_class == true_class
    print(
        f"   distance class: {100 * right[given].mean():.2f} % of the {given.sum()} balls given a"
        f" class ({100 * given.sum() / seen.sum():.1f} % of the {seen.sum()} seen);"
        f" {100 * right[seen].mean():.1f} % of all seen balls (refused = wrong)"
    )
    cut = found.cut
    print(
        f"   cut by the border: {cut.sum()} balls; {(cut & given).sum()} of them told near by"
        f" the bound alone ({100 * right[cut & given].mean():.1f} % right)"
    )
    for code in (DistanceClass.NEAR, DistanceClass.MIDDLE, DistanceClass.FAR):
        mine = given & (true_class == code)
        print(
            f"   true {code.name.lower():6s}: {100 * right[mine].mean():6.2f} % of {mine.sum()}"
            f" given a class"
        )
    for name, mask in (("turning", frames.turn_rate != 0), ("stationary", frames.turn_rate == 0)):
        mine = judged & mask
        err = np.abs(found.distance - truth)[mine] * CM
        print(
            f"   {name:10s}: median error {np.median(err):.2f} cm (n = {mine.sum()}), class"
            f" {100 * right[given & mask].mean():.2f} %"
        )


def recognised(frames, train) -> None:
    print("2. from the extents the recognisers find (fitted on paper-train(0))")
    print(f"   {'method':16s} {'median cm':>18s} {'given %':>8s} {'class %':>8s} {'n class':>8s}")
    for method in RECOGNISERS:
        recogniser = make_recogniser(method).fit(train.scanlines, train.labels)
        metrics = {
            m.name: m for m in summarise(score_set(frames, recogniser.predict(frames.scanlines)))
        }
        if "ball_distance_error" not in metrics:
            print(f"   {method:16s} {'(no ball extent)':>18s}")
            continue
        error, given = metrics["ball_distance_error"], metrics["ball_distance_given"]
        cls = metrics["distance_class"]
        print(
            f"   {method:16s} {error.value:6.2f} [{error.low:5.2f}, {error.high:5.2f}]"
            f" {given.value:8.1f} {cls.value:8.1f} {cls.n:8d}"
        )


def speed(frames, train) -> None:
    rng = np.random.default_rng(0)
    first = rng.integers(0, 60, N_SPEED)
    extent = np.stack([first, first + rng.integers(0, 4, N_SPEED)], axis=1)
    estimate_ball_distance(extent[:10])
    start = time.perf_counter()
    estimate_ball_distance(extent)
    batched = N_SPEED / (time.perf_counter() - start)
    one = extent[:1]
    single = seconds_per_call(lambda: estimate_ball_distance(one)) * 1e6
    recogniser = make_recogniser("neuro-fuzzy").fit(train.scanlines, train.labels)
    scanlines = np.tile(frames.scanlines, (N_SPEED // len(frames) + 1, 1))[:N_SPEED]
    recogniser.predict(scanlines[:10])
    start = time.perf_counter()
    recogniser.predict(scanlines)
    predict_rate = N_SPEED / (time.perf_counter() - start)
    print("3. speed (one process)")
    print(
        f"   estimator: {batched:,.0f} frames/s batched ({N_SPEED:,} extents), {single:.1f} µs"
        f" for one frame; neuro-fuzzy predict (distance included): {predict_rate:,.0f} frames/s"
        f" — the estimator is {batched / predict_rate:.0f}× faster than the predict it rides on"
    )


def main() -> None:
    frames = large_test(1000)
    train = paper_train(0)
    true_extents(frames)
    recognised(frames, train)
    speed(frames, train)


if __name__ == "__main__":
    main()
