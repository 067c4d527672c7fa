"""Speed of the paper's region recognisers, and the numbers behind their defaults.

Run on one core, more than once (the machine is shared)::

    taskset -c 0 python benchmarks/recognise.py            # speed
    taskset -c 0 python benchmarks/recognise.py --study    # also edge threshold and std scale

Prints, for each method (the compiled kernels): frames/s over 100,000 rendered frames in one
batch, for the labelling alone (regions, rules, painting) and for the whole ``predict`` (which adds
input validation and ``Percept.from_labels``), and the latency of one frame; then the fuzzy
inference against simpful's on the same (mean, std) inputs. Targets: 1,000,000 frames/s batched,
100 µs for one frame.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

from linescan.jit import HAVE_NUMBA
from linescan.perception.edges import find_regions, paint_regions
from linescan.perception.registry import make_recogniser
from linescan.validation import as_scanlines
from timing import best_time, seconds_per_call

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
import oracles

METHODS = ("threshold", "threshold-std", "fuzzy-v1", "fuzzy-v2", "fuzzy-v3", "fuzzy-v2-argmax")
N_FRAMES = 100_000


def realistic_frames(n: int, seed: int = 1) -> tuple[np.ndarray, np.ndarray | None, str]:
    """Rendered ``large-test`` frames tiled to ``n``, or synthetic ones if there is no simulator."""
    try:
        from linescan.data.protocols import large_test
    except ImportError:
        rng = np.random.default_rng(seed)
        base = np.repeat(rng.uniform(10, 220, size=(n, 4)), 16, axis=1)
        noisy = base + rng.normal(0, 6, size=base.shape)
        return np.clip(np.rint(noisy), 0, 255).astype(np.uint8), None, "synthetic"
    frames = large_test(seed=seed, n=10_000)
    reps = -(-n // len(frames))
    return np.tile(frames.scanlines, (reps, 1))[:n], frames.labels, "rendered large-test"


def speed(frames: np.ndarray) -> None:
    x = as_scanlines(frames)
    # One kernel per step: compiled where numba is installed; the interpreted fallback is for
    # checking only (far too slow for 100,000 frames). The numpy oracle of the tests is timed
    # beside it for the ratio.
    backends = ["numba"] if HAVE_NUMBA else ["python"]
    print(f"{'method':16s} {'backend':7s} {'label fps':>11s} {'predict fps':>12s} {'1 frame':>9s}")
    from linescan.data.protocols import paper_train

    train = paper_train(0)
    runs = [(m, b) for m in METHODS for b in backends] + [("neural", "-")]
    for method, backend in runs:
        if method == "neural":  # no regions: it reads the 64 pixels directly
            rec = make_recogniser(method).fit(train.scanlines, train.labels)
            t_label = np.nan
        else:
            rec = make_recogniser(method, backend=backend)
            rec.predict(frames[:10])  # compile / warm up

            def label(rec=rec) -> np.ndarray:
                regions = find_regions(x, rec.edge_threshold, rec.backend)
                return paint_regions(regions, rec.label_regions(regions))

            t_label = best_time(label)
        t_predict = best_time(lambda rec=rec: rec.predict(frames))
        one = frames[0]
        latency = seconds_per_call(lambda rec=rec, one=one: rec.predict(one))
        label_fps = "-" if np.isnan(t_label) else f"{len(x) / t_label:,.0f}"
        print(
            f"{method:16s} {backend:7s} {label_fps:>11s} {len(x) / t_predict:12,.0f}"
            f" {latency * 1e6:7.1f}µs"
        )
    oracle = best_time(lambda: oracles.regions(x, 0.2))
    kernel = best_time(lambda: find_regions(x, 0.2))
    print(
        f"regions alone: kernel {len(x) / kernel:,.0f} frames/s, numpy oracle (tests/oracles.py)"
        f" {len(x) / oracle:,.0f} frames/s, ratio {oracle / kernel:.1f}"
    )


def versus_simpful(frames: np.ndarray) -> None:
    try:
        import simpful  # noqa: F401
    except ImportError:
        print("simpful not installed: no comparison")
        return
    import sys
    from pathlib import Path

    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
    from linescan.perception.fuzzy import PAPER_MAX, defuzzify_strengths, rule_strengths
    from test_fuzzy import simpful_output, simpful_system

    regions = find_regions(as_scanlines(frames[:2000]))
    mean, std = regions.mean, regions.std
    n_simpful = min(3000, mean.size)
    print(f"\nfuzzy inference on {mean.size:,} regions (simpful on the first {n_simpful:,}):")
    for version in (1, 2, 3):
        ours = best_time(
            lambda v=version: defuzzify_strengths(rule_strengths(mean, std, v, *PAPER_MAX[v]))
        )
        system = simpful_system(version)
        start = time.perf_counter()
        for m, s in zip(mean[:n_simpful], std[:n_simpful], strict=True):
            simpful_output(system, m, s)
        theirs = time.perf_counter() - start
        per_ours, per_theirs = ours / mean.size, theirs / n_simpful
        print(
            f"  version {version}: linescan {per_ours * 1e9:7.1f} ns/region, simpful"
            f" {per_theirs * 1e6:7.1f} µs/region, ratio {per_theirs / per_ours:,.0f}x"
        )


def study(scanlines: np.ndarray, labels: np.ndarray) -> None:
    """The tables of docs/paper.md: the std scale and the edge threshold."""
    from linescan.evaluation.metrics import evaluate

    x = as_scanlines(scanlines)
    # Statistics of the true wall and ball runs (at least 4 pixels) of each frame.
    change = np.ones(labels.shape, dtype=bool)
    change[:, 1:] = labels[:, 1:] != labels[:, :-1]
    run_id = np.cumsum(change.ravel()) - 1
    counts = np.bincount(run_id)
    run_label = labels.ravel()[change.ravel()]
    mean = np.bincount(run_id, x.ravel()) / counts
    std = np.sqrt(np.bincount(run_id, (x.ravel() - mean[run_id]) ** 2) / counts)
    keep = counts >= 4
    print("\nstd (pixels on [0, 1]) of true runs of >= 4 pixels:")
    for code, name in ((0, "wall"), (1, "ball"), (2, "goal")):
        v = std[keep & (run_label == code)]
        q = np.percentile(v, [5, 25, 50, 75, 95])
        print(
            f"  {name}: n={v.size:6d} percentiles 5/25/50/75/95: " + " ".join(f"{p:.4f}" for p in q)
        )
    wall, ball = std[keep & (run_label == 0)], std[keep & (run_label == 1)]
    cuts = np.linspace(0.0, 0.2, 2001)
    balanced = [((ball > c).mean() + (wall <= c).mean()) / 2 for c in cuts]
    best = cuts[int(np.argmax(balanced))]
    print(f"  best ball/wall cut on the std: {best:.4f} (balanced accuracy {max(balanced):.3f});")
    for scale in (1.0, 2.0, 4.0, 6.0, 8.0):
        at = ((scale * ball > 0.3).mean() + (scale * wall <= 0.3).mean()) / 2
        print(
            f"  scale {scale:.0f}: the paper's 0.3 is a cut at std {0.3 / scale:.4f},"
            f" balanced {at:.3f}"
        )
    cv_w, cv_b = wall / mean[keep & (run_label == 0)], ball / mean[keep & (run_label == 1)]
    at = ((cv_b > 0.3).mean() + (cv_w <= 0.3).mean()) / 2
    print(f"  std / mean at 0.3: balanced {at:.3f}")

    print("\ngrey level (pixels on [0, 1]) of true pixels: mean, 5th and 95th percentile")
    from linescan.data.protocols import large_test
    from linescan.labels import distance_class

    frames = large_test(seed=1, n=10_000)  # the frames above, with their ball distances
    x_all, cls = frames.scanlines / 255.0, distance_class(frames.ball_distance)
    groups = [("wall", frames.labels == 0)] + [
        (f"{name} ball", (frames.labels == 1) & (cls[:, None] == code))
        for code, name in enumerate(("near", "middle", "far"))
    ]
    for name, mask in groups:
        v = x_all[mask]
        low, high = np.percentile(v, [5, 95])
        print(f"  {name:11s} mean {v.mean():.3f}  p5 {low:.3f}  p95 {high:.3f}  (n={v.size})")
    far = x_all[(frames.labels == 1) & (cls[:, None] == 2)]
    print(f"  far-ball pixels below threshold1 = 0.4: {100 * np.mean(far < 0.4):.1f} %")

    print("\nfuzzy-v1 under other readings of Figure 9: ball presence / location / rate (%)")
    readings = (
        ("as coded: SMALL ends at M/2 = 0.5 and Max/2 = 0.05", {}),
        ("SMALL spans [0, M] and [0, Max]", {"mean_max": 2.0, "std_max": 0.2}),
        ("STDEV SMALL spans [0, Max] only", {"std_max": 0.2}),
    )
    for text, params in readings:
        percept = make_recogniser("fuzzy-v1", **params).predict(scanlines)
        m = {metric.name: metric.value for metric in evaluate(labels, percept)}
        print(f"  {text:52s} {m['ball_presence']:.1f} / {m['ball_location']:.1f} / {m['rate']:.1f}")

    print("\nedge threshold: ball presence / location / rate (%) on the same frames")
    for threshold in (0.1, 0.15, 0.2, 0.25, 0.3, 0.4):
        cells = []
        for method in ("threshold", "threshold-std", "fuzzy-v1", "fuzzy-v2", "fuzzy-v3"):
            percept = make_recogniser(method, edge_threshold=threshold).predict(scanlines)
            m = {metric.name: metric.value for metric in evaluate(labels, percept)}
            cells.append(
                f"{method} {m['ball_presence']:.0f}/{m['ball_location']:.0f}/{m['rate']:.0f}"
            )
        print(f"  {threshold:.2f}: " + " | ".join(cells))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=N_FRAMES)
    parser.add_argument("--study", action="store_true", help="also print the calibration tables")
    args = parser.parse_args()
    frames, labels, source = realistic_frames(args.frames)
    print(f"{len(frames):,} frames ({source}); numba {'yes' if HAVE_NUMBA else 'no'}\n")
    speed(frames)
    versus_simpful(frames)
    if args.study and labels is not None:
        n = min(len(frames), len(labels))
        study(frames[:n], labels[:n])


if __name__ == "__main__":
    main()
