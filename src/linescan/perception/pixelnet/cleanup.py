"""From class scores to labels: the arg-max and the one-ball clean-up.

Each pixel takes its most likely class; of a frame's runs of BALL pixels only the one with the
largest summed ball probability is kept, and every other BALL pixel takes its next most likely
class (there is one ball on the field). :func:`one_ball_kernel` does it frame by frame in one
loop, compiled by numba where it is installed (:mod:`linescan.jit`), and is what prediction
runs; :func:`one_ball` is the same rule in whole-array numpy, its oracle in the tests.
"""

from __future__ import annotations

import numpy as np

from linescan.jit import jit
from linescan.labels import Label

__all__ = ["one_ball", "one_ball_kernel"]


def one_ball(scores: np.ndarray) -> np.ndarray:
    """Labels from class scores, with at most one run of BALL pixels a frame.

    The run kept is the one whose ball probabilities sum highest; every other BALL pixel takes
    its next most likely class.

    Parameters
    ----------
    scores : numpy.ndarray of float, shape (N, P, 4)
        Class scores (log-probabilities up to a constant per pixel).

    Returns
    -------
    numpy.ndarray of int8, shape (N, P)
    """
    n, p, _ = scores.shape
    labels = scores.argmax(axis=2).astype(np.int8)
    ball = labels == Label.BALL
    # A run starts where a BALL pixel follows a non-BALL one or opens a frame.
    starts = ball.copy()
    starts[:, 1:] &= ~ball[:, :-1]
    if starts.sum(axis=1).max(initial=0) <= 1:
        return labels  # no frame has two runs: nothing to choose (the common case)
    shifted = scores - scores.max(axis=2, keepdims=True)
    prob = np.exp(shifted)
    ball_prob = prob[:, :, Label.BALL] / prob.sum(axis=2)
    run_id = np.cumsum(starts.reshape(-1)).reshape(n, p) - 1
    flat_ids = run_id[ball]
    mass = np.bincount(flat_ids, weights=ball_prob[ball])
    run_frame = np.nonzero(starts)[0]
    # The best run of each frame: sort runs by (frame, mass) and take each frame's last.
    order = np.lexsort((mass, run_frame))
    last_of_frame = np.r_[run_frame[order][1:] != run_frame[order][:-1], True]
    keep = np.zeros(mass.shape[0], dtype=bool)
    keep[order[last_of_frame]] = True
    drop = ball.copy()
    drop[ball] = ~keep[flat_ids]
    if drop.any():
        runner_up = scores.copy()
        runner_up[:, :, Label.BALL] = -np.inf
        labels[drop] = runner_up.argmax(axis=2).astype(np.int8)[drop]
    return labels


@jit
def one_ball_kernel(scores: np.ndarray, labels: np.ndarray) -> None:  # pragma: no cover - compiled
    """:func:`one_ball` frame by frame: arg-max labels, one run of BALL pixels kept.

    Run it through :func:`linescan.jit.kernel` with a recogniser's ``backend``.

    Parameters
    ----------
    scores : numpy.ndarray of float, shape (N, P, 4)
        Class scores (log-probabilities up to a constant per pixel).
    labels : numpy.ndarray of int8, shape (N, P)
        Written in place: the labels :func:`one_ball` returns.
    """
    n, p, n_classes = scores.shape
    ball = 1  # Label.BALL
    for frame in range(n):
        best_mass, best_start, best_end = -1.0, -1, -1
        start, mass = -1, 0.0
        for q in range(p + 1):
            top = 0
            if q < p:
                for c in range(1, n_classes):
                    if scores[frame, q, c] > scores[frame, q, top]:
                        top = c
                labels[frame, q] = top
            if q < p and top == ball:
                if start < 0:
                    start, mass = q, 0.0
                total = 0.0
                for c in range(n_classes):
                    total += np.exp(scores[frame, q, c] - scores[frame, q, ball])
                mass += 1.0 / total
            elif start >= 0:
                # Ties go to the later run, as in the numpy version's stable sort.
                if mass >= best_mass:
                    best_mass, best_start, best_end = mass, start, q
                start = -1
        for q in range(p):
            if labels[frame, q] == ball and not best_start <= q < best_end:
                top = -1
                for c in range(n_classes):
                    if c != ball and (top < 0 or scores[frame, q, c] > scores[frame, q, top]):
                        top = c
                labels[frame, q] = top
