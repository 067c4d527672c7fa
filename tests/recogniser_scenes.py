"""Hand-made scanlines whose answer is known, shared by the recogniser tests."""

from __future__ import annotations

import numpy as np

from linescan.labels import Label

WALL_GREY = 204  # 0.80: a near wall
GOAL_GREY = 20  # 0.08: the black goal box
BALL_GREY = 140  # 0.55: the ball, a little darker than the wall


def textured(grey: int, amplitude: int, n: int) -> np.ndarray:
    """``n`` pixels alternating ``grey ± amplitude``: std = amplitude, and no filter response."""
    return grey + amplitude * np.where(np.arange(n) % 2 == 0, 1, -1)


def scene(*pieces: tuple[int, int, int, Label]) -> tuple[np.ndarray, np.ndarray]:
    """A uint8 scanline and its labels from ``(grey, amplitude, width, label)`` pieces."""
    grey = np.concatenate([textured(g, a, n) for g, a, n, _ in pieces])
    labels = np.concatenate([np.full(n, lab) for _, _, n, lab in pieces])
    assert grey.shape == (64,)
    return grey.astype(np.uint8), labels.astype(np.int8)


W, B, G = Label.WALL, Label.BALL, Label.GOAL
FLAT_WALL = scene((WALL_GREY, 5, 64, W))
GOAL_BETWEEN_WALLS = scene((WALL_GREY, 5, 20, W), (GOAL_GREY, 2, 24, G), (WALL_GREY, 5, 20, W))
BALL_BEFORE_WALL = scene((WALL_GREY, 5, 24, W), (BALL_GREY, 15, 16, B), (WALL_GREY, 5, 24, W))
BALL_AT_BORDER = scene((BALL_GREY, 15, 12, B), (WALL_GREY, 5, 52, W))
# The ball's two halves differ by 40 grey levels (shading): a false edge in its middle.
SPLIT_BALL = scene((WALL_GREY, 5, 20, W), (150, 15, 12, B), (110, 15, 12, B), (WALL_GREY, 5, 20, W))
ALL_BLACK = (np.zeros(64, dtype=np.uint8), np.full(64, G, dtype=np.int8))
ALL_WHITE = (np.full(64, 255, dtype=np.uint8), np.full(64, W, dtype=np.int8))

#: Every hand-made scene by name, in one order.
SCENES = {
    "flat wall": FLAT_WALL,
    "goal between walls": GOAL_BETWEEN_WALLS,
    "ball before wall": BALL_BEFORE_WALL,
    "ball at border": BALL_AT_BORDER,
    "split ball": SPLIT_BALL,
    "all black": ALL_BLACK,
    "all white": ALL_WHITE,
}


def noisy_copies(n: int, seed: int = 0, noise: float = 3.0) -> tuple[np.ndarray, np.ndarray]:
    """``n`` copies of every scene in :data:`SCENES` (scene after scene) with Gaussian read
    noise of ``noise`` grey levels, as uint8 frames, and their labels."""
    rng = np.random.default_rng(seed)
    frames = np.stack([grey for grey, _ in SCENES.values()]).astype(float)
    labels = np.stack([lab for _, lab in SCENES.values()])
    noisy = np.repeat(frames, n, axis=0) + rng.normal(0, noise, size=(n * len(frames), 64))
    return np.clip(np.rint(noisy), 0, 255).astype(np.uint8), np.repeat(labels, n, axis=0)


#: The paper's region-labelling recognisers (CLI names).
REGION_METHODS = (
    "threshold",
    "threshold-std",
    "fuzzy-v1",
    "fuzzy-v2",
    "fuzzy-v3",
    "fuzzy-v1-argmax",
    "fuzzy-v2-argmax",
    "fuzzy-v3-argmax",
)


def random_frames(rng: np.random.Generator, n: int) -> np.ndarray:
    """Piecewise-flat noisy uint8 frames: a few regions of random grey and texture."""
    frames = np.empty((n, 64))
    for k in range(n):
        cuts = np.sort(rng.choice(np.arange(1, 64), size=rng.integers(0, 5), replace=False))
        levels = rng.uniform(0, 255, size=cuts.size + 1)
        frames[k] = np.repeat(levels, np.diff(np.r_[0, cuts, 64]))
    frames += rng.normal(0, rng.uniform(0, 20), size=(n, 64))
    return np.clip(np.rint(frames), 0, 255).astype(np.uint8)
