"""Cut-and-paste between labelled frames: balls painted out, moved, resized and cut by the border.

A few labelled still frames (the paper's 110) show a ball in nearly every frame, never one cut by
the image border and few far or near ones. These functions make the missing scenes out of the
frames themselves, with no scene rendered anew:

- :func:`remove_balls` paints a frame's ball out with the surfaces on either side of it: their
  level (interpolated across the gap when both sides are the same surface) and their own
  pixel-to-pixel noise. A frame with a ball becomes one without.
- :func:`paste_balls` cuts the ball out of one frame, resamples it to another width (another
  distance), scales its brightness and sets it into another frame at any place, the image border
  and a goal mouth included; the frame's own ball is painted out first, so that each frame keeps
  at most one ball and its labels stay those of the pixels.

:func:`splice` draws which frames get which, from a :class:`SpliceSpec`. Every function works on a
batch of frames at once and takes every draw from the one :class:`numpy.random.Generator`.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from linescan.labels import Label, label_runs_extent
from linescan.validation import POSITIVE, Count, Interval, Number, check_fields, checked

__all__ = [
    "NO_SPLICE",
    "SpliceSpec",
    "ball_span",
    "join_frames",
    "longest_run",
    "paste_balls",
    "remove_balls",
    "splice",
    "wall_views",
]


#: A share of the frames, in [0, 1].
SHARE = Number(0.0, 1.0)
#: A range of factors ``0 < low <= high``.
RANGE = Interval(0.0, above=True)


@dataclass(frozen=True)
class SpliceSpec:
    """Which share of a batch is spliced, and how.

    Attributes
    ----------
    remove : float
        Share of the frames with a ball whose ball is painted out (they become no-ball frames).
    paste : float
        Share of all frames that get a ball cut from another frame of the batch (their own ball,
        if any, is painted out first).
    width_factor : tuple of float
        ``(low, high)``, ``0 < low ≤ high``: the pasted ball's width over its donor's, drawn
        log-uniformly (a narrower ball is a farther one).
    brightness : tuple of float
        ``(low, high)``, ``0 < low ≤ high``: factor on the pasted ball's grey levels, uniform,
        beside the one its new width asks for (``brightness_exponent``).
    brightness_exponent : float
        A ball's level grows as its width to this power (a nearer ball is wider and better lit):
        a pasted ball ``f`` times as wide as its donor is ``f ** brightness_exponent`` times as
        bright.
    context : int
        Pixels on each side of a ball whose level and noise fill it when it is painted out (≥ 1).
    min_width : float
        Narrowest pasted ball, in pixels (> 0).
    min_visible : int
        Pixels of a pasted ball at least left inside the image when it is set near the border
        (≥ 1).
    texture : tuple of float
        ``(low, high)``: bounds on the relative texture (spread of a ball pixel about the ball's
        smooth profile) measured on the donor and given to the pasted ball afresh.
    join : float
        Share of frames whose right part, from a random pixel on, is taken from another frame
        of the batch (new neighbours: a wall beside a goal of another frame, corners, a ball
        before another background).
    wall_view : float
        Share of frames replaced by a view of walls alone, made from their longest wall run.
    min_wall_run : int
        Shortest wall run a wall view is made from (≥ 3: a line and a spread are fitted to it).
    wall_slope_kept : float
        Share of the wall views that keep their run's gradient per pixel, the line extended
        over the whole width; the others stretch the run, and its gradient with it, to the
        width. A wall seen at a slant falls off by up to about one grey level a pixel, as steep
        as paper-train's own wall runs; a stretched 8–30-pixel run is 2–8 times flatter.
    """

    remove: float = checked(0.5, SHARE)
    paste: float = checked(0.5, SHARE)
    width_factor: tuple[float, float] = checked((0.4, 2.5), RANGE)
    brightness: tuple[float, float] = checked((0.9, 1.1), RANGE)
    brightness_exponent: float = checked(0.3, Number())
    context: int = checked(4, Count(1))
    min_width: float = checked(2.0, POSITIVE)
    min_visible: int = checked(2, Count(1))
    texture: tuple[float, float] = checked((0.02, 0.3), RANGE)
    join: float = checked(0.0, SHARE)
    wall_view: float = checked(0.15, SHARE)
    min_wall_run: int = checked(8, Count(3))
    wall_slope_kept: float = checked(0.5, SHARE)

    def __post_init__(self) -> None:
        check_fields(self)

    @property
    def active(self) -> bool:
        """Whether any frame is spliced (a spec that splices nothing draws nothing)."""
        shares = (self.remove, self.paste, self.join, self.wall_view)
        return any(share > 0.0 for share in shares)


#: Splicing off.
NO_SPLICE = SpliceSpec(remove=0.0, paste=0.0, join=0.0, wall_view=0.0, wall_slope_kept=0.0)


def ball_span(labels: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """First and last BALL pixel of every frame.

    Parameters
    ----------
    labels : numpy.ndarray of int, shape (N, P)

    Returns
    -------
    first, last : numpy.ndarray of intp, shape (N,)
        −1 and −1 in frames without a ball pixel. Several runs of BALL make one span.
    """
    extent = label_runs_extent(labels, Label.BALL, mode="span")
    return extent[:, 0], extent[:, 1]


def _side_statistics(
    x: np.ndarray, y: np.ndarray, edge: np.ndarray, step: int, context: int
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """The surface next to a span: its class, mean level, squared deviations and pixel count.

    ``edge`` is the pixel just outside the span (−1 or P when the span touches the border);
    ``step`` is −1 for the left side, +1 for the right. Only the ``context`` pixels of the same
    class as ``edge``, walking away from the span, count.
    """
    m, p = x.shape
    rows = np.arange(m)[:, None]
    taps = edge[:, None] + step * np.arange(context)[None, :]
    inside = (taps >= 0) & (taps < p)
    taps = np.clip(taps, 0, p - 1)
    surface = y[rows[:, 0], np.clip(edge, 0, p - 1)]
    same = inside & (y[rows, taps] == surface[:, None])
    # A run of the surface stops at the first pixel of another class.
    same = np.cumprod(same, axis=1).astype(bool)
    count = same.sum(axis=1)
    levels = x[rows, taps]
    mean = (levels * same).sum(axis=1) / np.maximum(count, 1)
    squares = (((levels - mean[:, None]) * same) ** 2).sum(axis=1)
    return surface, mean, squares, count


def remove_balls(
    scanlines: np.ndarray,
    labels: np.ndarray,
    rows: np.ndarray,
    rng: np.random.Generator,
    context: int,
) -> tuple[np.ndarray, np.ndarray]:
    """Paint out the ball of the chosen frames with the surfaces beside it.

    The span from the first to the last BALL pixel takes the class of its neighbours; where the
    two neighbours differ (a ball before a goal post), the span is split between them at a
    uniform point. Levels are the neighbours' means (linear across the span when both sides are
    one surface) plus Gaussian noise of the neighbours' own spread. A ball that fills the whole
    frame, or a frame without a ball, is left as it is.

    Parameters
    ----------
    scanlines : numpy.ndarray of float, shape (N, P)
        Grey levels on [0, 1].
    labels : numpy.ndarray of int, shape (N, P)
    rows : numpy.ndarray of bool, shape (N,)
        The frames to paint.
    rng : numpy.random.Generator
        Source of the split points and the noise.
    context : int
        Pixels on each side that give the fill's level and noise.

    Returns
    -------
    scanlines : numpy.ndarray of float32, shape (N, P)
    labels : numpy.ndarray of int8, shape (N, P)
        Copies; the painted frames hold no BALL pixel.
    """
    x = np.array(scanlines, dtype=np.float32)
    y = np.array(labels, dtype=np.int8)
    p = x.shape[1]
    first, last = ball_span(y)
    chosen = np.nonzero(
        np.asarray(rows, dtype=bool) & (first >= 0) & ((first > 0) | (last < p - 1))
    )[0]
    if chosen.size == 0:
        return x, y
    xs, ys = x[chosen], y[chosen]
    left_edge, right_edge = first[chosen] - 1, last[chosen] + 1
    left = _side_statistics(xs, ys, left_edge, -1, context)
    right = _side_statistics(xs, ys, right_edge, +1, context)
    has_left, has_right = left_edge >= 0, right_edge < p
    # A span at the border has one neighbour: it takes that surface on both sides.
    left_class = np.where(has_left, left[0], right[0])
    right_class = np.where(has_right, right[0], left[0])
    left_level = np.where(has_left, left[1], right[1])
    right_level = np.where(has_right, right[1], left[1])
    squares = np.where(has_left, left[2], 0.0) + np.where(has_right, right[2], 0.0)
    count = np.where(has_left, left[3], 0) + np.where(has_right, right[3], 0)
    spread = np.sqrt(squares / np.maximum(count - 1, 1))
    split = rng.uniform(0.0, 1.0, size=chosen.size)
    noise = rng.standard_normal((chosen.size, p))
    pixel = np.arange(p)[None, :]
    # Position across the gap between the two neighbours, 0 at the left one and 1 at the right.
    along = (pixel - left_edge[:, None]) / (right_edge - left_edge)[:, None]
    one_surface = (left_class == right_class)[:, None]
    on_left = one_surface | (along < split[:, None])
    level = np.where(
        one_surface,
        left_level[:, None] + along * (right_level - left_level)[:, None],
        np.where(on_left, left_level[:, None], right_level[:, None]),
    )
    span = (pixel >= first[chosen][:, None]) & (pixel <= last[chosen][:, None])
    fill = level + spread[:, None] * noise
    xs[span] = fill[span]
    ys[span] = np.where(on_left, left_class[:, None], right_class[:, None])[span]
    x[chosen], y[chosen] = np.clip(xs, 0.0, 1.0), ys
    return x, y


def _ball_profiles(
    x: np.ndarray, first: np.ndarray, last: np.ndarray, texture: tuple[float, float]
) -> tuple[np.ndarray, np.ndarray]:
    """Each donor ball's smooth profile (a 3-pixel mean inside the ball) and relative texture."""
    p = x.shape[1]
    pixel = np.arange(p)[None, :]
    inside = (pixel >= first[:, None]) & (pixel <= last[:, None])
    masked = np.where(inside, x, 0.0)
    weight = inside.astype(np.float32)
    total, n = masked.copy(), weight.copy()
    for part, source in ((total, masked), (n, weight)):
        part[:, 1:] += source[:, :-1]
        part[:, :-1] += source[:, 1:]
    profile = np.where(inside, total / np.maximum(n, 1.0), 0.0)
    ratio = np.where(inside, x / np.maximum(profile, 1e-3) - 1.0, 0.0)
    width = last - first + 1
    relative = np.sqrt((ratio**2).sum(axis=1) / np.maximum(width - 1, 1))
    return profile, np.clip(relative, *texture)


def paste_balls(
    scanlines: np.ndarray,
    labels: np.ndarray,
    rows: np.ndarray,
    rng: np.random.Generator,
    spec: SpliceSpec,
) -> tuple[np.ndarray, np.ndarray]:
    """Set a ball cut from another frame of the batch into each chosen frame.

    The donor is a random frame whose ball lies wholly inside the image (any frame with a ball
    when none does). Its ball is resampled to ``width_factor`` times its width (linearly along
    its smooth profile, with a fresh texture of the donor's measured spread), its levels scaled
    by ``brightness`` and by the new width over the old to ``brightness_exponent``, and set
    with its left end uniform over the places that leave at least ``min_visible`` of its pixels
    in view: some pasted balls are cut by the border. The receiving frame's own ball is painted
    out first (:func:`remove_balls`); a frame whose ball fills the whole view is left as it is.

    Parameters
    ----------
    scanlines : numpy.ndarray of float, shape (N, P)
        Grey levels on [0, 1].
    labels : numpy.ndarray of int, shape (N, P)
    rows : numpy.ndarray of bool, shape (N,)
        The frames to receive a ball.
    rng : numpy.random.Generator
    spec : SpliceSpec

    Returns
    -------
    scanlines : numpy.ndarray of float32, shape (N, P)
    labels : numpy.ndarray of int8, shape (N, P)
        Copies; every receiving frame's BALL pixels are exactly those the pasted ball covers.
    """
    x, y = remove_balls(scanlines, labels, rows, rng, spec.context)
    return _set_balls(x, y, scanlines, labels, rows, rng, spec)


def _set_balls(
    x: np.ndarray,
    y: np.ndarray,
    donor_x: np.ndarray,
    donor_y: np.ndarray,
    rows: np.ndarray,
    rng: np.random.Generator,
    spec: SpliceSpec,
) -> tuple[np.ndarray, np.ndarray]:
    """Set balls into frames already painted out (``x``, ``y``, changed in place).

    The balls are cut from ``donor_x``, ``donor_y``: the same frames before painting.
    """
    x0 = np.asarray(donor_x, dtype=np.float32)
    y0 = np.asarray(donor_y, dtype=np.int8)
    p = x0.shape[1]
    first, last = ball_span(y0)
    whole = np.nonzero((first > 0) & (last < p - 1))[0]
    donors = whole if whole.size else np.nonzero(first >= 0)[0]
    fills_view = (first == 0) & (last == p - 1)
    chosen = np.nonzero(np.asarray(rows, dtype=bool) & ~fills_view)[0]
    if chosen.size == 0 or donors.size == 0:
        return x, y
    m = chosen.size
    donor = donors[rng.integers(0, donors.size, size=m)]
    profile, relative = _ball_profiles(x0[donor], first[donor], last[donor], spec.texture)
    donor_width = (last[donor] - first[donor] + 1).astype(np.float64)
    factor = np.exp(rng.uniform(*np.log(spec.width_factor), size=m))
    width = np.clip(donor_width * factor, spec.min_width, 2.0 * p)
    start = rng.uniform(spec.min_visible - width, p - spec.min_visible)
    brightness = rng.uniform(*spec.brightness, size=m) * (width / donor_width) ** (
        spec.brightness_exponent
    )
    grain = rng.standard_normal((m, p))
    # Where in the donor ball each pixel centre of the receiving frame falls (0..1 across it).
    across = (np.arange(p)[None, :] + 0.5 - start[:, None]) / width[:, None]
    covered = (across >= 0.0) & (across < 1.0)
    source = first[donor][:, None] + across * donor_width[:, None] - 0.5
    source = np.clip(source, first[donor][:, None], last[donor][:, None])
    low = np.floor(source).astype(np.intp)
    high = np.minimum(low + 1, last[donor][:, None])
    t = source - low
    smooth = (1.0 - t) * np.take_along_axis(profile, low, 1) + t * np.take_along_axis(
        profile, high, 1
    )
    ball = smooth * brightness[:, None] * (1.0 + relative[:, None] * grain)
    xs, ys = x[chosen], y[chosen]
    xs[covered] = ball[covered]
    ys[covered] = Label.BALL
    x[chosen], y[chosen] = np.clip(xs, 0.0, 1.0), ys
    return x, y


def join_frames(
    scanlines: np.ndarray,
    labels: np.ndarray,
    rows: np.ndarray,
    rng: np.random.Generator,
    context: int,
) -> tuple[np.ndarray, np.ndarray]:
    """Join the left part of each chosen frame to the right part of another frame of the batch.

    The seam falls at a uniform pixel. A ball cut by the seam is painted out
    (:func:`remove_balls`), and so is the partner's ball when the chosen frame keeps one of its
    own, so that a joined frame has at most one ball and never half of one at the seam. A frame
    where such a ball cannot be painted out (it fills the view) is left whole.

    Parameters
    ----------
    scanlines : numpy.ndarray of float, shape (N, P)
        Grey levels on [0, 1].
    labels : numpy.ndarray of int, shape (N, P)
    rows : numpy.ndarray of bool, shape (N,)
        The frames that get a new right part.
    rng : numpy.random.Generator
    context : int
        Passed on to :func:`remove_balls`.

    Returns
    -------
    scanlines : numpy.ndarray of float32, shape (N, P)
    labels : numpy.ndarray of int8, shape (N, P)
        Copies.
    """
    x = np.array(scanlines, dtype=np.float32)
    y = np.array(labels, dtype=np.int8)
    n, p = x.shape
    chosen = np.nonzero(np.asarray(rows, dtype=bool))[0]
    if chosen.size == 0:
        return x, y
    partner = rng.integers(0, n, size=chosen.size)
    seam = rng.integers(1, p, size=chosen.size)
    first_a, last_a = ball_span(y[chosen])
    first_b, last_b = ball_span(y[partner])
    a_reaches_left = (first_a >= 0) & (first_a < seam)
    a_cut = a_reaches_left & (last_a >= seam)
    b_reaches_right = last_b >= seam
    b_dropped = b_reaches_right & ((first_b < seam) | (a_reaches_left & ~a_cut))
    xa, ya = remove_balls(x[chosen], y[chosen], a_cut, rng, context)
    xb, yb = remove_balls(x[partner], y[partner], b_dropped, rng, context)
    # A ball that stayed (it fills the view) would make two balls or half of one at the seam.
    stuck = (a_cut & (ya == Label.BALL).any(axis=1)) | (b_dropped & (yb == Label.BALL).any(axis=1))
    seam = np.where(stuck, p, seam)
    right = np.arange(p)[None, :] >= seam[:, None]
    xa[right], ya[right] = xb[right], yb[right]
    x[chosen], y[chosen] = xa, ya
    return x, y


def longest_run(mask: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Start and length of every frame's longest run of True (the first such run on ties).

    Parameters
    ----------
    mask : numpy.ndarray of bool, shape (N, P)

    Returns
    -------
    start, length : numpy.ndarray of intp, shape (N,)
        Length 0 (start 0) in a frame with no True.
    """
    extent = label_runs_extent(np.asarray(mask, dtype=np.int8), 1, mode="widest")
    found = extent[:, 0] >= 0
    return np.where(found, extent[:, 0], 0), np.where(found, extent[:, 1] - extent[:, 0] + 1, 0)


def wall_views(
    scanlines: np.ndarray,
    labels: np.ndarray,
    rows: np.ndarray,
    rng: np.random.Generator,
    min_run: int,
    slope_kept: float = 0.0,
) -> tuple[np.ndarray, np.ndarray]:
    """Replace the chosen frames by a view of walls alone, made from a wall run of theirs.

    A random stretch (at least ``min_run`` pixels) of the frame's longest WALL run is fitted by a
    line; the new frame is that line over the full width with Gaussian noise of the fit's
    residual spread: stretched to the width, as a camera nearer the wall (or with a narrower
    lens) would see it, or, in a share ``slope_kept`` of the views, extended with its gradient
    per pixel kept, as a camera facing a wall at a slant sees it fall off.
    Frames whose longest wall run is shorter than ``min_run`` are left as they are.

    Parameters
    ----------
    scanlines : numpy.ndarray of float, shape (N, P)
        Grey levels on [0, 1].
    labels : numpy.ndarray of int, shape (N, P)
    rows : numpy.ndarray of bool, shape (N,)
        The frames to replace.
    rng : numpy.random.Generator
    min_run : int
        Shortest wall stretch used (≥ 3).
    slope_kept : float
        Share of the views whose line keeps its gradient per pixel rather than being stretched.

    Returns
    -------
    scanlines : numpy.ndarray of float32, shape (N, P)
    labels : numpy.ndarray of int8, shape (N, P)
        Copies; the replaced frames are all WALL.
    """
    x = np.array(scanlines, dtype=np.float32)
    y = np.array(labels, dtype=np.int8)
    p = x.shape[1]
    start, length = longest_run(y == Label.WALL)
    chosen = np.nonzero(np.asarray(rows, dtype=bool) & (length >= min_run))[0]
    if chosen.size == 0:
        return x, y
    m = chosen.size
    width = rng.integers(min_run, length[chosen] + 1)
    first = start[chosen] + rng.integers(0, length[chosen] - width + 1)
    noise = rng.standard_normal((m, p))
    pixel = np.arange(p)[None, :]
    inside = (pixel >= first[:, None]) & (pixel < (first + width)[:, None])
    centre = first + (width - 1) / 2.0
    offset = np.where(inside, pixel - centre[:, None], 0.0)
    levels = np.where(inside, x[chosen], 0.0)
    # Least squares line through the stretch: level = mean + slope · (pixel − centre).
    mean = levels.sum(axis=1) / width
    slope = (offset * levels).sum(axis=1) / (offset**2).sum(axis=1)
    residual = np.where(inside, levels - mean[:, None] - slope[:, None] * offset, 0.0)
    spread = np.sqrt((residual**2).sum(axis=1) / (width - 2))
    kept = rng.random(m) < slope_kept
    # Where each pixel of the view falls on the stretch's line, in its pixels from its centre.
    stretched = (pixel + 0.5) * (width / p)[:, None] - 0.5 - (width - 1)[:, None] / 2.0
    source = np.where(kept[:, None], pixel - (p - 1) / 2.0, stretched)
    view = mean[:, None] + slope[:, None] * source + spread[:, None] * noise
    x[chosen] = np.clip(view, 0.0, 1.0)
    y[chosen] = Label.WALL
    return x, y


def splice(
    scanlines: np.ndarray, labels: np.ndarray, rng: np.random.Generator, spec: SpliceSpec
) -> tuple[np.ndarray, np.ndarray]:
    """Paint out and paste balls in a batch as ``spec`` asks.

    Frames are drawn independently: a frame is first joined to another with probability
    ``spec.join``; it then becomes a view of walls alone with probability ``spec.wall_view``;
    otherwise a frame with a ball is painted out with probability ``spec.remove`` and any frame
    receives a pasted ball with probability ``spec.paste`` (which wins over painting out).
    Nothing is drawn when ``spec`` splices nothing.

    Parameters
    ----------
    scanlines : numpy.ndarray of float, shape (N, P)
        Grey levels on [0, 1].
    labels : numpy.ndarray of int, shape (N, P)
    rng : numpy.random.Generator
    spec : SpliceSpec

    Returns
    -------
    scanlines : numpy.ndarray of float32, shape (N, P)
    labels : numpy.ndarray of int8, shape (N, P)
    """
    x = np.asarray(scanlines, dtype=np.float32)
    y = np.asarray(labels, dtype=np.int8)
    if not spec.active:
        return x.copy(), y.copy()
    n = x.shape[0]
    joined = rng.random(n) < spec.join
    walls = rng.random(n) < spec.wall_view
    removed = rng.random(n) < spec.remove
    pasted = rng.random(n) < spec.paste
    x, y = join_frames(x, y, joined, rng, spec.context)
    # One painting-out for the frames that lose their ball and those that receive another.
    painted = remove_balls(x, y, (removed | pasted) & ~walls, rng, spec.context)
    x, y = _set_balls(*painted, x, y, pasted & ~walls, rng, spec)
    return wall_views(x, y, walls, rng, spec.min_wall_run, spec.wall_slope_kept)
