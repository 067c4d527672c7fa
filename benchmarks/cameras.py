"""How the pixel network reads another line camera, and what it costs: two ways side by side.

For the TSL1401-like (128 px, 54°) and the TSL3301-like (102 px, 40°) cameras, on large-test's
mix and seed rendered with each (3,000 frames), the shipped ``pixelnet-sim`` (trained on K213
frames) reads the frames

1. as ``predict`` does: resampled onto the K213's angular pitch and read in 64-pixel windows
   (``Recogniser._predict_resampled``);
2. the whole field squeezed into 64 pixels, as if the camera were a K213 (the naive way),

and the script prints ball presence, ball location, rate and pixel accuracy of each, with the
K213's own figures on its large-test of the same size as the anchor, and the time per frame of
each way beside the K213's (the ratio). With ``--breakdown`` it prints instead where the region
methods lose on the other cameras: ball location on still and turning frames and on near, far
and border balls, each method fitted on the camera's paper-train. A script that prints, not a
test; run it on an otherwise idle machine for the times.
"""

from __future__ import annotations

import argparse
import time

from linescan.cameras import K213, TSL1401, TSL3301, LineCameraSpec, pixel_map, resample_scanlines
from linescan.data.protocols import large_test, paper_train
from linescan.evaluation.benchmark import breakdown, fit_recogniser, score_set
from linescan.evaluation.metrics import summarise
from linescan.perception.registry import make_recogniser
from linescan.representations.percept import Percept
from linescan.validation import as_scanlines
from linescan.world import world_with_camera

FIGURES = ("ball_presence", "ball_location", "rate", "pixel_accuracy")
#: The region methods and the scene groups of ``--breakdown``.
REGION_METHODS = ("threshold", "threshold-std", "fuzzy-v1", "fuzzy-v2", "neuro-fuzzy")
GROUPS = ("stationary", "turning", "near", "far", "border")


def print_breakdown(frames_n: int, seed: int) -> None:
    """Ball location (percent) by scene group, each region method on each camera."""
    print(f"{'':24s} " + "  ".join(f"{g:>10s}" for g in GROUPS))
    for camera in (K213, TSL1401, TSL3301):
        world = world_with_camera(camera)
        train = paper_train(0, world=world)
        test = large_test(seed, n=frames_n, world=world)
        groups = breakdown(test)
        for method in REGION_METHODS:
            percept = fit_recogniser(method, train).predict(test.scanlines, camera=camera)
            scores = score_set(test, percept)
            cells = []
            for group in GROUPS:
                figures = {m.name: m.value for m in summarise(scores.subset(groups[group]))}
                cells.append(f"{figures['ball_location']:10.1f}")
            print(f"{camera.name + ' ' + method:24s} " + "  ".join(cells))


def squeezed(recogniser, scanlines, camera: LineCameraSpec) -> Percept:
    """The naive way: the camera's whole field resampled into the K213's 64 pixels."""
    as_k213 = LineCameraSpec(K213.n_pixels, camera.fov)
    x = resample_scanlines(as_scanlines(scanlines, camera=camera), camera, as_k213)
    labels = recogniser._predict(x, K213).labels
    return Percept.from_labels(labels[:, pixel_map(as_k213, camera)], camera=camera)


def row(name: str, frames, run, repeats: int = 3) -> float:
    """Print one way's figures and its best time per frame of ``repeats`` runs; return the time."""
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        percept = run()
        times.append(time.perf_counter() - start)
    per_frame = min(times) / len(frames) * 1e6
    figures = {m.name: m.value for m in summarise(score_set(frames, percept))}
    cells = "  ".join(f"{figures[f]:6.1f}" for f in FIGURES)
    print(f"{name:38s} {cells}  {per_frame:8.1f} µs/frame")
    return per_frame


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=3000)
    parser.add_argument("--seed", type=int, default=1000)
    parser.add_argument("--breakdown", action="store_true", help="where the region methods lose")
    args = parser.parse_args()
    if args.breakdown:
        print_breakdown(args.frames, args.seed)
        return
    network = make_recogniser("pixelnet-sim")
    network.predict(large_test(args.seed, n=10).scanlines)  # first call: imports, caches
    print(f"{'':38s} {'  '.join(f[:6].rjust(6) for f in FIGURES)}")
    k213 = large_test(args.seed, n=args.frames)
    base = row("k213: its own frames", k213, lambda: network.predict(k213.scanlines))
    for camera in (TSL1401, TSL3301):
        frames = large_test(args.seed, n=args.frames, world=world_with_camera(camera))
        pitch = row(
            f"{camera.name}: K213 pitch + 64-px windows",
            frames,
            lambda f=frames, c=camera: network.predict(f.scanlines, camera=c),
        )
        squeeze = row(
            f"{camera.name}: squeezed into 64 px",
            frames,
            lambda f=frames, c=camera: squeezed(network, f.scanlines, c),
        )
        ratios = f"×{pitch / base:.2f}, ×{squeeze / base:.2f}"
        print(f"{'':38s} time per frame against the K213's: {ratios}")


if __name__ == "__main__":
    main()
