"""Vectorised numpy versions of the library's loop kernels, as independent test oracles.

The library computes edges, regions, the fuzzy rules and the neuro-fuzzy forward pass once each,
as loop kernels (compiled by numba where installed). The functions here compute the same things
another way, with whole-array numpy operations, so that a test can compare the two.
"""

from __future__ import annotations

import numpy as np

from linescan.perception.fuzzy import NO_RULE_LABEL, RULE_OUTPUTS
from linescan.perception.membership import fuzzy_and, fuzzy_not, fuzzy_or, small_medium_big


def rising_response(x: np.ndarray, half: int = 2) -> np.ndarray:
    """Rising-mask response, (N, P): ``half`` pixels a side, scaled by ``2 / half`` (the K213's
    ``[-1 -1 1 1]`` for 2); out-of-image pixels repeat the border pixel. The sums run in the
    kernel's order, so the two agree to the bit."""
    n = x.shape[1]
    padded = np.pad(x, ((0, 0), (half - 1, half)), mode="edge")  # [:, k] = x[:, k - half + 1]
    right = np.zeros_like(x)
    left = np.zeros_like(x)
    for j in range(half):
        right = right + padded[:, half + j : half + j + n]  # x[:, i + 1 + j]
        left = left + padded[:, half - 1 - j : half - 1 - j + n]  # x[:, i - j]
    return (right - left) * (2.0 / half)


def peaks(response: np.ndarray, threshold: float) -> np.ndarray:
    """Peaks of a response that reach ``threshold``: bool (N, P), never at the last pixel."""
    before = np.pad(response[:, :-1], ((0, 0), (1, 0)), constant_values=-np.inf)
    after = np.pad(response[:, 1:], ((0, 0), (0, 1)), constant_values=-np.inf)
    peak = (response >= threshold) & (response > 0.0) & (response > before) & (response >= after)
    peak[:, -1] = False
    return peak


def edges(
    x: np.ndarray, threshold: float, half: int = 2
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """(rising response, rising edges, falling edges), each (N, P)."""
    rising = rising_response(x, half)
    return rising, peaks(rising, threshold), peaks(-rising, threshold)


def regions(x: np.ndarray, threshold: float, half: int = 2) -> dict[str, np.ndarray]:
    """The fields of :class:`~linescan.perception.edges.Regions`, by name, and ``pixel_region``."""
    _, rising_edges, falling_edges = edges(x, threshold, half)
    boundary = rising_edges | falling_edges  # a region ends at pixel i
    n, width = x.shape
    local = np.zeros((n, width), dtype=np.int64)
    np.cumsum(boundary[:, :-1], axis=1, out=local[:, 1:])
    frame_start = np.zeros(n + 1, dtype=np.int64)
    np.cumsum(local[:, -1] + 1, out=frame_start[1:])
    pixel_region = local + frame_start[:-1, np.newaxis]
    starts = np.ones((n, width), dtype=bool)
    starts[:, 1:] = boundary[:, :-1]
    frame, first = np.nonzero(starts)
    ends = boundary.copy()
    ends[:, -1] = True
    _, last = np.nonzero(ends)
    n_regions = int(frame_start[-1])
    flat, values = pixel_region.ravel(), x.ravel()
    counts = np.bincount(flat, minlength=n_regions)
    mean = np.bincount(flat, weights=values, minlength=n_regions) / counts
    deviation = values - mean[flat]
    std = np.sqrt(np.bincount(flat, weights=deviation * deviation, minlength=n_regions) / counts)
    return {
        "frame_start": frame_start,
        "frame": frame,
        "first": first,
        "last": last,
        "mean": mean,
        "std": std,
        "n_rising": rising_edges.sum(axis=1),
        "n_falling": falling_edges.sum(axis=1),
        "pixel_region": pixel_region,
    }


def rule_strengths(
    mean: np.ndarray, std: np.ndarray, version: int, mean_max: float, std_max: float
) -> np.ndarray:
    """Figure 8's GOAL, WALL, BALL strengths, (R, 3), from the membership module's functions."""
    mean_small, mean_medium, mean_big = small_medium_big(mean, mean_max)
    std_small, std_medium, std_big = small_medium_big(std, std_max)
    if version == 1:
        mean_not_small = fuzzy_not(mean_small)
        goal = fuzzy_and(mean_small, std_small)
        wall = fuzzy_and(mean_not_small, std_small)
        ball = fuzzy_and(mean_not_small, fuzzy_not(std_small))
    else:
        goal = mean_small
        wall = fuzzy_and(mean_big, std_medium)
        ball_std = std_big if version == 2 else fuzzy_or(std_big, std_medium)
        ball = fuzzy_and(mean_medium, ball_std)
    return np.stack([goal, wall, ball], axis=-1)


def defuzzify(strengths: np.ndarray, method: str) -> np.ndarray:
    """Labels from strengths: the rounded weighted average, or the first strongest rule."""
    fired = strengths.sum(axis=-1) > 0.0
    with np.errstate(invalid="ignore", divide="ignore"):
        weighted = (strengths @ RULE_OUTPUTS) / strengths.sum(axis=-1)
    if method == "weighted":
        labels = np.floor(weighted + 0.5)
    else:
        labels = RULE_OUTPUTS[np.argmax(strengths, axis=-1)]
    return np.where(fired, labels, NO_RULE_LABEL).astype(np.int8)


def tsk_scores(
    x: np.ndarray, centre: np.ndarray, log_width: np.ndarray, consequent: np.ndarray
) -> np.ndarray:
    """Class scores of a Takagi-Sugeno system, (R, d) -> (R, C), layer by layer."""
    z = (x[:, np.newaxis, :] - centre) / np.exp(log_width)  # (R, K, d)
    log_firing = -0.5 * (z**2).sum(axis=2)
    firing = np.exp(log_firing - log_firing.max(axis=1, keepdims=True))
    return (firing / firing.sum(axis=1, keepdims=True)) @ consequent


def spec_wall_segments() -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The field's walls as segments from the spec's numbers: start (S, 2), end (S, 2), label."""
    hl, hw, cut, gw, gd = 0.525, 0.340, 0.050, 0.15, 0.07
    segs = []
    for sx in (1.0, -1.0):
        segs += [((sx * hl, -hw + cut), (sx * hl, -gw), 0), ((sx * hl, gw), (sx * hl, hw - cut), 0)]
        segs += [
            ((sx * hl, gw), (sx * (hl + gd), gw), 2),
            ((sx * hl, -gw), (sx * (hl + gd), -gw), 2),
        ]
        segs += [((sx * (hl + gd), -gw), (sx * (hl + gd), gw), 2)]
        for sy in (1.0, -1.0):
            segs += [((sx * (hl - cut), sy * hw), (sx * hl, sy * (hw - cut)), 0)]
    for sy in (1.0, -1.0):
        segs += [((-hl + cut, sy * hw), (hl - cut, sy * hw), 0)]
    start, end, label = zip(*segs, strict=True)
    return np.array(start), np.array(end), np.array(label)


def brute_force_walls(cam: np.ndarray, ray: np.ndarray) -> tuple[np.ndarray, ...]:
    """Nearest wall segment along each ray, trying all of them: distance, label, cos α."""
    start, end, label = spec_wall_segments()
    d = np.stack([np.cos(ray), np.sin(ray)], axis=-1)[:, :, np.newaxis, :]  # (N, P, 1, 2)
    e = (end - start)[np.newaxis, np.newaxis]  # (1, 1, S, 2)
    w = start[np.newaxis, np.newaxis] - cam[:, np.newaxis, np.newaxis, :]  # (N, 1, S, 2)

    def cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
        return a[..., 0] * b[..., 1] - a[..., 1] * b[..., 0]

    with np.errstate(divide="ignore", invalid="ignore"):
        denom = cross(d, e)
        t = cross(w, e) / denom
        s = cross(w, d) / denom
    t = np.where((t > 0) & (s >= 0) & (s <= 1), t, np.inf)
    best = np.argmin(t, axis=2)
    dist = np.take_along_axis(t, best[..., np.newaxis], axis=2)[..., 0]
    normal = np.stack([-e[..., 1], e[..., 0]], axis=-1)[0, 0]
    normal /= np.linalg.norm(normal, axis=1, keepdims=True)
    cos_inc = np.abs(np.einsum("npk,npk->np", d[:, :, 0, :], normal[best]))
    return dist, label[best], cos_inc
