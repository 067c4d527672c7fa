"""Uncertainty of every figure linescan reports: one interval function of each kind.

- :func:`wilson_interval`: a binomial proportion (Wilson score interval);
- :func:`median_interval_normal`: a median, order statistics at normal-approximation ranks;
- :func:`median_with_exact_interval`: a median of times to an event (a missing event counts as
  late), order statistics at exact binomial ranks;
- :func:`bootstrap_mean_interval`: a mean, percentile bootstrap;
- :func:`paired_loss`: a mean paired difference in points, normal interval;
- :func:`paired_change_normal`: a paired relative change of means, normal interval;
- :func:`paired_change_bootstrap`: a paired relative change of any statistic, paired bootstrap;
- :func:`mean_sd`: mean ± sample sd over seeds.

Every interval is two-sided at :data:`CONFIDENCE` unless told otherwise; the bootstrap ones draw
:data:`BOOTSTRAP_RESAMPLES` resamples from the fixed seed :data:`BOOTSTRAP_SEED`, so a figure is
the same on every run.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from fractions import Fraction
from typing import NamedTuple

import numpy as np
from scipy.special import ndtri

from linescan.errors import InputError

__all__ = [
    "BOOTSTRAP_RESAMPLES",
    "BOOTSTRAP_SEED",
    "CONFIDENCE",
    "MeanSd",
    "bootstrap_mean_interval",
    "mean_sd",
    "median_interval_normal",
    "median_with_exact_interval",
    "paired_change_bootstrap",
    "paired_change_normal",
    "paired_loss",
    "wilson_interval",
]

#: Confidence level of every interval the benchmark reports.
CONFIDENCE = 0.95

#: Bootstrap resamples for the interval of a mean or a paired change, and their seed (a fixed
#: figure).
BOOTSTRAP_RESAMPLES = 2000
BOOTSTRAP_SEED = 0


def _normal_quantile(confidence: float) -> float:
    """The two-sided normal quantile ``z`` of ``confidence`` (1.96 for 0.95)."""
    # scipy.special's inverse of the normal distribution (scipy.stats.norm.ppf calls it too;
    # scipy.stats itself takes a second or more to import).
    return float(ndtri(0.5 + confidence / 2.0))


def _binomial_quantile(q: float, n: int) -> int:
    """The smallest ``k`` with P(X ≤ k) ≥ ``q`` for X ~ Binomial(``n``, 1/2), in exact integers.

    What ``scipy.stats.binom.ppf(q, n, 0.5)`` gives (short of its rounding at exact ties), without
    importing scipy.stats, which takes a second or more.
    """
    target = Fraction(q) * 2**n  # P(X ≤ k) ≥ q  ⇔  Σ_{i ≤ k} C(n, i) ≥ q · 2ⁿ
    num, den = target.numerator, target.denominator
    total, term = 0, 1  # term: C(n, k)
    for k in range(n + 1):
        total += term
        if total * den >= num:
            return k
        term = term * (n - k) // (k + 1)
    return n


def wilson_interval(
    k: np.ndarray | int, n: np.ndarray | int, confidence: float = CONFIDENCE
) -> tuple[np.ndarray, np.ndarray]:
    """Wilson score interval of a binomial proportion ``k / n``.

    With ``p = k / n`` and ``z`` the two-sided normal quantile of ``confidence``, the interval is
    ``(p + z²/2n ± z √(p(1 − p)/n + z²/4n²)) / (1 + z²/n)`` (Wilson 1927; Newcombe 1998,
    method 3). It stays inside [0, 1] and is exactly 0 below at ``k = 0`` and 1 above at
    ``k = n``.

    Parameters
    ----------
    k : array_like of int, any shape
        Successes, ``0 <= k <= n``.
    n : array_like of int, broadcastable with ``k``
        Trials, ``n >= 0``.
    confidence : float
        Two-sided confidence level on (0, 1).

    Returns
    -------
    low, high : numpy.ndarray of float64, the broadcast shape
        Interval bounds as fractions on [0, 1]; NaN where ``n == 0``.

    Raises
    ------
    InputError
        On negative ``n``, ``k`` outside ``0..n``, or ``confidence`` outside (0, 1).
    """
    if not (0.0 < confidence < 1.0):
        raise InputError(f"confidence must lie in (0, 1); got {confidence!r}")
    k_arr, n_arr = np.broadcast_arrays(np.asarray(k, dtype=float), np.asarray(n, dtype=float))
    if np.any(n_arr < 0) or np.any(k_arr < 0) or np.any(k_arr > n_arr):
        raise InputError("wilson_interval needs 0 <= k <= n")
    z = _normal_quantile(confidence)
    with np.errstate(divide="ignore", invalid="ignore"):
        p = k_arr / n_arr
        z2n = z * z / n_arr
        denominator = 1.0 + z2n
        centre = (p + z2n / 2.0) / denominator
        half = z * np.sqrt(p * (1.0 - p) / n_arr + z2n / (4.0 * n_arr)) / denominator
    low = np.where(k_arr == 0, 0.0, np.clip(centre - half, 0.0, 1.0))
    high = np.where(k_arr == n_arr, 1.0, np.clip(centre + half, 0.0, 1.0))
    empty = n_arr == 0
    return np.where(empty, np.nan, low), np.where(empty, np.nan, high)


class MeanSd(NamedTuple):
    """A figure over several seeds.

    Attributes
    ----------
    mean : float
        Mean of the values used; NaN when there are none.
    sd : float
        Sample standard deviation (``ddof=1``); NaN with fewer than two values.
    n : int
        How many values were used (NaN values are left out).
    """

    mean: float
    sd: float
    n: int


def median_interval_normal(values: object, confidence: float = CONFIDENCE) -> tuple[float, float]:
    """Distribution-free confidence interval of the median of a sample (order statistics).

    The number of values below the median is binomial(n, 1/2); the interval runs from the
    ``j``-th to the ``k``-th smallest value, ``j = ⌊n/2 − z√n/2⌋`` and ``k = ⌈1 + n/2 + z√n/2⌉``
    (the normal approximation of that binomial), clipped to ``1..n``.

    Parameters
    ----------
    values : array_like of float, shape (n,)
        Finite values, n ≥ 1.
    confidence : float
        Two-sided confidence level on (0, 1).

    Returns
    -------
    low, high : float

    Raises
    ------
    InputError
        On no values, or values that are not finite.
    """
    x = np.sort(np.asarray(values, dtype=float).ravel())
    if x.size == 0 or not np.all(np.isfinite(x)):
        raise InputError("median_interval_normal needs at least one value, all finite")
    z = _normal_quantile(confidence)
    half = z * np.sqrt(x.size) / 2.0
    low_rank = int(np.clip(np.floor(x.size / 2.0 - half), 1, x.size))
    high_rank = int(np.clip(np.ceil(1.0 + x.size / 2.0 + half), 1, x.size))
    return float(x[low_rank - 1]), float(x[high_rank - 1])


def median_with_exact_interval(
    values: object, confidence: float = CONFIDENCE
) -> tuple[float, float, float]:
    """Median of times to an event with a distribution-free (order-statistic) interval.

    The interval is ``(x_(j), x_(k))`` with ``j, k`` the binomial(n, ½) quantiles that cover at
    least ``confidence`` (exact ranks, not the normal approximation of
    :func:`median_interval_normal`). A value NaN (an episode without the event: censored at its
    end) sorts last as +inf, so a median or bound beyond every observed time is infinite.

    Parameters
    ----------
    values : array_like of float, shape (n,)
        Times, NaN where the event never happened; n = 0 gives NaN for all three.
    confidence : float
        Two-sided confidence level on (0, 1).

    Returns
    -------
    median, low, high : float
        ``inf`` where more than half (for ``median``) or too many (for ``high``) are missing.
    """
    x = np.sort(np.where(np.isnan(values), np.inf, np.asarray(values, dtype=float)))
    n = x.size
    if n == 0:
        return math.nan, math.nan, math.nan
    median = float(np.median(x)) if np.isfinite(np.median(x)) else math.inf
    alpha = 1.0 - confidence
    low_rank = _binomial_quantile(alpha / 2.0, n)
    high_rank = _binomial_quantile(1.0 - alpha / 2.0, n)
    low = float(x[max(low_rank - 1, 0)])
    high = float(x[min(high_rank, n - 1)])
    return median, low, high


def _resample_index(n: int) -> np.ndarray:
    """Indices of :data:`BOOTSTRAP_RESAMPLES` resamples of ``n`` items, shape (resamples, n)."""
    rng = np.random.default_rng(BOOTSTRAP_SEED)
    return rng.integers(0, n, size=(BOOTSTRAP_RESAMPLES, n))


def _tails(confidence: float) -> list[float]:
    """The two percentiles that bound a two-sided ``confidence`` interval."""
    tail = 100.0 * (1.0 - confidence) / 2.0
    return [tail, 100.0 - tail]


def bootstrap_mean_interval(values: object, confidence: float = CONFIDENCE) -> tuple[float, float]:
    """Percentile bootstrap interval of the mean of the finite values.

    Parameters
    ----------
    values : array_like of float, shape (n,)
        The sample; NaN and infinite values are left out.
    confidence : float
        Two-sided confidence level on (0, 1).

    Returns
    -------
    low, high : float
        The ``(1 − confidence)/2`` and ``(1 + confidence)/2`` percentiles of the means of
        :data:`BOOTSTRAP_RESAMPLES` resamples (seed :data:`BOOTSTRAP_SEED`); NaN without a finite
        value.
    """
    x = np.asarray(values, dtype=float)
    x = x[np.isfinite(x)]
    if x.size == 0:
        return math.nan, math.nan
    means = x[_resample_index(x.size)].mean(axis=1)
    low, high = np.percentile(means, _tails(confidence))
    return float(low), float(high)


def paired_loss(
    standard: np.ndarray, changed: np.ndarray, confidence: float = CONFIDENCE
) -> tuple[float, float, float]:
    """Mean loss ``standard − changed`` over paired frames, with its normal interval.

    Parameters
    ----------
    standard, changed : array_like of float, shape (N,)
        Per-frame scores (1 right, 0 wrong, or a share) of the same N scenes.
    confidence : float
        Two-sided level of the interval.

    Returns
    -------
    loss, low, high : float
        In percentage points; the interval is ``mean ± z·sd/√N`` of the paired differences
        (equal to the loss when N = 1).

    Raises
    ------
    InputError
        On arrays of different shapes, or none.
    """
    a, b = np.asarray(standard, dtype=float), np.asarray(changed, dtype=float)
    if a.shape != b.shape or a.ndim != 1 or a.size == 0:
        raise InputError(f"paired scores must be two equal (N,) arrays; got {a.shape}, {b.shape}")
    diff = 100.0 * (a - b)
    mean = float(diff.mean())
    if diff.size == 1:
        return mean, mean, mean
    half = _normal_quantile(confidence) * float(diff.std(ddof=1)) / np.sqrt(diff.size)
    return mean, mean - half, mean + half


def paired_change_normal(
    after: np.ndarray, before: np.ndarray, confidence: float = CONFIDENCE
) -> tuple[float, float, float, int]:
    """Relative paired change of means, ``100 · mean(after − before) / mean(before)``.

    Over the pairs where both are finite; the interval is :func:`paired_loss`'s normal interval
    of the paired differences, on the same scale (divided by ``mean(before)``).

    Parameters
    ----------
    after, before : numpy.ndarray of float, shape (N,)
        The same N episodes or trials in two arms; NaN or infinite where a figure is missing.
    confidence : float
        Two-sided level of the interval.

    Returns
    -------
    change, low, high : float
        Percent of ``mean(before)``; NaN when no pair is finite or ``mean(before)`` is 0.
    n : int
        The pairs used (0 with NaN figures).
    """
    both = np.isfinite(after) & np.isfinite(before)
    if not both.any() or before[both].mean() == 0:
        return float("nan"), float("nan"), float("nan"), 0
    # paired_loss gives 100 · mean(after − before) and its interval: as a share of before.
    loss = paired_loss(after[both], before[both], confidence)
    change, low, high = (v / before[both].mean() for v in loss)
    return change, low, high, int(both.sum())


def paired_change_bootstrap(
    after: np.ndarray,
    before: np.ndarray,
    statistic: Callable[..., np.ndarray],
    confidence: float = CONFIDENCE,
) -> tuple[float, float, float]:
    """Relative paired change of a statistic, ``100 · (s(after) − s(before)) / s(before)``.

    With its paired percentile bootstrap interval: each of :data:`BOOTSTRAP_RESAMPLES` resamples
    (seed :data:`BOOTSTRAP_SEED`) draws the same trials for both arms, so the pairing survives
    the resampling; resamples where the change is undefined (``s(before) = 0``) are left out.

    Parameters
    ----------
    after, before : numpy.ndarray of float, shape (N,)
        The same N trials in two arms.
    statistic : callable
        ``statistic(x, axis=-1)`` reduces the last axis (``numpy.mean``, ``numpy.median``).
    confidence : float
        Two-sided level of the interval.

    Returns
    -------
    change, low, high : float
        Percent of ``s(before)``.
    """

    def change(a: np.ndarray, b: np.ndarray) -> np.ndarray:
        base = statistic(b, axis=-1)
        with np.errstate(divide="ignore", invalid="ignore"):
            return 100.0 * (statistic(a, axis=-1) - base) / base

    index = _resample_index(after.size)
    resampled = change(after[index], before[index])
    low, high = np.nanpercentile(resampled, _tails(confidence))
    return float(change(after, before)), float(low), float(high)


def mean_sd(values: object) -> MeanSd:
    """Mean ± sample standard deviation of one figure over seeds.

    Parameters
    ----------
    values : array_like of float, shape (n_seeds,)
        The figure for each seed; NaN entries (a seed where the figure is undefined, e.g. a rate
        over zero frames) are left out and not counted.

    Returns
    -------
    MeanSd
        ``(mean, sd, n)`` with ``sd`` the sample standard deviation (``ddof=1``).
    """
    arr = np.asarray(values, dtype=float).ravel()
    arr = arr[~np.isnan(arr)]
    mean = float(arr.mean()) if arr.size else float("nan")
    sd = float(arr.std(ddof=1)) if arr.size >= 2 else float("nan")
    return MeanSd(mean=mean, sd=sd, n=int(arr.size))
