"""Would the pixel network do better in fast sweeps if it knew the turn rate? (issue 10, measured)

A playing robot knows how fast it turns from its wheel encoders, and the turn rate sets the
motion blur of the frame (ω · 20 ms of smear). This study trains the same network twice on the
same frames, once with the frame features alone and once with the turn rate |ω| / 11.5 rad/s
as a sixth feature of every pixel, and scores both, single-frame, on the validation mix of
large-test (seed 2,000,000) and on ``episodes`` (seed 2,500,000), which sweeps at up to
11 rad/s. The turn rate given is the simulator's, which the encoders measure to within their
slip. Nothing here is shipped: it measures whether the input is worth building into the
recogniser, the tracker and the closed loop. ::

    OPENBLAS_NUM_THREADS=1 taskset -c 0 python benchmarks/turn_input.py --set motion
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from linescan.data import large_test
from linescan.data.episodes import episodes
from linescan.evaluation import score_set
from linescan.evaluation.sequences import sequence_splits
from linescan.labels import Label
from linescan.perception import pixelnet as net
from linescan.perception.optim import Adam
from linescan.perception.percept import Percept
from linescan.training import SHIPPED_PARAMS, TRAINING_SETS, simulated_training_set

#: The robot's fastest turn, rad/s (the scale of the turn-rate feature).
TURN_SCALE = 11.5


def features(x: np.ndarray, turn_rate: np.ndarray, with_turn: bool) -> np.ndarray:
    """The frame features, and with ``with_turn`` the scaled |turn rate| on every pixel."""
    f = net.frame_features(x)
    if not with_turn:
        return f
    column = (np.abs(turn_rate) / TURN_SCALE).astype(np.float32)[:, None, None]
    return np.concatenate([f, np.broadcast_to(column, (*f.shape[:2], 1))], axis=2)


def fit(frames, with_turn: bool, epochs: int, seed: int = 0):
    """Minibatch Adam on the pixels' cross-entropy, mirrored frames, the shipped schedule."""
    channels, batch = int(SHIPPED_PARAMS["channels"]), int(SHIPPED_PARAMS["batch_size"])
    layers = net.layer_shapes(5, 3, SHIPPED_PARAMS["dilations"], channels)
    if with_turn:
        layers[0] = net.Layer(5, 1, net.N_FEATURES + 1, channels)
    rng = np.random.default_rng(seed)
    flat = np.zeros(net._n_parameters(layers), dtype=np.float32)
    for layer, (weights, _) in zip(layers, net._unpack(flat, layers), strict=True):
        weights[...] = rng.standard_normal(weights.shape) * np.sqrt(
            2.0 / (layer.width * layer.c_in)
        )
    x = (frames.scanlines / 255.0).astype(np.float32)
    y = frames.labels.astype(np.int8)
    rate = float(SHIPPED_PARAMS["learning_rate"])
    optimiser = Adam([flat], rate)
    n = x.shape[0]
    total = epochs * -(-n // batch)
    for _ in range(epochs):
        order = rng.permutation(n)
        for start in range(0, n, batch):
            rows = order[start : start + batch]
            flip = rng.random(rows.size) < 0.5
            xb = np.where(flip[:, None], x[rows][:, ::-1], x[rows])
            yb = np.where(flip[:, None], y[rows][:, ::-1], y[rows])
            f = features(np.ascontiguousarray(xb), frames.turn_rate[rows], with_turn)
            _, grad = net.network_gradients(f, yb, flat, layers, np.ones(net.N_CLASSES))
            done = optimiser.steps / total
            optimiser.step([grad], rate * (1.0 - (1.0 - net.FINAL_RATE_FRACTION) * done))
    return layers, flat


def score(layers, flat, frames, with_turn: bool) -> dict[str, float]:
    x = (frames.scanlines / 255.0).astype(np.float32)
    chunk = net.SCORE_CHUNK
    scores = np.concatenate(
        [
            net.network_forward(
                features(x[i : i + chunk], frames.turn_rate[i : i + chunk], with_turn), flat, layers
            )[0]
            for i in range(0, x.shape[0], chunk)
        ]
    )
    percept = Percept.from_labels(net.one_ball(scores))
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
    train = simulated_training_set(args.frames, seed=7, spec=TRAINING_SETS[args.training_set])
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
        layers, flat = fit(train, with_turn, args.epochs)
        name = "with the turn rate" if with_turn else "frame features alone"
        print(f"  {name} (fit {time.perf_counter() - start:.0f} s)")
        for test, frames in tests.items():
            figures = score(layers, flat, frames, with_turn)
            print(f"    {test:40s}" + "".join(f"  {k} {v:6.2f}" for k, v in figures.items()))


if __name__ == "__main__":
    main()
