"""The interval functions of :mod:`linescan.evaluation.stats`, pinned on small inputs.

Wilson intervals and mean ± sd are checked in tests/test_metrics.py, against Newcombe's table.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from linescan.errors import InputError
from linescan.evaluation.stats import (
    BOOTSTRAP_RESAMPLES,
    BOOTSTRAP_SEED,
    bootstrap_mean_interval,
    median_interval_normal,
    median_with_exact_interval,
    paired_change_bootstrap,
    paired_change_normal,
    paired_loss,
)

#: Two arms of five paired trials: mean 2.8 against 2.0, median 3 against 2.
AFTER = np.array([3.0, 1.0, 4.0, 1.0, 5.0])
BEFORE = np.array([2.0, 2.0, 2.0, 2.0, 2.0])


def test_bootstrap_is_fixed() -> None:
    assert (BOOTSTRAP_RESAMPLES, BOOTSTRAP_SEED) == (2000, 0)


def test_median_interval_normal_order_statistics() -> None:
    # n = 100: the 40th and 61st values (Conover's table for 95 %); n = 10: the extremes
    assert median_interval_normal(np.arange(1.0, 101.0)) == (40.0, 61.0)
    assert median_interval_normal(np.arange(10.0, 0.0, -1.0)) == (1.0, 10.0)
    assert median_interval_normal([3.0]) == (3.0, 3.0)
    with pytest.raises(InputError):
        median_interval_normal([])
    with pytest.raises(InputError):
        median_interval_normal([1.0, np.nan])


def test_median_with_exact_interval_counts_missing_events_as_late() -> None:
    median, low, high = median_with_exact_interval(np.arange(1.0, 10.0))
    assert median == 5.0 and low == 2.0 and high == 8.0
    assert median_with_exact_interval(np.array([5.0, 1.0, 3.0, 2.0, 4.0])) == (3.0, 1.0, 5.0)
    median, low, high = median_with_exact_interval(np.array([1.0, np.nan, np.nan]))
    assert math.isinf(median) and low == 1.0 and math.isinf(high)
    assert all(math.isnan(v) for v in median_with_exact_interval(np.array([])))


def test_median_exact_ranks_are_the_binomial_quantiles() -> None:
    # The ranks of the 95 % interval (binomial quantiles of n, 1/2), as literals...
    assert median_with_exact_interval(np.arange(1.0, 51.0)) == (25.5, 18.0, 33.0)
    assert median_with_exact_interval(np.arange(1.0, 101.0)) == (50.5, 40.0, 61.0)
    assert median_with_exact_interval(np.arange(1.0, 10001.0)) == (5000.5, 4902.0, 5099.0)
    # ... and against scipy.stats as an independent oracle, over sizes and levels.
    from scipy.stats import binom

    for n in (1, 2, 3, 7, 20, 49, 120, 333):
        x = np.arange(1.0, n + 1.0)
        for confidence in (0.5, 0.9, 0.95, 0.99):
            alpha = 1.0 - confidence
            low = x[max(int(binom.ppf(alpha / 2.0, n, 0.5)) - 1, 0)]
            high = x[min(int(binom.ppf(1.0 - alpha / 2.0, n, 0.5)), n - 1)]
            assert median_with_exact_interval(x, confidence)[1:] == (low, high), (n, confidence)


def test_bootstrap_mean_interval() -> None:
    assert bootstrap_mean_interval(np.array([1.0, 2.0, 4.0, 8.0])) == (1.5, 6.5)
    # only the finite values are resampled
    assert bootstrap_mean_interval([np.nan, 5.0, np.inf]) == (5.0, 5.0)
    assert all(math.isnan(v) for v in bootstrap_mean_interval([np.nan]))


def test_paired_loss() -> None:
    loss, low, high = paired_loss([1, 1, 0, 1], [0, 1, 0, 0])
    assert loss == pytest.approx(50.0)
    half = 1.959963984540054 * np.std([100, 0, 0, 100], ddof=1) / 2.0
    assert (low, high) == pytest.approx((50.0 - half, 50.0 + half))
    assert paired_loss([1.0], [0.0]) == (100.0, 100.0, 100.0)
    with pytest.raises(InputError, match="paired"):
        paired_loss([1, 0], [1])


def test_paired_change_normal() -> None:
    change, low, high, n = paired_change_normal(AFTER, BEFORE)
    assert (change, low, high) == pytest.approx((40.0, -38.398559381602155, 118.39855938160215))
    assert n == 5
    # no finite pair, or a zero mean before: no figure
    none = paired_change_normal(np.array([1.0, np.nan]), np.array([0.0, 1.0]))
    assert all(math.isnan(v) for v in none[:3]) and none[3] == 0


def test_paired_change_bootstrap() -> None:
    by_mean = paired_change_bootstrap(AFTER, BEFORE, np.mean)
    assert by_mean == pytest.approx((40.0, -30.0, 110.0))
    assert paired_change_bootstrap(AFTER, BEFORE, np.median) == (50.0, -50.0, 150.0)
