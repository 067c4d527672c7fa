"""The Percept of per-pixel labels: widest runs, spans, centres and thirds."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from linescan.jit import HAVE_NUMBA
from linescan.labels import Label, Third, _widest_run_numpy, label_runs_extent
from linescan.representations.percept import Percept


def _row(text: str) -> np.ndarray:
    codes = {"o": 0, "*": 1, "+": 2, "r": 3}
    return np.array([[codes[c] for c in text.ljust(64, "o")]], dtype=np.int8)


def test_widest_run_wins_and_ties_go_left() -> None:
    labels = np.vstack([_row("oo**ooo****oo"), _row("o**o**"), _row("o")])
    np.testing.assert_array_equal(
        label_runs_extent(labels, Label.BALL), [[7, 10], [1, 2], [-1, -1]]
    )
    np.testing.assert_array_equal(
        label_runs_extent(labels, Label.BALL, mode="span"), [[2, 10], [1, 5], [-1, -1]]
    )
    with pytest.raises(ValueError, match="mode"):
        label_runs_extent(labels, Label.BALL, mode="longest")


def test_percept_from_labels() -> None:
    labels = np.vstack([_row("ooo*****+++"), _row("o" * 60 + "****"), _row("++")])
    p = Percept.from_labels(labels)
    np.testing.assert_array_equal(p.ball_seen, [True, True, False])
    np.testing.assert_array_equal(p.ball_centre[:2], [5.0, 61.5])
    assert np.isnan(p.ball_centre[2])
    np.testing.assert_array_equal(p.ball_third, [Third.LEFT, Third.RIGHT, Third.NONE])
    np.testing.assert_array_equal(p.goal_extent, [[8, 10], [-1, -1], [0, 1]])
    assert len(p) == 3


@pytest.mark.skipif(not HAVE_NUMBA, reason="numba not installed")
@settings(max_examples=200, deadline=None)
@given(arrays(np.int8, st.tuples(st.integers(1, 6), st.just(64)), elements=st.integers(0, 3)))
def test_compiled_and_numpy_widest_runs_agree(labels: np.ndarray) -> None:
    for label in Label:
        np.testing.assert_array_equal(
            label_runs_extent(labels, label), _widest_run_numpy(labels == label)
        )
