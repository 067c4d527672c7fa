"""Time one 100,000-epoch fit of the paper's neural network, beside the alternatives.

Run: ``python benchmarks/neural_fit.py`` (about 30 s). Prints, for Table 1's network on the
``paper-train`` set (or a synthetic stand-in of the same make-up while the data module is not
there), the seconds one fit takes with

- ``fit``: full-batch numpy as shipped (preallocated buffers, SIMD logistic);
- ``fit_many``: ten seeds trained side by side in one run, total and per seed;
- naive full batch: the same update written plainly (temporaries, scipy's ``expit``);
- per-pattern numpy: classic online back-propagation, one update per frame, timed on a few
  epochs and extrapolated;
- per-pattern numba, if numba is installed.

``--quality`` also trains full batch (mean gradient, as shipped), full batch with the summed
gradient, and per-pattern updates, and prints each one's training error and presence / location
accuracy on the training set and on ten more draws of it (per pattern in numba when it is
installed, else in numpy: minutes per seed; ``--epochs`` shortens it).
"""

from __future__ import annotations

import argparse
import os
import time

import numpy as np
from scipy.special import expit

from linescan.perception.neural import (
    NeuralRecogniser,
    _with_bias,
    ball_targets,
    train_backprop,
)

N_EPOCHS = 100_000
TABLE_1 = NeuralRecogniser()


def synthetic_paper_train(seed: int = 0) -> tuple[np.ndarray, np.ndarray, str]:
    """110 frames of paper-train's make-up: 10 ball only, 10 goal only, 90 ball and goal."""
    rng = np.random.default_rng(seed)
    n_frames = 110
    pixel = np.arange(64)
    has_ball = np.r_[np.ones(10, bool), np.zeros(10, bool), np.ones(90, bool)]
    has_goal = np.r_[np.zeros(10, bool), np.ones(100, bool)]
    wall = rng.uniform(0.55, 0.8, (n_frames, 1)) + rng.uniform(-0.003, 0.003, (n_frames, 1)) * (
        pixel - 31.5
    )
    scan = np.broadcast_to(wall, (n_frames, 64)).copy()
    labels = np.zeros((n_frames, 64), np.int8)
    goal_first, goal_width = rng.integers(0, 48, n_frames), rng.integers(8, 40, n_frames)
    goal = has_goal[:, None] & (pixel >= goal_first[:, None])
    goal &= pixel < (goal_first + goal_width)[:, None]
    scan[goal], labels[goal] = 0.08, 2
    width = rng.integers(3, 16, n_frames)
    first = rng.integers(0, 64 - width + 1)
    ball = has_ball[:, None] & (pixel >= first[:, None]) & (pixel < (first + width)[:, None])
    ball_level = rng.uniform(0.45, 0.75, (n_frames, 1)) * (
        1 + 0.1 * rng.standard_normal((n_frames, 64))
    )
    scan = np.where(ball, ball_level, scan)
    labels[ball] = 1
    scan = np.clip(scan + rng.normal(0, 4 / 255, scan.shape), 0, 1)
    return np.rint(scan * 255).astype(np.uint8), labels, "synthetic stand-in for paper-train"


def training_data(seed: int = 0) -> tuple[np.ndarray, np.ndarray, str]:
    """``paper-train`` from :mod:`linescan.data.protocols` if it is there, else the stand-in."""
    try:
        from linescan.data.protocols import paper_train

        frames = paper_train(seed)
        return np.asarray(frames.scanlines), np.asarray(frames.labels), f"paper-train, seed {seed}"
    except (ImportError, AttributeError):
        return synthetic_paper_train(seed)


def naive_batch(inputs, targets, mask, w1, w2, lr, momentum, n_epochs):
    """Full batch written plainly: the reference the shipped loop is timed against."""
    v1, v2 = np.zeros_like(w1), np.zeros_like(w2)
    ones = np.ones((inputs.shape[0], 1))
    for _ in range(n_epochs):
        hidden = np.hstack([expit(inputs @ w1), ones])
        output = expit(hidden @ w2)
        delta_out = (output - targets) * mask * output * (1 - output) / inputs.shape[0]
        delta_hidden = (delta_out @ w2[:-1].T) * hidden[:, :-1] * (1 - hidden[:, :-1])
        v1 = momentum * v1 - lr * (inputs.T @ delta_hidden)
        v2 = momentum * v2 - lr * (hidden.T @ delta_out)
        w1, w2 = w1 + v1, w2 + v2
    return w1, w2


def per_pattern(inputs, targets, mask, w1, w2, lr, momentum, n_epochs):
    """Classic online back-propagation: one update per pattern, patterns in a fixed order."""
    w1, w2 = w1.copy(), w2.copy()
    v1, v2 = np.zeros_like(w1), np.zeros_like(w2)
    hidden_ext = np.ones(w2.shape[0])
    n_hidden = w1.shape[1]
    for _ in range(n_epochs):
        for x, t, m in zip(inputs, targets, mask, strict=True):
            hidden = 1.0 / (1.0 + np.exp(-(x @ w1)))
            hidden_ext[:n_hidden] = hidden
            output = 1.0 / (1.0 + np.exp(-(hidden_ext @ w2)))
            delta_out = (output - t) * m * output * (1.0 - output)
            delta_hidden = (w2[:n_hidden] @ delta_out) * hidden * (1.0 - hidden)
            v2 = momentum * v2 - lr * np.outer(hidden_ext, delta_out)
            v1 = momentum * v1 - lr * np.outer(x, delta_hidden)
            w2 += v2
            w1 += v1
    return w1, w2


def numba_per_pattern():
    """The per-pattern loop compiled with numba, or None when numba is not installed."""
    try:
        import numba
    except ImportError:
        return None

    @numba.njit(cache=False)
    def train(inputs, targets, mask, w1, w2, lr, momentum, n_epochs):  # pragma: no cover
        w1, w2 = w1.copy(), w2.copy()
        v1, v2 = np.zeros_like(w1), np.zeros_like(w2)
        n_in, n_hidden = w1.shape
        n_out = w2.shape[1]
        hidden = np.empty(n_hidden + 1)
        hidden[n_hidden] = 1.0
        output = np.empty(n_out)
        delta_out = np.empty(n_out)
        for _ in range(n_epochs):
            for p in range(inputs.shape[0]):
                for j in range(n_hidden):
                    s = 0.0
                    for i in range(n_in):
                        s += inputs[p, i] * w1[i, j]
                    hidden[j] = 1.0 / (1.0 + np.exp(-s))
                for o in range(n_out):
                    s = 0.0
                    for j in range(n_hidden + 1):
                        s += hidden[j] * w2[j, o]
                    output[o] = 1.0 / (1.0 + np.exp(-s))
                    delta_out[o] = (
                        (output[o] - targets[p, o]) * mask[p, o] * output[o] * (1 - output[o])
                    )
                for j in range(n_hidden):
                    back = 0.0
                    for o in range(n_out):
                        back += w2[j, o] * delta_out[o]
                    back *= hidden[j] * (1.0 - hidden[j])
                    for i in range(n_in):
                        v1[i, j] = momentum * v1[i, j] - lr * inputs[p, i] * back
                        w1[i, j] += v1[i, j]
                for j in range(n_hidden + 1):
                    for o in range(n_out):
                        v2[j, o] = momentum * v2[j, o] - lr * hidden[j] * delta_out[o]
                        w2[j, o] += v2[j, o]
        return w1, w2

    return train


def timed(func, *args) -> tuple[float, object]:
    start = time.perf_counter()
    result = func(*args)
    return time.perf_counter() - start, result


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quality", action="store_true", help="also compare training quality")
    parser.add_argument("--epochs", type=int, default=N_EPOCHS, help="epochs for --quality")
    args = parser.parse_args()

    scanlines, labels, source = training_data()
    model = NeuralRecogniser()
    x = scanlines.astype(float) / 255.0
    inputs = _with_bias(x)
    targets, mask = ball_targets(labels)
    w1, w2 = model._initial_weights(0)
    lr, momentum = TABLE_1.learning_rate, TABLE_1.momentum
    threads = os.environ.get("OPENBLAS_NUM_THREADS", "default")
    print(f"data: {source}, {len(scanlines)} frames; Table 1 network 65-4-2, lr {lr}, momentum")
    print(f"{momentum}, {N_EPOCHS:,} epochs; numpy {np.__version__}, BLAS threads {threads}")
    print()
    print(f"{'variant':<46} {'s / fit':>9}  note")

    seconds, _ = timed(model.fit, scanlines, labels)
    print(f"{'full batch, numpy, shipped (fit)':<46} {seconds:9.2f}  measured")
    seeds = list(range(10))
    seconds, _ = timed(model.fit_many, seeds, scanlines, labels)
    print(
        f"{'full batch, numpy, 10 seeds at once (fit_many)':<46} {seconds / 10:9.2f}  "
        f"measured, {seconds:.2f} s for all 10"
    )
    sample = 10_000
    seconds, _ = timed(naive_batch, inputs, targets, mask, w1, w2, lr, momentum, sample)
    print(
        f"{'full batch, numpy, naive (temporaries, expit)':<46} "
        f"{seconds * N_EPOCHS / sample:9.2f}  extrapolated from {sample:,} epochs"
    )
    sample = 100
    seconds, _ = timed(per_pattern, inputs, targets, mask, w1, w2, lr, momentum, sample)
    print(
        f"{'per pattern, numpy':<46} {seconds * N_EPOCHS / sample:9.2f}  "
        f"extrapolated from {sample} epochs"
    )
    compiled = numba_per_pattern()
    if compiled is None:
        print(f"{'per pattern, numba':<46} {'-':>9}  numba not installed")
    else:
        compiled(inputs, targets, mask, w1, w2, lr, momentum, 1)  # compile
        seconds, _ = timed(compiled, inputs, targets, mask, w1, w2, lr, momentum, N_EPOCHS)
        print(f"{'per pattern, numba':<46} {seconds:9.2f}  measured")

    if args.quality:
        print()
        print(f"quality after {args.epochs:,} epochs: training set, and 10 more draws of it")
        held_parts = [training_data(seed)[:2] for seed in range(100, 110)]
        held_x = _with_bias(np.concatenate([p[0] for p in held_parts]).astype(float) / 255.0)
        held_targets, held_mask = ball_targets(np.concatenate([p[1] for p in held_parts]))
        sets = ((inputs, targets, mask), (held_x, held_targets, held_mask))
        for seed in range(3):
            w1, w2 = model._initial_weights(seed)
            for name, lr_batch in (
                ("full batch, mean gradient", lr),
                ("full batch, summed", lr * len(x)),
            ):
                h, o = train_backprop(
                    inputs,
                    targets,
                    mask,
                    w1[None],
                    w2[None],
                    learning_rate=lr_batch,
                    momentum=momentum,
                    n_epochs=args.epochs,
                )
                report(name, seed, sets, h[0], o[0])
            online = per_pattern if compiled is None else compiled
            seconds, (h, o) = timed(
                online, inputs, targets, mask, w1, w2, lr, momentum, args.epochs
            )
            report(f"per pattern ({seconds:.0f} s)", seed, sets, h, o)


def report(name, seed, sets, w1, w2) -> None:
    """Print mse and presence / location accuracy (%) of one trained network on each set."""
    parts = []
    for inputs, targets, mask in sets:
        output = expit(_with_bias(expit(inputs @ w1)) @ w2)
        error = float((mask * (output - targets) ** 2).sum() / mask.sum())
        seen = targets[:, 0] == 1
        presence_ok = (output[:, 0] >= 0.5) == seen
        # centre within ±1 pixel, approximated on the normalised scale (the extent is not kept)
        near = np.abs(output[:, 1] - targets[:, 1]) * 63 <= 1.5
        location_ok = presence_ok & (~seen | near)
        parts.append(f"mse {error:.4f} pres {100 * presence_ok.mean():5.1f} loc")
        parts[-1] += f" {100 * location_ok.mean():5.1f}"
    print(f"  seed {seed}  {name:<26} train: {parts[0]} | held out: {parts[1]}")


if __name__ == "__main__":
    main()
