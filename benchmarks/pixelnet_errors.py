"""Where the shipped pixel network is wrong: the figures behind docs/pixelnet.md's "ceiling".

    taskset -c 0 python benchmarks/pixelnet_errors.py [--model FILE.json]

Prints (1) its pixel confusion on large-test (seed 1000) and the frames with five or more ball
pixels labelled wall, with their turn rates; (2) its presence errors on the validation mix
(seed 2,000,000, 10,000 frames) when a ball is reported only if the kept ball run's probability
mass or peak reaches a threshold; (3) ball location on the opponent pairing
(``benchmarks/pixelnet.py``) split by how the opponent stands to the ball: apart from it, next
to it (within a pixel), hiding part of it, hiding all of it.
"""

from __future__ import annotations

import argparse

import numpy as np

from linescan.data import large_test
from linescan.evaluation import score_set
from linescan.labels import Label
from linescan.perception.registry import load_recogniser, make_recogniser
from pixelnet import paired_opponents

NAMES = ("wall", "ball", "goal", "robot")


def confusion(model) -> None:
    frames = large_test(1000)
    labels = model.predict(frames.scanlines).labels
    truth = frames.labels
    table = np.zeros((4, 4), dtype=np.int64)
    np.add.at(table, (truth.ravel(), labels.ravel()), 1)
    print("pixel confusion on large-test (seed 1000), rows true, columns labelled:")
    print("  " + "".join(f"{n:>10s}" for n in NAMES))
    for name, row in zip(NAMES, table, strict=True):
        print(f"  {name:6s}" + "".join(f"{v:10d}" for v in row))
    wrong = int(table.sum() - np.trace(table))
    as_wall = (truth == Label.BALL) & (labels == Label.WALL)
    many = as_wall.sum(axis=1) >= 5
    print(
        f"  wrong pixels {wrong:,}, of them ball labelled wall {int(as_wall.sum()):,}; frames with"
        f" five or more such pixels: {int(many.sum())}, median |turn rate| of those"
        f" {float(np.median(np.abs(frames.turn_rate[many]))):.2f} rad/s"
    )


def thresholds(model) -> None:
    frames = large_test(2_000_000, n=10_000)
    # The percept and every pixel's ball probability from one forward pass.
    percept, ball_p = model.predict_with_ball_probability(frames.scanlines)
    kept = percept.labels == Label.BALL
    mass = np.where(kept, ball_p, 0.0).sum(axis=1)
    peak = np.where(kept, ball_p, 0.0).max(axis=1)
    truth = (frames.labels == Label.BALL).any(axis=1)
    print("presence errors on the validation mix (seed 2,000,000, 10,000 frames):")
    for name, value, steps in (
        ("mass", mass, (0.0, 0.5, 1.0, 1.5, 2.0, 3.0, 4.0)),
        ("peak", peak, (0.5, 0.6, 0.7, 0.8, 0.9)),
    ):
        for t in steps:
            seen = kept.any(axis=1) & (value >= t)
            print(
                f"  ball run {name} >= {t}: missed {int((truth & ~seen).sum())}, false"
                f" {int((~truth & seen).sum())}, errors {int((truth != seen).sum())}"
            )


def opponent_split(model) -> None:
    plain, crowded = paired_opponents(3000, 1000)
    ok_plain = score_set(plain, model.predict(plain.scanlines)).ball_location_ok
    ok_crowd = score_set(crowded, model.predict(crowded.scanlines)).ball_location_ok
    t = crowded.labels
    ball = t == Label.BALL
    robot = t == Label.ROBOT
    # next to it: a robot pixel within one pixel of a ball pixel
    near = np.zeros_like(ball)
    near[:, 1:] |= robot[:, :-1]
    near[:, :-1] |= robot[:, 1:]
    adjacent = (ball & (near | robot)).any(axis=1)
    hidden_all = (plain.labels == Label.BALL).any(axis=1) & ~ball.any(axis=1)
    hidden_part = ((plain.labels == Label.BALL).sum(axis=1) > ball.sum(axis=1)) & ball.any(axis=1)
    apart = ~adjacent & ~hidden_all & ~hidden_part
    print(f"ball location (%) on the opponent pairing ({len(plain)} scenes), without -> with:")
    for name, rows in (
        ("apart (or no ball)", apart),
        ("next to it", adjacent),
        ("partly hidden", hidden_part),
        ("wholly hidden", hidden_all),
    ):
        print(
            f"  {name:20s} {int(rows.sum()):5d} frames  {100 * ok_plain[rows].mean():6.2f} ->"
            f" {100 * ok_crowd[rows].mean():6.2f}"
        )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--model", help="a model file of linescan train (default: the shipped)")
    args = parser.parse_args()
    model = make_recogniser("pixelnet-sim") if args.model is None else load_recogniser(args.model)
    confusion(model)
    thresholds(model)
    opponent_split(model)


if __name__ == "__main__":
    main()
