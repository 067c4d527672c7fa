"""The pixel network: which architecture (measured), robustness when the world changes, speed.

Run on one core (the machine is shared)::

    taskset -c 0 python benchmarks/pixelnet.py --compare      # architectures, same data and budget
    taskset -c 0 python benchmarks/pixelnet.py --robustness   # shipped model vs neuro-fuzzy
    taskset -c 0 python benchmarks/pixelnet.py --speed        # frames/s and one-frame latency
    taskset -c 0 python benchmarks/pixelnet.py --score shipped other.json   # trained models
    taskset -c 0 python benchmarks/pixelnet.py --prior --frames 30000 --epochs 6  # world prior

``--compare`` trains each candidate on the same simulated frames (``simulated_training_set``,
seed 7, apart from the shipped model's seed 0; ``--set motion`` for the motion set) for the same
number of passes and scores it on a validation set drawn from a seed no test set uses (large-test
mix, seed 2,000,000, default world) and on the same scenes with an opponent in view.
``--robustness`` scores the shipped model and ``neuro-fuzzy`` (fitted on paper-train 0) on
large-test (seed 1000) in worlds changed one number at a time. ``--speed`` times ``predict`` on
100,000 frames in one batch and on one frame, through the shipped path (numpy passes of 64
frames, the one-ball kernel), through one numpy pass over the whole batch and with the mirror
average, side by side. ``--score`` takes model files written by ``linescan train`` (``shipped``
is the package's) and scores each as saved and with ``mirror_average`` on: large-test (seed
1000), the opponent pairing, large-test's first ``--n`` frames in every changed world, and
single frames of ``episodes`` (seed 1000, 4,000 frames, the sequence benchmark's test set).
"""

from __future__ import annotations

import argparse
import time
from dataclasses import replace
from pathlib import Path

import numpy as np

from linescan.data import large_test, paper_train
from linescan.data.frames import FrameSet
from linescan.evaluation import score_set, summarise
from linescan.evaluation.sequences import sequence_splits
from linescan.labels import Label
from linescan.perception.pixelnet import (
    SCORE_CHUNK,
    PixelNetRecogniser,
    ShippedPixelNet,
    frame_features,
    multiply_adds,
    network_forward,
    one_ball,
)
from linescan.perception.registry import load_recogniser, make_recogniser
from linescan.play.episodes import episodes
from linescan.representations.percept import Percept
from linescan.training import (
    DEFAULT_WORLD_TRAINING,
    PRIOR_TRAINING,
    SHIPPED_PARAMS,
    TRAINING,
    TRAINING_SETS,
    TrainingSpec,
    WorldVariation,
    opponents_in_view,
    simulated_training_set,
)
from linescan.world import DEFAULT_WORLD, render

FIGURES = ("ball_presence", "ball_location", "pixel_accuracy", "goal_presence", "f1_robot")
VALIDATION_SEED = 2_000_000
N_SPEED_FRAMES = 100_000
#: Where the opponent of the paired scenes stands: 0.08-0.8 m ahead, bearing within ±0.6 fields
#: of view (fixed here, so that the figures stay comparable when the training set changes).
OPPONENT_PLACEMENT = TrainingSpec(opponent_distance=(0.08, 0.8), opponent_bearing=0.6)

#: The candidates: name -> hyper-parameters beside SHIPPED_PARAMS.
WHOLE_LINE = (1, 2, 4, 8, 16, 32)
CANDIDATES = {
    "window MLP 15-24-24": {"window": 15, "kernel": 1, "dilations": (1,), "channels": 24},
    "CNN 16ch d1-32": {"dilations": WHOLE_LINE, "channels": 16},
    "CNN 24ch d1-32": {"dilations": WHOLE_LINE, "channels": 24},
    "separable 16ch d1-32": {"dilations": WHOLE_LINE, "channels": 16, "separable": True},
    "separable 24ch d1-32": {"dilations": WHOLE_LINE, "channels": 24, "separable": True},
    "separable 32ch d1-32": {"dilations": WHOLE_LINE, "channels": 32, "separable": True},
}


def figures(recogniser, frames) -> dict[str, float]:
    """The figures of :data:`FIGURES` (percent) of a recogniser on labelled frames."""
    metrics = summarise(score_set(frames, recogniser.predict(frames.scanlines)))
    return {m.name: m.value for m in metrics if m.name in FIGURES}


def macs_per_pixel(params: dict) -> int:
    return multiply_adds(PixelNetRecogniser(**params).layers)


def speed_frames(n: int) -> np.ndarray:
    """``n`` scanlines to time on: 10,000 frames of the large-test mix, repeated."""
    x = large_test(VALIDATION_SEED + 2, n=min(n, 10_000)).scanlines
    return np.tile(x, (-(-n // x.shape[0]), 1))[:n]


def speeds(recogniser, x: np.ndarray, repeats: int = 3) -> tuple[float, float]:
    """Best batched frames/s over ``repeats`` runs on the frames ``x``, and the median
    one-frame time in µs over 200 calls (the best of a loaded machine's runs is the figure it
    can reach)."""
    n = x.shape[0]
    recogniser.predict(x[:10])  # compile (or load the compiled kernel) outside the timing
    rate = 0.0
    for _ in range(repeats):
        start = time.perf_counter()
        recogniser.predict(x)
        rate = max(rate, n / (time.perf_counter() - start))
    times = []
    for _ in range(200):
        start = time.perf_counter()
        recogniser.predict(x[:1])
        times.append(time.perf_counter() - start)
    return rate, float(np.median(times)) * 1e6


def paired_opponents(n: int, seed: int) -> tuple[object, object]:
    """The same scenes twice, without and with an opponent placed in view (where it fits).

    Scenes of the large-test mix (``seed``), one opponent per frame (``opponents_in_view``),
    both renderings from the same noise seed; frames where no opponent fitted are left out of
    both.
    """
    scenes = large_test(seed, n=n)
    rng = np.random.default_rng(seed)
    opponent = opponents_in_view(
        rng, scenes.robot_pose, scenes.ball_xy, OPPONENT_PLACEMENT, DEFAULT_WORLD
    )
    keep = np.isfinite(opponent[:, 0])
    sets = []
    for opp in (None, opponent[keep]):
        shot = render(
            scenes.robot_pose[keep],
            scenes.ball_xy[keep],
            opponent_pose=opp,
            turn_rate=scenes.turn_rate[keep],
            rng=seed,
            camera_seed=0,
        )
        sets.append(
            FrameSet(
                scanlines=shot.scanlines,
                labels=shot.labels,
                ball_extent=shot.ball_extent,
                goal_extent=shot.goal_extent,
                ball_distance=shot.ball_distance,
            )
        )
    return sets[0], sets[1]


def compare(n_frames: int, epochs: int, n_val: int, training_set: str = "shipped") -> None:
    train = simulated_training_set(n_frames, seed=7, spec=TRAINING_SETS[training_set])
    x, y = train.scanlines / 255.0, train.labels
    plain, crowded = paired_opponents(n_val, VALIDATION_SEED)
    timing = speed_frames(20_000)
    print(
        f"architectures, each fitted on {n_frames} simulated frames ({training_set!r} set)"
        f" x {epochs} epochs; "
        f"validation: the large-test mix, seed {VALIDATION_SEED}, {n_val} scenes without and "
        "with an opponent in view"
    )
    head = "".join(f"{f:>16s}" for f in FIGURES)
    print(
        f"  {'candidate':22s}{'MAC/px':>8s}{head}{'opp. loc':>10s}{'fit s':>8s}{'frames/s':>10s}"
        f"{'1 frame us':>11s}"
    )
    for name, extra in CANDIDATES.items():
        params = {**SHIPPED_PARAMS, **extra, "n_epochs": epochs}
        model = PixelNetRecogniser(**params)
        start = time.perf_counter()
        model.fit_frames(x, y)
        fit_s = time.perf_counter() - start
        f = figures(model, plain)
        g = figures(model, crowded)
        row = "".join(f"{f.get(k, float('nan')):16.2f}" for k in FIGURES[:-1])
        row += f"{g['f1_robot']:16.2f}{g['ball_location']:10.2f}"
        rate, one = speeds(model, timing)
        print(f"  {name:22s}{macs_per_pixel(params):8d}{row}{fit_s:8.1f}{rate:10.0f}{one:11.0f}")


#: The world-prior study: training set and channels, beside SHIPPED_PARAMS.
PRIOR_CANDIDATES = {
    "varied worlds, 24 ch": (TRAINING, 24),
    "varied worlds, 48 ch": (TRAINING, 48),
    "prior 0.25, 48 ch": (PRIOR_TRAINING, 48),
    "prior 0.5, 48 ch": (replace(TRAINING, variation=WorldVariation(default_share=0.5)), 48),
    "default world, 24 ch": (DEFAULT_WORLD_TRAINING, 24),
}


def prior_study(n_frames: int, epochs: int, n_val: int) -> None:
    """Each candidate of :data:`PRIOR_CANDIDATES` fitted on its own set (seed 7) for the same
    passes, scored on the validation scenes without and with an opponent and on the validation
    mix in every changed world."""
    plain, crowded = paired_opponents(n_val, VALIDATION_SEED)
    worlds = {name: large_test(VALIDATION_SEED, n=n_val, world=w) for name, w in variants().items()}
    print(
        f"world prior and width, each fitted on {n_frames} frames of its set (seed 7) x {epochs}"
        f" epochs; validation: the large-test mix, seed {VALIDATION_SEED}, {n_val} scenes"
    )
    head = ["presence", "location", "pixel acc.", "opp. loc", "worst world"]
    print(f"  {'candidate':24s}" + "".join(f"{h:>12s}" for h in head) + "  (which)")
    for name, (spec, channels) in PRIOR_CANDIDATES.items():
        train = simulated_training_set(n_frames, seed=7, spec=spec)
        model = PixelNetRecogniser(**{**SHIPPED_PARAMS, "channels": channels, "n_epochs": epochs})
        model.fit_frames(train.scanlines / 255.0, train.labels)
        f = figures(model, plain)
        loc = {w: figures(model, frames)["ball_location"] for w, frames in worlds.items()}
        which = min((v - loc["default"], w) for w, v in loc.items() if w != "default")
        row = [f["ball_presence"], f["ball_location"], f["pixel_accuracy"]]
        row += [figures(model, crowded)["ball_location"], which[0]]
        print(f"  {name:24s}" + "".join(f"{v:12.2f}" for v in row) + f"  ({which[1]})", flush=True)


def variants() -> dict[str, object]:
    w = DEFAULT_WORLD
    return {
        "default": w,
        "read noise x2": replace(
            w, sensor=replace(w.sensor, read_noise_std=2 * w.sensor.read_noise_std)
        ),
        "illum. decay x0.5": replace(
            w, shading=replace(w.shading, illumination_decay=0.5 * w.shading.illumination_decay)
        ),
        "illum. decay x2": replace(
            w, shading=replace(w.shading, illumination_decay=2 * w.shading.illumination_decay)
        ),
        "exposure adapt. off": replace(w, sensor=replace(w.sensor, gain_exponent=0.0)),
        "ball brighter (0.85)": replace(w, ball=replace(w.ball, reflectance=0.85)),
        "ball darker (0.65)": replace(w, ball=replace(w.ball, reflectance=0.65)),
        "walls 10 % darker": replace(
            w, field=replace(w.field, wall_reflectance=0.9 * w.field.wall_reflectance)
        ),
    }


def robustness(n: int) -> None:
    shipped = make_recogniser("pixelnet-sim")
    train = paper_train(0)
    others = {
        "neuro-fuzzy": make_recogniser("neuro-fuzzy").fit(train.scanlines, train.labels),
        "pixelnet (110)": make_recogniser("pixelnet").fit(train.scanlines, train.labels),
    }
    methods = {"pixelnet-sim": shipped, **others}
    print(f"ball location (%) on large-test (seed 1000, {n} frames) when the world changes")
    print(f"  {'world':24s}" + "".join(f"{m:>16s}" for m in methods))
    base = {}
    for name, world in variants().items():
        frames = large_test(1000, n=n, world=world)
        row = ""
        for method, model in methods.items():
            value = figures(model, frames)["ball_location"]
            base.setdefault(method, value)
            row += f"{value:10.2f} ({value - base[method]:+5.1f})"
        print(f"  {name:24s}{row}")
    frames = large_test(1000, n=n, camera_seed=12345)
    row = "".join(
        f"{figures(m, frames)['ball_location']:10.2f} "
        f"({figures(m, frames)['ball_location'] - base[k]:+5.1f})"
        for k, m in methods.items()
    )
    print(f"  {'unseen camera (12345)':24s}{row}")
    plain, crowded = paired_opponents(n, 1000)
    row = ""
    for model in methods.values():
        without = figures(model, plain)["ball_location"]
        value = figures(model, crowded)["ball_location"]
        row += f"{value:10.2f} ({value - without:+5.1f})"
    print(f"  {'opponent in view *':24s}{row}")
    g = figures(shipped, crowded)
    print(
        f"  * {len(crowded)} large-test scenes with an opponent placed in view, against the same"
        f" scenes without; robot F1 of pixelnet-sim: {g['f1_robot']:.2f} %"
    )


class NumpyPath(ShippedPixelNet):
    """The shipped model predicting all frames in one numpy im2col pass, with the numpy one-ball
    clean-up (the earlier prediction path, and the tests' oracle), behind the same ``predict``
    (input checks, percept, distance) as the shipped path."""

    def _predict(self, scanlines: np.ndarray, camera=None) -> Percept:
        scores, _ = network_forward(frame_features(scanlines), self.parameters_, self.layers)
        return Percept.from_labels(one_ball(scores), camera=camera or self.camera)


def speed(extra: list[str] | None = None) -> None:
    """The shipped path against one numpy pass and the mirror average, and any model files in
    ``extra`` (as saved and with the mirror average), all timed in turn."""
    model = make_recogniser("pixelnet-sim")
    print(
        f"pixelnet-sim ({multiply_adds(model.layers):,} MAC/px), one core; batched: best of 3 on"
        f" {N_SPEED_FRAMES:,} frames; one frame: median of 400 (the two paths taken in turn, so"
        " that a loaded machine's swings fall on both)"
    )
    mirrored = make_recogniser("pixelnet-sim")
    mirrored.mirror_average = True
    paths = {
        "one numpy pass, numpy one-ball": NumpyPath(),
        f"{SCORE_CHUNK}-frame passes, one-ball kernel": model,
        "the same, mirror average": mirrored,
    }
    for path in extra or []:
        for mirror in (False, True):
            other = load_recogniser(path)
            other.mirror_average = mirror
            name = f"{Path(path).stem} ({multiply_adds(other.layers):,} MAC/px)"
            paths[name + (", mirror" if mirror else "")] = other
    x = speed_frames(N_SPEED_FRAMES)
    rate = dict.fromkeys(paths, 0.0)
    times: dict[str, list[float]] = {name: [] for name in paths}
    for path in paths.values():
        path.predict(x[:10])  # compile (or load the compiled kernel) outside the timing
    for _ in range(3):
        for name, path in paths.items():
            start = time.perf_counter()
            path.predict(x)
            rate[name] = max(rate[name], x.shape[0] / (time.perf_counter() - start))
    for _ in range(400):
        for name, path in paths.items():
            start = time.perf_counter()
            path.predict(x[:1])
            times[name].append(time.perf_counter() - start)
    one = {name: float(np.median(t)) * 1e6 for name, t in times.items()}
    print(f"  {'inference path':44s}{'frames/s':>10s}{'1 frame us':>12s}")
    for name in paths:
        print(f"  {name:44s}{rate[name]:10,.0f}{one[name]:12.0f}")
    (slow, fast, both), (slow_one, fast_one, both_one) = (
        list(rate.values())[:3],
        list(one.values())[:3],
    )
    print(
        f"  shipped / one pass: {fast / slow:.1f}x batched, {slow_one / fast_one:.2f}x one frame;"
        f" targets >= 50,000 frames/s ({fast / 50_000:.2f}x of it), <= 300 us"
    )
    print(
        f"  mirror average / shipped: {fast / both:.1f}x the time batched,"
        f" {both_one / fast_one:.2f}x one frame"
    )


def episode_figures(recogniser, frames) -> dict[str, float]:
    """Single-frame ball location over all frames and over turning ones, and false balls."""
    percept = recogniser.predict(frames.scanlines)
    located = score_set(frames, percept).ball_location_ok
    splits = sequence_splits(frames)
    turning, no_ball = splits["turning"], splits["no-ball"]
    seen = (percept.labels == Label.BALL).any(axis=1)
    return {
        "location": 100 * float(np.mean(located)),
        "turning": 100 * float(np.mean(located[turning])),
        "false balls": 100 * float(np.mean(seen[no_ball])),
    }


def score_models(paths: list[str], n: int) -> None:
    models = {}
    for path in paths:
        for mirror in (False, True):
            model = make_recogniser("pixelnet-sim") if path == "shipped" else load_recogniser(path)
            model.mirror_average = mirror
            models[f"{path}{' +mirror' if mirror else ''}"] = model
    test = large_test(1000)
    plain, crowded = paired_opponents(n, 1000)
    worlds = {name: large_test(1000, n=n, world=w) for name, w in variants().items()}
    worlds["unseen camera (12345)"] = large_test(1000, n=n, camera_seed=12345)
    sequence = episodes(1000, n=4000)
    print(
        f"trained models on large-test (seed 1000); opponent pairing ({len(plain)} scenes);"
        f" worst change of ball location over the changed worlds ({n} frames each);"
        " single frames of episodes (seed 1000, 4,000 frames)"
    )
    head = [
        "presence",
        "location",
        "pixel acc.",
        "opp. drop",
        "worst world",
        "ep. loc",
        "ep. turn",
        "ep. false",
    ]
    print(f"  {'model':44s}" + "".join(f"{h:>12s}" for h in head))
    for name, model in models.items():
        f = figures(model, test)
        drop = figures(model, crowded)["ball_location"] - figures(model, plain)["ball_location"]
        loc = {w: figures(model, frames)["ball_location"] for w, frames in worlds.items()}
        worst = min(v - loc["default"] for w, v in loc.items() if w != "default")
        e = episode_figures(model, sequence)
        row = [
            f["ball_presence"],
            f["ball_location"],
            f["pixel_accuracy"],
            drop,
            worst,
            e["location"],
            e["turning"],
            e["false balls"],
        ]
        print(f"  {name[-44:]:44s}" + "".join(f"{v:12.2f}" for v in row), flush=True)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--compare", action="store_true")
    parser.add_argument("--robustness", action="store_true")
    parser.add_argument("--speed", action="store_true")
    parser.add_argument("--prior", action="store_true", help="the world-prior study")
    parser.add_argument(
        "--with", dest="extra", nargs="+", default=[], metavar="MODEL", help="--speed: also these"
    )
    parser.add_argument("--score", nargs="+", metavar="MODEL", help="model files, or 'shipped'")
    parser.add_argument("--frames", type=int, default=10_000, help="--compare training frames")
    parser.add_argument("--epochs", type=int, default=4, help="--compare epochs")
    parser.add_argument("--n", type=int, default=3_000, help="validation / robustness frames")
    parser.add_argument(
        "--set",
        dest="training_set",
        choices=sorted(TRAINING_SETS),
        default="shipped",
        help="--compare training set",
    )
    args = parser.parse_args()
    if args.score:
        score_models(args.score, args.n)
        return
    if args.prior:
        prior_study(args.frames, args.epochs, args.n)
        return
    if not (args.compare or args.robustness or args.speed):
        args.compare = args.robustness = args.speed = True
    if args.compare:
        compare(args.frames, args.epochs, args.n, args.training_set)
    if args.robustness:
        robustness(args.n)
    if args.speed:
        speed(args.extra)


if __name__ == "__main__":
    main()
