"""The tracking recogniser's rules on validation sequences: which settings locate the ball best.

The tracker's evidence rules (``TrackingConfig``: ``sure_evidence``, ``track_evidence``,
``steady_evidence``, ``steady_turn_rate``) trade first sightings reported at once against false
balls, and where the trade lies depends on how good the inner recogniser is in fast turns. This
script scores a grid of settings over one inner recogniser on ``episodes`` sequences that nothing
is fitted or tested on (seeds 11, 12, 13 by default; the benchmark's test sequence is seed 1000)
and prints, per setting, ball location over all frames and over turning frames, and false balls
in the frames without one, for each seed and their mean. ::

    python benchmarks/tracking_rules.py --model pixelnet-motion \\
        --grid sure_evidence=none,0.7,0.8 track_evidence=none,0.8

``--misses`` also prints, for the defaults, where the tracked errors lie (``error_breakdown``,
summed over the seeds) and how much ball probability the inner recogniser gave the true ball
pixels of the balls it missed in a fast turn, against the most it gave any pixel of a fast
frame without a ball: whether a prior from the track could tip them.

``--model`` takes a method name (``pixelnet-motion``, ``pixelnet-sim``, ``neuro-fuzzy`` fitted on
``episodes`` seed 100 as the benchmark fits it) or a saved model file. A value ``none`` turns an
optional rule off; ``default`` in ``--grid`` stands for the inner recogniser's own defaults
(:func:`linescan.modeling.tracking.tracking_config_for`).
"""

from __future__ import annotations

import argparse
import itertools
from dataclasses import replace
from pathlib import Path

import numpy as np

from linescan.evaluation import score_set
from linescan.evaluation.sequences import error_breakdown, sequence_splits
from linescan.labels import Label
from linescan.modeling.odometry import encoder_turn_rates
from linescan.modeling.tracking import (
    TrackingConfig,
    TrackingRecogniser,
    tracking_config_for,
)
from linescan.perception.registry import load_recogniser, make_recogniser
from linescan.platform.simulated import robot_description
from linescan.play.episodes import episodes
from linescan.world.render import render

#: ``episodes`` seeds the rules are chosen on: apart from the test sequence (1000), from what the
#: benchmark fits ``neuro-fuzzy`` on (100) and from every training chunk.
VALIDATION_SEEDS = (11, 12, 13)


def inner_recogniser(name: str):
    """A method by name (fitted as the episodes benchmark fits it) or a saved model."""
    if Path(name).suffix == ".json":
        return load_recogniser(name)
    recogniser = make_recogniser(name)
    if recogniser.learns:
        fit = episodes(100, n=2000)
        recogniser.fit(fit.scanlines, fit.labels)
    return recogniser


def parse_grid(items: list[str]) -> list[dict[str, float | None]]:
    """``name=v1,v2`` items as every combination of their values."""
    names, values = [], []
    for item in items:
        name, _, text = item.partition("=")
        if name not in TrackingConfig.__dataclass_fields__:
            raise SystemExit(f"unknown TrackingConfig field {name!r}")
        names.append(name)
        values.append([None if v == "none" else float(v) for v in text.split(",")])
    return [dict(zip(names, combo, strict=True)) for combo in itertools.product(*values)]


def score(tracker: TrackingRecogniser, frames, splits) -> tuple[float, float, float]:
    """Location over all frames and turning frames, false balls; in percent."""
    percept = tracker.predict_sequence(
        frames.scanlines, frames.encoders, frames.time, frames.episode
    )
    located = score_set(frames, percept).ball_location_ok
    false = np.asarray(percept.ball_seen)[splits["no-ball"]].mean()
    return 100 * located.mean(), 100 * located[splits["turning"]].mean(), 100 * false


def misses(inner, description, sequences, splits, fast: float = 2.0) -> None:
    """Where the tracked errors lie, and the inner recogniser's ball probability on them."""
    tracker = TrackingRecogniser(inner, description)
    counts: dict[tuple[str, ...], int] = {}
    missed_peak, empty_peak, missed_signal, found_signal = [], [], [], []
    for frames, split in zip(sequences, splits, strict=True):
        args = (frames.scanlines, frames.encoders, frames.time, frames.episode)
        tracked = tracker.track_sequence(*args)
        rates = encoder_turn_rates(frames.encoders, frames.time, frames.episode, description)
        # Each pixel's ball probability, from the evidence hook (pixelnet, neuro-fuzzy).
        hook = inner.predict_with_ball_probability
        x = frames.scanlines / 255.0
        single, probability = hook(x, rates) if getattr(inner, "turn_input", False) else hook(x)
        for key, n in error_breakdown(frames, single, tracked, split).items():
            counts[key] = counts.get(key, 0) + n
        ball = frames.labels == Label.BALL
        truth = ball.any(axis=1)
        quick = np.abs(rates) > fast
        located = score_set(frames, tracked.percept).ball_location_ok
        lost = truth & quick & ~located & ~np.asarray(single.ball_seen)
        missed_peak.append(np.where(ball, probability, 0.0).max(axis=1)[lost])
        empty_peak.append(probability.max(axis=1)[~truth & quick])
        signal = ball_signal(frames)
        missed_signal.append(signal[truth & quick & ~located])
        found_signal.append(signal[truth & quick & located])
    print("tracked errors by (error, single frame, track before, turn, split), all seeds:")
    for key, n in sorted(counts.items(), key=lambda item: -item[1])[:12]:
        print(f"  {n:5d}  {' / '.join(key)}")
    quantiles = (0.25, 0.5, 0.75, 0.9)
    missed, empty = np.concatenate(missed_peak), np.concatenate(empty_peak)
    print(
        f"turning faster than {fast:g} rad/s: {missed.size} balls missed by both, the highest "
        f"ball probability on their true pixels at quantiles {quantiles}: "
        f"{np.round(np.quantile(missed, quantiles), 3).tolist()}"
    )
    print(
        f"  and the highest anywhere in the {empty.size} frames without a ball: "
        f"{np.round(np.quantile(empty, quantiles), 3).tolist()}"
    )
    for name, values in (("missed", missed_signal), ("located", found_signal)):
        values = np.concatenate(values)
        print(
            f"  the ball's signal of the {values.size} balls {name} tracked (grey levels, the most"
            " a pixel changes with the ball, noiseless; read noise 4) at those quantiles: "
            f"{np.round(np.quantile(values, quantiles), 1).tolist()}"
        )


def ball_signal(frames) -> np.ndarray:
    """How much the ball changes each frame: the largest change of a pixel's grey level between
    the frame rendered noiseless with and without the ball (0 without a ball)."""
    scene = {"opponent_pose": frames.opponent_pose, "turn_rate": frames.turn_rate}
    kwargs = {**scene, "noiseless": True, "clamp": True}
    with_ball = render(frames.robot_pose, frames.ball_xy, **kwargs).scanlines.astype(float)
    empty = np.full_like(frames.ball_xy, np.nan)
    without = render(frames.robot_pose, empty, **kwargs).scanlines.astype(float)
    return np.abs(with_ball - without).max(axis=1)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--model", default="pixelnet-motion")
    parser.add_argument("--seeds", default=",".join(map(str, VALIDATION_SEEDS)))
    parser.add_argument("-n", type=int, default=4000, help="frames per sequence")
    parser.add_argument("--grid", nargs="*", default=[])
    parser.add_argument("--misses", action="store_true", help="where the errors lie")
    args = parser.parse_args()
    inner = inner_recogniser(args.model)
    description = robot_description()
    base = tracking_config_for(inner)
    seeds = [int(s) for s in args.seeds.split(",")]
    sequences = [episodes(seed, n=args.n) for seed in seeds]
    splits = [sequence_splits(frames) for frames in sequences]
    print(f"{inner.name} tracked on episodes seeds {seeds} ({args.n} frames each); defaults {base}")
    print("location / turning / false balls, %")
    for setting in parse_grid(args.grid) or [{}]:
        tracker = TrackingRecogniser(inner, description, config=replace(base, **setting))
        rows = [score(tracker, f, s) for f, s in zip(sequences, splits, strict=True)]
        each = "  ".join(f"{a:.2f}/{b:.2f}/{c:.2f}" for a, b, c in rows)
        mean = np.mean(rows, axis=0)
        label = " ".join(f"{k}={v}" for k, v in setting.items()) or "defaults"
        print(f"  {label:60s} mean {mean[0]:.2f} / {mean[1]:.2f} / {mean[2]:.2f}   ({each})")
    if args.misses:
        misses(inner, description, sequences, splits)


if __name__ == "__main__":
    main()
