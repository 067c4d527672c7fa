"""What the ball track costs: recognition with and without it, per frame, side by side.

Run on one core (the machine is shared)::

    taskset -c 0 python benchmarks/tracking.py

Prints, for ``neuro-fuzzy`` fitted on ``episodes(100)`` (and the shipped ``pixelnet-sim`` and
``pixelnet-motion``):

1. a sequence of ``episodes(1000)`` (4,000 frames, about 40 episodes walked side by side):
   seconds and µs per frame of the single-frame answer (``predict_frames``: ``predict``, or
   ``predict_turning`` with the encoders' turn rates for ``pixelnet-motion``) and of the tracking
   recogniser's ``predict_sequence`` (which runs the same inside, with the ball probabilities of
   the evidence hook), and the difference: what the tracker adds (over ``pixelnet-motion`` with
   its own rules, ``MOTION_TRACKING``, which sum each track's evidence);
2. the control loop of one robot: one frame at a time, µs of ``predict`` of one scanline, and of
   one :meth:`BallTracker.update` after it, and their ratio.
"""

from __future__ import annotations

import time

import numpy as np

from linescan.modeling.ball_track import BallTracker
from linescan.modeling.tracking import TrackingRecogniser
from linescan.perception.registry import make_recogniser
from linescan.platform.simulated import robot_description
from linescan.play.episodes import episodes
from linescan.representations.robot import Observation

REPEATS = 5
LOOP_FRAMES = 2000


def best_of(function, repeats: int = REPEATS) -> float:
    """The fastest of ``repeats`` runs, seconds."""
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        function()
        times.append(time.perf_counter() - start)
    return min(times)


def main() -> None:
    description = robot_description()
    train = episodes(100, n=4000)
    recogniser = make_recogniser("neuro-fuzzy").fit(train.scanlines, train.labels)
    test = episodes(1000, n=4000)
    n = len(test)
    n_episodes = int(np.unique(test.episode).size)
    print(f"sequence of {n} frames in {n_episodes} episodes (best of {REPEATS})")
    print(f"  {'':28s}{'s':>8s}{'µs/frame':>11s}")
    # The shipped networks give the tracker their ball probabilities from the same pass.
    shipped = [make_recogniser(name) for name in ("pixelnet-sim", "pixelnet-motion")]
    args = (test.scanlines, test.encoders, test.time, test.episode)
    for inner in (recogniser, *shipped):
        tracked = TrackingRecogniser(inner, description)
        inner.predict(test.scanlines[:10])
        single = best_of(lambda tracked=tracked: tracked.predict_frames(*args))
        sequence = best_of(lambda tracked=tracked: tracked.predict_sequence(*args))
        print(f"  {inner.name + ' single frame':28s}{single:8.3f}{1e6 * single / n:11.1f}")
        print(f"  {tracked.name:28s}{sequence:8.3f}{1e6 * sequence / n:11.1f}")
        added = sequence - single
        print(f"  {'added by the tracker':28s}{added:8.3f}{1e6 * added / n:11.1f}")
        print(f"  ratio tracked / single: {sequence / single:.2f}")

    # One robot, one frame at a time, as on the Khepera.
    frames = test.subset(slice(0, LOOP_FRAMES))
    tracker = BallTracker(description)
    placement = np.full((1, 3), np.nan)
    percepts = []
    start = time.perf_counter()
    for i in range(LOOP_FRAMES):
        percepts.append(recogniser.predict(frames.scanlines[i : i + 1]))
    recognise = time.perf_counter() - start
    # The platform makes the observations; only the tracker's update is timed.
    observations = [
        Observation(
            time=float(frames.time[i]),
            scanline=frames.scanlines[i : i + 1],
            proximity=np.zeros((1, 8), dtype=np.int16),
            encoders=frames.encoders[i : i + 1],
            placement=placement,
        )
        for i in range(LOOP_FRAMES)
    ]
    start = time.perf_counter()
    for observation, percept in zip(observations, percepts, strict=True):
        tracker.update(observation, percept)
    track = time.perf_counter() - start
    print(f"one robot, {LOOP_FRAMES} frames one at a time")
    print(f"  {'neuro-fuzzy predict':28s}{1e6 * recognise / LOOP_FRAMES:11.1f} µs/frame")
    print(f"  {'BallTracker.update':28s}{1e6 * track / LOOP_FRAMES:11.1f} µs/frame")
    print(f"  ratio track / predict: {track / recognise:.2f}")


if __name__ == "__main__":
    main()
