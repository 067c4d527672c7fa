"""Cut-and-paste augmentation: labels stay those of the pixels; the same seed, the same bytes."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from linescan.data import paper_train
from linescan.errors import InputError
from linescan.labels import Label
from linescan.perception.pixelnet import AUGMENT, augment
from linescan.perception.pixelnet.splice import (
    NO_SPLICE,
    SpliceSpec,
    ball_span,
    join_frames,
    longest_run,
    paste_balls,
    remove_balls,
    splice,
    wall_views,
)

W, B, G = Label.WALL, Label.BALL, Label.GOAL
TRAIN = paper_train(0)
X, Y = TRAIN.scanlines / 255.0, TRAIN.labels
ALL = np.ones(len(TRAIN), dtype=bool)


def ball_runs(labels: np.ndarray) -> np.ndarray:
    """Runs of BALL pixels in each frame."""
    ball = labels == B
    return ball[:, 0].astype(int) + (ball[:, 1:] & ~ball[:, :-1]).sum(axis=1)


def test_spans_and_runs_of_hand_made_frames() -> None:
    labels = np.array([[W, B, B, W, G], [W, W, W, W, W], [B, W, W, B, B]])
    first, last = ball_span(labels)
    assert first.tolist() == [1, -1, 0] and last.tolist() == [2, -1, 4]
    start, length = longest_run(labels == W)
    assert start.tolist() == [0, 0, 1] and length.tolist() == [1, 5, 2]
    assert longest_run(np.zeros((1, 4), dtype=bool))[1].tolist() == [0]


def test_the_default_spec_splices_nothing_and_draws_nothing() -> None:
    rng = np.random.default_rng(3)
    x, y = splice(X, Y, rng, NO_SPLICE)
    assert not NO_SPLICE.active
    np.testing.assert_array_equal(x, X.astype(np.float32))
    np.testing.assert_array_equal(y, Y)
    assert rng.random() == np.random.default_rng(3).random()


def test_a_painted_out_ball_takes_its_neighbours_surface_and_level() -> None:
    x = np.full((1, 20), 0.5, dtype=np.float32)
    x[0, :10] = 0.4
    x[0, 10:] = 0.6
    y = np.zeros((1, 20), dtype=np.int8)
    x[0, 8:13] = 0.9
    y[0, 8:13] = B
    out_x, out_y = remove_balls(x, y, np.array([True]), np.random.default_rng(0), context=4)
    assert (out_y == W).all()
    # flat neighbours have no spread: the fill is the line from 0.4 to 0.6 across the gap
    np.testing.assert_allclose(out_x[0, 8:13], 0.4 + 0.2 * np.arange(1, 6) / 6, atol=1e-6)
    np.testing.assert_array_equal(out_x[0, :8], x[0, :8])
    np.testing.assert_array_equal(out_x[0, 13:], x[0, 13:])


def test_a_ball_between_two_surfaces_is_split_between_them() -> None:
    y = np.array([[W] * 6 + [B] * 6 + [G] * 6], dtype=np.int8)
    x = np.where(y == W, 0.6, np.where(y == G, 0.05, 0.8)).astype(np.float32)
    out_x, out_y = remove_balls(x, y, np.array([True]), np.random.default_rng(1), context=3)
    codes = out_y[0, 6:12].tolist()
    assert B not in codes and codes == sorted(codes)  # walls first, then goal: one split point
    np.testing.assert_allclose(out_x[0, 6:12], np.where(out_y[0, 6:12] == W, 0.6, 0.05))


def test_a_ball_filling_the_view_and_unchosen_frames_are_left_alone() -> None:
    full = Y[(Y == B).all(axis=1)][:1]
    assert full.shape[0] == 1  # paper-train 0 has a near ball filling the view
    _, y = remove_balls(
        np.full(full.shape, 0.7), full, np.array([True]), np.random.default_rng(0), 4
    )
    np.testing.assert_array_equal(y, full)
    _, y = remove_balls(X, Y, ~ALL, np.random.default_rng(0), 4)
    np.testing.assert_array_equal(y, Y)


def test_removing_every_ball_leaves_no_ball_but_in_full_view_frames() -> None:
    x, y = remove_balls(X, Y, ALL, np.random.default_rng(2), 4)
    fills_view = (Y == B).all(axis=1)
    assert not (y[~fills_view] == B).any()
    # only ball pixels changed
    np.testing.assert_array_equal(x[Y != B], X[Y != B].astype(np.float32))
    assert int(fills_view.sum()) == 2


def test_pasted_balls_are_one_run_labelled_where_they_were_set() -> None:
    spec = SpliceSpec(paste=1.0)
    x, y = paste_balls(X, Y, ALL, np.random.default_rng(4), spec)
    fills_view = (Y == B).all(axis=1)
    assert (ball_runs(y[~fills_view]) == 1).all()
    first, last = ball_span(y)
    # wherever a frame kept its surfaces, they are its own pixels (those of its painted-out ball
    # excepted)
    kept = (y != B) & (Y != B)
    np.testing.assert_array_equal(x[kept], X[kept].astype(np.float32))
    cut = (first == 0) | (last == Y.shape[1] - 1)
    assert 10 <= int((cut & ~fills_view).sum()) <= 60  # some balls are cut by the border
    assert x.min() >= 0.0 and x.max() <= 1.0


def test_a_pasted_ball_follows_its_width_and_brightness() -> None:
    y = np.zeros((2, 64), dtype=np.int8)
    y[:, 20:30] = B
    x = np.full((2, 64), 0.3, dtype=np.float32)
    x[:, 20:30] = 0.5
    spec = SpliceSpec(width_factor=(2.0, 2.0), brightness=(1.0, 1.0), brightness_exponent=0.5)
    out_x, out_y = paste_balls(x, y, np.array([True, False]), np.random.default_rng(0), spec)
    width = int((out_y[0] == B).sum())
    assert width in (19, 20, 21) or out_y[0, 0] == B or out_y[0, -1] == B
    # a flat donor has no texture left but the floor; twice as wide is √2 as bright
    levels = out_x[0][out_y[0] == B]
    assert abs(float(np.median(levels)) - 0.5 * np.sqrt(2.0)) < 0.05
    np.testing.assert_array_equal(out_y[1], y[1])


def test_joined_frames_keep_one_ball_and_their_left_part() -> None:
    rng = np.random.default_rng(5)
    x, y = join_frames(X, Y, ALL, rng, 4)
    assert ball_runs(y).max() == 1
    same_left = (x == X.astype(np.float32)).all(axis=1)
    changed = ~same_left | (y != Y).any(axis=1)
    assert int(changed.sum()) >= 80


def test_wall_views_are_all_wall_at_the_level_of_their_run() -> None:
    rng = np.random.default_rng(6)
    x, y = wall_views(X, Y, ALL, rng, 8)
    _, length = longest_run(Y == W)
    viewed = length >= 8
    assert (y[viewed] == W).all() and int(viewed.sum()) == 76
    np.testing.assert_array_equal(y[~viewed], Y[~viewed])
    walls = np.where(Y == W, X, np.nan)
    assert np.all(np.abs(x[viewed].mean(axis=1) - np.nanmean(walls[viewed], axis=1)) < 0.15)


def _view_slopes(x: np.ndarray) -> np.ndarray:
    """Least-squares grey-level slope of each frame, per pixel."""
    return np.polyfit(np.arange(x.shape[1]), x.T, 1)[0]


def _wall_run_slopes() -> np.ndarray:
    """Slope per pixel of each paper-train frame's longest wall run (runs of >= 8 pixels)."""
    start, length = longest_run(Y == W)
    return np.array(
        [
            np.polyfit(np.arange(n), X[i, s : s + n], 1)[0]
            for i, (s, n) in enumerate(zip(start, length, strict=True))
            if n >= 8
        ]
    )


def test_kept_wall_slopes_are_as_steep_as_the_runs_and_stretched_ones_flatter() -> None:
    kept, _ = wall_views(X, Y, ALL, np.random.default_rng(6), 8, slope_kept=1.0)
    stretched, _ = wall_views(X, Y, ALL, np.random.default_rng(6), 8, slope_kept=0.0)
    viewed = longest_run(Y == W)[1] >= 8
    run = np.median(np.abs(_wall_run_slopes()))
    # a view's line is fitted to a random part of the run: as steep as the runs, in the median
    assert 0.5 * run < np.median(np.abs(_view_slopes(kept[viewed]))) < 2.0 * run
    assert np.median(np.abs(_view_slopes(stretched[viewed]))) < 0.5 * run
    # the same draws but the one share: the stretched views hold the same mean levels
    np.testing.assert_allclose(kept[viewed].mean(axis=1), stretched[viewed].mean(axis=1), atol=0.1)


@settings(max_examples=25, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), share=st.floats(0.0, 1.0))
def test_splicing_keeps_shapes_one_ball_and_labels_known(seed: int, share: float) -> None:
    spec = SpliceSpec(remove=share, paste=share, join=share, wall_view=share / 2)
    x, y = splice(X[:40], Y[:40], np.random.default_rng(seed), spec)
    assert x.shape == (40, 64) and x.dtype == np.float32 and y.dtype == np.int8
    assert ball_runs(y).max() <= 1
    assert set(np.unique(y)) <= {W, B, G}
    assert x.min() >= 0.0 and x.max() <= 1.0


def test_the_same_seed_gives_the_same_bytes() -> None:
    spec = replace(AUGMENT, splice=SpliceSpec(remove=0.4, paste=0.5, join=0.3, wall_view=0.2))
    a = augment(X, Y, np.random.default_rng(11), spec)
    b = augment(X, Y, np.random.default_rng(11), spec)
    c = augment(X, Y, np.random.default_rng(12), spec)
    assert a[0].tobytes() == b[0].tobytes() and a[1].tobytes() == b[1].tobytes()
    assert a[0].tobytes() != c[0].tobytes()


def test_spliced_batch_is_pinned() -> None:
    spec = SpliceSpec(remove=0.4, paste=0.5, join=0.3, wall_view=0.2)
    _, y = splice(X, Y, np.random.default_rng(0), spec)
    assert np.bincount(y.ravel(), minlength=3).tolist() == SPLICED_COUNTS
    assert int((y == B).any(axis=1).sum()) == SPLICED_BALL_FRAMES


SPLICED_COUNTS = [2619, 1380, 3041]
SPLICED_BALL_FRAMES = 67

BAD_SPECS = {
    "share above 1": ({"paste": 1.5}, "SpliceSpec.paste must be <= 1.0; got 1.5"),
    "NaN share": ({"remove": float("nan")}, "SpliceSpec.remove must be finite; got nan"),
    "negative join": ({"join": -0.1}, "SpliceSpec.join must be >= 0.0; got -0.1"),
    "reversed range": (
        {"width_factor": (2.0, 1.0)},
        "SpliceSpec.width_factor must be (low, high) with low <= high; got (2.0, 1.0)",
    ),
    "zero brightness": ({"brightness": (0.0, 1.0)}, "SpliceSpec.brightness must be > 0.0; got 0.0"),
    "infinite texture": (
        {"texture": (0.1, float("inf"))},
        "SpliceSpec.texture must be finite; got inf",
    ),
    "infinite exponent": (
        {"brightness_exponent": float("inf")},
        "SpliceSpec.brightness_exponent must be finite; got inf",
    ),
    "zero width": ({"min_width": 0.0}, "SpliceSpec.min_width must be > 0.0; got 0.0"),
    "float context": ({"context": 2.5}, "SpliceSpec.context must be an integer ≥ 1; got 2.5"),
    "bool visible": (
        {"min_visible": True},
        "SpliceSpec.min_visible must be an integer ≥ 1; got True",
    ),
    "short wall run": (
        {"min_wall_run": 2},
        "SpliceSpec.min_wall_run must be an integer ≥ 3; got 2",
    ),
    "slope share above 1": (
        {"wall_slope_kept": 1.01},
        "SpliceSpec.wall_slope_kept must be <= 1.0; got 1.01",
    ),
}


@pytest.mark.parametrize("case", list(BAD_SPECS))
def test_bad_specs_are_refused(case: str) -> None:
    fields, message = BAD_SPECS[case]
    with pytest.raises(InputError) as caught:
        SpliceSpec(**fields)
    assert str(caught.value) == message
