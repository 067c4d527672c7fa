"""Would the pixel network do better in fast sweeps if it knew the turn rate? (issue 10, measured)

A playing robot knows how fast it turns from its wheel encoders, and the turn rate sets the
motion blur of the frame (ω · 20 ms of smear). This study trains the shipped network twice on the
same frames (``training.train_pixelnet``, seed 7), once on the frame features alone and once with
``turn_input`` (|ω| / 11.5 rad/s as a sixth input on every pixel), and scores both,
single-frame and with each frame's turn rate (``predict_turning``), on the validation mix of
large-test (seed 2,000,000) and on ``episodes`` (seed 2,500,000), which sweeps at up to
11 rad/s. The turn rate given is the simulator's, which the encoders measure to within their
slip. ::

    OPENBLAS_NUM_THREADS=1 taskset -c 0 python benchmarks/turn_input.py --set motion
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from linescan.data import large_test
from linescan.evaluation import score_set
from linescan.evaluation.sequences import sequence_splits
from linescan.labels import Label
from linescan.play.episodes import episodes
from linescan.training import TRAINING_SETS, train_pixelnet


def score(model, frames) -> dict[str, float]:
    """Single-frame ball location (all frames, turning ones) and, on a sequence, false balls."""
    percept = model.predict_turning(frames.scanlines, frames.turn_rate)
    located = score_set(frames, percept).ball_location_ok
    out = {"location": 100 * float(located.mean())}
    if frames.episode is not None:
        splits = sequence_splits(frames)
        seen = (percept.labels == Label.BALL).any(axis=1)
        out["turning"] = 100 * float(located[splits["turning"]].mean())
        out["false balls"] = 100 * float(seen[splits["no-ball"]].mean())
    else:
        out["turning"] = 100 * float(located[np.abs(frames.turn_rate) >= 0.5].mean())
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument(
        "--set", dest="training_set", choices=sorted(TRAINING_SETS), default="motion"
    )
    parser.add_argument("--frames", type=int, default=30_000)
    parser.add_argument("--epochs", type=int, default=6)
    args = parser.parse_args()
    tests = {
        "validation mix (seed 2,000,000, 3,000)": large_test(2_000_000, n=3000),
        "episodes (seed 2,500,000, 3,000)": episodes(2_500_000, n=3000),
    }
    print(
        f"the shipped network fitted on {args.frames} frames of the {args.training_set!r} set"
        f" (seed 7) x {args.epochs} epochs, without and with the turn rate as an input"
    )
    for with_turn in (False, True):
        start = time.perf_counter()
        model = train_pixelnet(
            seed=7,
            n_frames=args.frames,
            spec=TRAINING_SETS[args.training_set],
            params={"n_epochs": args.epochs, "turn_input": with_turn},
            quiet=True,
        )
        name = "with the turn rate" if with_turn else "frame features alone"
        print(f"  {name} (render and fit {time.perf_counter() - start:.0f} s)")
        for test, frames in tests.items():
            figures = score(model, frames)
            print(f"    {test:40s}" + "".join(f"  {k} {v:6.2f}" for k, v in figures.items()))


if __name__ == "__main__":
    main()
