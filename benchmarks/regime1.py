"""Regime 1: the pixel network fitted on paper-train's 110 frames; which augmentation (measured).

Run on one thread (the machine is shared)::

    OPENBLAS_NUM_THREADS=1 python benchmarks/regime1.py            # every candidate
    OPENBLAS_NUM_THREADS=1 python benchmarks/regime1.py --only "splice;splice, no paste" \
        --train-seeds 0,1,2,3,4 [--validation-seed 2000001]

Every candidate is a ``PixelNetRecogniser`` (its hyper-parameters beside the constructor's
defaults) with an augmentation; each is fitted on ``paper-train`` of each training seed and
scored on a validation set of the large-test mix (3,000 frames) drawn from seed 2,000,000, or
another seed for a check (no test set's seed), never on large-test or paper-test: those are
reported once, by ``linescan benchmark``.
The table gives the mean over the training seeds of ball presence, ball location and pixel
accuracy, ball location in each scene group, the spread of location across the seeds and the
fit's seconds.
"""

from __future__ import annotations

import argparse
import time
from dataclasses import replace
from unittest import mock

import numpy as np

from linescan.data import large_test, paper_train
from linescan.evaluation import score_set, summarise
from linescan.evaluation.benchmark import breakdown
from linescan.perception.pixelnet import AUGMENTATIONS, NO_SPLICE, PixelNetRecogniser

VALIDATION_SEED = 2_000_000
GROUPS = ("no-ball", "border", "goal-mouth", "turning", "far", "near", "corner")
CHOSEN = AUGMENTATIONS["splice"]
#: The first regime-1 network (before splicing): the camera augmentation, 60 epochs, ball weight 1.
BEFORE = {"augment": AUGMENTATIONS["camera"], "params": {"n_epochs": 60, "ball_weight": 1.0}}


def spliced(params: dict | None = None, **splice_changes: object) -> dict:
    """The chosen augmentation with some of its :class:`SpliceSpec` fields changed."""
    augment = replace(CHOSEN, splice=replace(CHOSEN.splice, **splice_changes))
    return {"augment": augment, "params": params or {}}


def varied(params: dict | None = None, **augment_changes: object) -> dict:
    """The chosen augmentation with some of its :class:`AugmentSpec` fields changed."""
    return {"augment": replace(CHOSEN, **augment_changes), "params": params or {}}


#: The regime-1 choice before the second pass: varied batch by batch, wall views stretched,
#: 150 epochs, ball weight 0.7.
FIRST_SPLICE = {
    "augment": replace(
        CHOSEN,
        whole_epoch=False,
        splice=replace(CHOSEN.splice, wall_slope_kept=0.0),
    ),
    "params": {"n_epochs": 150, "ball_weight": 0.7},
}

#: name -> augmentation and hyper-parameters beside the constructor's defaults.
CANDIDATES = {
    "camera, 60 epochs (before)": BEFORE,
    "camera": {"augment": AUGMENTATIONS["camera"], "params": {}},
    "splice, first pass (before)": FIRST_SPLICE,
    "splice, ball weight 0.7": spliced({"ball_weight": 0.7}),
    "splice, ball weight 1.4": spliced({"ball_weight": 1.4}),
    "splice, ball weight 0.5": spliced({"ball_weight": 0.5}),
    "splice, no wall views": spliced(wall_view=0.0),
    "splice, no paste": spliced(paste=0.0),
    "splice, with join 0.3": spliced(join=0.3),
    "splice off, zoom 0.3": varied(zoom=0.3, splice=NO_SPLICE),
    "splice, wall views 0.25": spliced(wall_view=0.25),
    "splice, min visible 4": spliced(min_visible=4),
    "splice, remove 0.7": spliced(remove=0.7),
    "splice, paste 0.7": spliced(paste=0.7),
    "splice, blur 0.6": varied(blur=0.6),
    "splice, by batch, 150 epochs": varied({"n_epochs": 150}, whole_epoch=False),
    "splice, 150 epochs": spliced({"n_epochs": 150}),
    "splice, 300 epochs": spliced({"n_epochs": 300}),
    "splice, 600 epochs": spliced({"n_epochs": 600}),
    "splice, wall views stretched": spliced(wall_slope_kept=0.0),
    "splice, every wall slope kept": spliced(wall_slope_kept=1.0),
    "splice": spliced(),
}


def score(model: PixelNetRecogniser, frames, groups: dict[str, np.ndarray]) -> list[float]:
    """Presence, location, pixel accuracy and location by group (percent)."""
    scores = score_set(frames, model.predict(frames.scanlines))
    figures = {m.name: m.value for m in summarise(scores)}
    row = [figures["ball_presence"], figures["ball_location"], figures["pixel_accuracy"]]
    row += [100.0 * float(scores.ball_location_ok[groups[g]].mean()) for g in GROUPS]
    return row


def run(names: list[str], train_seeds: list[int], n_val: int, validation_seed: int) -> None:
    frames = large_test(validation_seed, n=n_val)
    groups = breakdown(frames)
    trains = {s: paper_train(s) for s in train_seeds}
    print(
        f"pixelnet fitted on paper-train seeds {train_seeds}; validation: the large-test mix, "
        f"seed {validation_seed}, {n_val} frames (means over the training seeds, percent)"
    )
    head = "".join(f"{g[:6]:>7s}" for g in GROUPS)
    print(f"  {'candidate':28s}{'pres':>6s}{'loc':>6s}{'pix':>6s}{head}{'loc sd':>8s}{'fit s':>7s}")
    for name in names:
        candidate = CANDIDATES[name]
        rows, seconds = [], []
        # The candidate's augmentation under a name of its own for the length of its fits.
        with mock.patch.dict(AUGMENTATIONS, {"candidate": candidate["augment"]}):
            for seed in train_seeds:
                train = trains[seed]
                model = PixelNetRecogniser(**{**candidate["params"], "augment": "candidate"})
                start = time.perf_counter()
                model.fit(train.scanlines, train.labels)
                seconds.append(time.perf_counter() - start)
                rows.append(score(model, frames, groups))
        table = np.array(rows)
        mean = "".join(f"{v:6.1f}" for v in table[:, :3].mean(axis=0))
        mean += "".join(f"{v:7.1f}" for v in table[:, 3:].mean(axis=0))
        print(
            f"  {name:28s}{mean}{table[:, 1].std(ddof=1) if len(rows) > 1 else 0.0:8.1f}"
            f"{np.mean(seconds):7.1f}",
            flush=True,
        )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--only", help="candidate names separated by ; (default: all)")
    parser.add_argument("--train-seeds", default="0,1,2", help="paper-train seeds")
    parser.add_argument("--n", type=int, default=3_000, help="validation frames")
    parser.add_argument(
        "--validation-seed", type=int, default=VALIDATION_SEED, help="large-test mix seed"
    )
    args = parser.parse_args()
    names = args.only.split(";") if args.only else list(CANDIDATES)
    unknown = [n for n in names if n not in CANDIDATES]
    if unknown:
        parser.error(f"unknown candidates {unknown}; known: {list(CANDIDATES)}")
    run(names, [int(s) for s in args.train_seeds.split(",")], args.n, args.validation_seed)


if __name__ == "__main__":
    main()
