"""Edges and regions of a scanline: the paper's section IV.1, Figures 5 and 6 (first half).

A high-pass mask ``[-1 -1 1 1]`` over the window of pixels ``i-1 .. i+2`` gives the rising-edge
response at ``i`` and the mask ``[1 1 -1 -1]`` the falling-edge response (the pseudo-code of
Figure 6 writes the falling mask ``mask1`` equal to ``mask``; the text says ``[1 1 -1 -1]``, which
is what is used here). A peak of a response at ``i`` that reaches ``edge_threshold`` is an edge
between pixel ``i`` and pixel ``i + 1``. The accepted edges, rising or falling, cut the image into
*regions*; each region has a mean, a standard deviation, a width and a centre.

On another line camera the masks keep the K213's angle: each half spans
:data:`MASK_HALF_ANGLE` (two K213 pixels) at the camera's pitch, :func:`mask_half_width` pixels
(3 on the 128- and 102-pixel presets), and the response is scaled by ``2 / half`` so that a step
of height h still peaks at 2h and the thresholds keep their meaning. On the K213 it is the
paper's ``[-1 -1 1 1]``, to the bit.

Regions are kept flat (all the regions of all frames in one array, frame by frame), so that the
classifiers of :mod:`linescan.perception.threshold` and :mod:`linescan.perception.fuzzy` work on
them without a loop over frames. The edges and regions themselves are one loop kernel each,
compiled by numba where it is installed (:mod:`linescan.jit`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from linescan.cameras import K213, LineCameraSpec, as_camera
from linescan.errors import InputError
from linescan.jit import BACKENDS, HAVE_NUMBA, jit, kernel, resolve_backend
from linescan.perception.base import Recogniser, check_number
from linescan.representations.percept import Percept
from linescan.validation import as_scanlines

__all__ = [
    "BACKENDS",
    "DEFAULT_EDGE_THRESHOLD",
    "EDGE_THRESHOLD_MEANING",
    "FALLING_MASK",
    "HAVE_NUMBA",
    "MASK_HALF_ANGLE",
    "MASK_OFFSETS",
    "MAX_EDGE_THRESHOLD",
    "RISING_MASK",
    "EdgeResponses",
    "RegionRecogniser",
    "Regions",
    "edge_responses",
    "find_regions",
    "mask_half_width",
    "paint_regions",
    "per_frame",
    "resolve_backend",
]

#: The rising-edge mask of section IV.1, applied over pixels ``i + MASK_OFFSETS``.
RISING_MASK = np.array([-1.0, -1.0, 1.0, 1.0])
#: The falling-edge mask of section IV.1 (the text's ``[1 1 -1 -1]``, not Figure 6's typo).
FALLING_MASK = -RISING_MASK
#: Offsets ``j`` of the mask window in Figure 6: ``filter(i) += data(i + j) * mask(j)``.
MASK_OFFSETS = (-1, 0, 1, 2)
#: Least peak height of a filter response (pixels on [0, 1]) accepted as an edge. A step of
#: height h between two flat regions peaks at 2h, so this keeps steps of more than 0.1 (about
#: 25 grey levels) and drops most peaks of read noise (response sd about 0.04) and ball texture
#: (response sd about 0.1); docs/paper.md gives the statistics it was chosen on.
DEFAULT_EDGE_THRESHOLD = 0.2
#: Largest edge threshold accepted. A response peaks at twice a step's height and a step is at
#: most the whole grey range, so a threshold of 1 keeps only steps of more than half the range;
#: above it the ball and most goals are no longer cut out of the walls, and every frame becomes
#: one region (which fuzzy-v2 labels ball).
MAX_EDGE_THRESHOLD = 1.0
#: What :data:`MAX_EDGE_THRESHOLD` means, for the message that refuses a larger threshold.
EDGE_THRESHOLD_MEANING = "a filter response peaks at twice a step's height, a step at most 1"


#: The angle each half of the masks spans: two K213 pixels (the paper's ``[-1 -1 1 1]``).
MASK_HALF_ANGLE = 2 * K213.mean_pitch


def mask_half_width(camera: LineCameraSpec) -> int:
    """Pixels each half of the masks spans on ``camera``: :data:`MASK_HALF_ANGLE` at its mean
    pitch, rounded (2 on the K213, 3 on the TSL1401-like and the TSL3301-like cameras)."""
    return max(1, round(MASK_HALF_ANGLE / camera.mean_pitch))


def _check_threshold(edge_threshold: float, owner: str = "edges") -> float:
    """The edge threshold on [0, :data:`MAX_EDGE_THRESHOLD`] (the one check of every caller)."""
    return check_number(
        owner,
        "edge_threshold",
        edge_threshold,
        minimum=0.0,
        maximum=MAX_EDGE_THRESHOLD,
        meaning=EDGE_THRESHOLD_MEANING,
    )


# -- the kernels ------------------------------------------------------------------------------
# One implementation of each step, compiled by numba where it is installed (see linescan.jit);
# tests/oracles.py holds vectorised numpy versions that the tests compare them with.
@jit
def _rising_row(row, out, half):  # pragma: no cover - compiled
    """The rising mask over one row, ``half`` pixels a side of each edge, scaled to the K213's
    two; out-of-image pixels repeat the border pixel. ``half = 2`` is ``[-1 -1 1 1]`` exactly."""
    last = row.shape[0] - 1
    scale = 2.0 / half
    for i in range(last + 1):
        right = 0.0
        left = 0.0
        for j in range(half):
            right += row[min(i + 1 + j, last)]
            left += row[max(i - j, 0)]
        out[i] = (right - left) * scale


@jit(inline=True)
def _edge_kind(r, i, threshold):  # pragma: no cover - compiled
    """The peak rule at pixel ``i < width - 1`` of a rising response ``r``: +1 rising, -1 falling.

    A peak reaches ``threshold``, is positive (a flat response is no edge), is strictly above
    its left neighbour and not below its right one (the first pixel of a plateau is the peak);
    a neighbour beyond the left border never outranks it. 0 where there is no edge.
    """
    here = r[i]
    after = r[i + 1]
    before = r[i - 1] if i > 0 else -np.inf
    before_falling = -r[i - 1] if i > 0 else -np.inf
    if here >= threshold and here > 0.0 and here > before and here >= after:
        return 1
    if -here >= threshold and -here > 0.0 and -here > before_falling and -here >= -after:
        return -1
    return 0


@jit
def _edges_kernel(x, threshold, half):  # pragma: no cover - compiled
    n, width = x.shape
    rising = np.empty((n, width))
    rising_edges = np.zeros((n, width), dtype=np.bool_)
    falling_edges = np.zeros((n, width), dtype=np.bool_)
    for f in range(n):
        r = rising[f]
        _rising_row(x[f], r, half)
        for i in range(width - 1):  # an edge after the last pixel would bound nothing
            kind = _edge_kind(r, i, threshold)
            if kind == 1:
                rising_edges[f, i] = True
            elif kind == -1:
                falling_edges[f, i] = True
    return rising, rising_edges, falling_edges


@jit
def _regions_kernel(x, threshold, half):  # pragma: no cover - compiled
    # Pass 1: the edges of each frame (where a region ends) and the region counts, so that
    # pass 2 can write the flat region arrays in place.
    n, width = x.shape
    ends = np.zeros((n, width), dtype=np.bool_)
    n_rising = np.zeros(n, dtype=np.int64)
    n_falling = np.zeros(n, dtype=np.int64)
    frame_start = np.zeros(n + 1, dtype=np.int64)
    r = np.empty(width)
    for f in range(n):
        _rising_row(x[f], r, half)
        row_ends = ends[f]
        rising_count = 0
        falling_count = 0
        for i in range(width - 1):
            kind = _edge_kind(r, i, threshold)
            if kind == 1:
                row_ends[i] = True
                rising_count += 1
            elif kind == -1:
                row_ends[i] = True
                falling_count += 1
        row_ends[width - 1] = True
        n_rising[f] = rising_count
        n_falling[f] = falling_count
        frame_start[f + 1] = frame_start[f] + 1 + rising_count + falling_count
    n_regions = frame_start[n]
    frame = np.empty(n_regions, dtype=np.int64)
    first = np.empty(n_regions, dtype=np.int64)
    last = np.empty(n_regions, dtype=np.int64)
    mean = np.empty(n_regions)
    std = np.empty(n_regions)
    for f in range(n):
        row = x[f]
        row_ends = ends[f]
        region = frame_start[f]
        start = 0
        total = 0.0
        for i in range(width):
            total += row[i]
            if row_ends[i]:
                count = i + 1 - start
                m = total / count
                squares = 0.0
                for j in range(start, i + 1):
                    d = row[j] - m
                    squares += d * d
                frame[region] = f
                first[region] = start
                last[region] = i
                mean[region] = m
                std[region] = np.sqrt(squares / count)
                region += 1
                start = i + 1
                total = 0.0
    return frame_start, frame, first, last, mean, std, n_rising, n_falling


# -- public API ------------------------------------------------------------------------------
@dataclass(frozen=True, eq=False)
class EdgeResponses:
    """The two filter responses of a batch and the edges accepted on them (Figure 5).

    Attributes
    ----------
    rising : numpy.ndarray of float, shape (N, n_pixels)
        Response of the rising mask at each pixel ``i`` (window ``i-1 .. i+2`` on the K213,
        ``i-half+1 .. i+half`` for :func:`mask_half_width` ``half``).
    falling : numpy.ndarray of float, shape (N, n_pixels)
        Response of the falling mask (``-rising``).
    rising_edges, falling_edges : numpy.ndarray of bool, shape (N, n_pixels)
        True at ``i`` where an accepted edge lies between pixels ``i`` and ``i + 1``.
    """

    rising: np.ndarray
    falling: np.ndarray
    rising_edges: np.ndarray
    falling_edges: np.ndarray


def edge_responses(
    scanlines: object,
    edge_threshold: float = DEFAULT_EDGE_THRESHOLD,
    backend: str = "auto",
    camera: object = None,
) -> EdgeResponses:
    """Filter responses and accepted edges of a batch of frames (what Figure 5 plots).

    Parameters
    ----------
    scanlines : array_like, shape (n_pixels,) or (N, n_pixels)
        Integer grey levels 0..max_level or floats on [0, 1].
    edge_threshold : float
        Least peak height accepted as an edge; 0 accepts every peak (Figure 5 "before
        thresholding").
    backend : {"auto", "numba", "python"}
        Whether the kernel runs compiled or interpreted (:data:`~linescan.jit.BACKENDS`).
    camera : LineCameraSpec or str, optional
        The camera of the frames (default the K213).

    Returns
    -------
    EdgeResponses
    """
    camera = as_camera(camera)
    x = np.ascontiguousarray(as_scanlines(scanlines, camera=camera))
    edges = kernel(_edges_kernel, backend)
    threshold = _check_threshold(edge_threshold)
    rising, rising_edges, falling_edges = edges(x, threshold, mask_half_width(camera))
    return EdgeResponses(rising, -rising, rising_edges, falling_edges)


@dataclass(frozen=True, eq=False)
class Regions:
    """The regions of a batch of N frames, flat over the batch (R regions in all).

    The regions of frame ``n`` are ``frame_start[n]:frame_start[n + 1]``, left to right; every
    frame has at least one.

    Attributes
    ----------
    frame_start : numpy.ndarray of int64, shape (N + 1,)
        Offset of each frame's first region; ``frame_start[-1] == R``.
    frame : numpy.ndarray of int64, shape (R,)
        Frame of each region.
    first, last : numpy.ndarray of int64, shape (R,)
        First and last pixel of each region.
    mean, std : numpy.ndarray of float, shape (R,)
        Mean and (population) standard deviation of the region's pixels, on [0, 1].
    n_rising, n_falling : numpy.ndarray of int64, shape (N,)
        Accepted rising and falling edges of each frame.
    camera : LineCameraSpec
        The camera of the frames (``n_pixels`` wide); features in physical terms read it.
    """

    frame_start: np.ndarray
    frame: np.ndarray
    first: np.ndarray
    last: np.ndarray
    mean: np.ndarray
    std: np.ndarray
    n_rising: np.ndarray
    n_falling: np.ndarray
    camera: LineCameraSpec = K213

    @property
    def pixel_region(self) -> np.ndarray:
        """Index (into the flat arrays) of the region each pixel belongs to, shape (N, n_pixels)."""
        return self.paint(np.arange(self.first.shape[0]))

    def paint(self, values: np.ndarray) -> np.ndarray:
        """Spread one value per region over the region's pixels: shape (R,) to (N, n_pixels)."""
        # Regions tile each frame left to right, so repeating by width fills the rows in order.
        return np.repeat(np.asarray(values), self.width).reshape(-1, self.camera.n_pixels)

    @property
    def width(self) -> np.ndarray:
        """Pixels in each region, shape (R,)."""
        return self.last - self.first + 1

    @property
    def centre(self) -> np.ndarray:
        """Centre pixel ``(first + last) / 2`` of each region, shape (R,)."""
        return (self.first + self.last) / 2.0

    @property
    def n_segments(self) -> np.ndarray:
        """Regions (segments between edges) in each frame, shape (N,)."""
        return np.diff(self.frame_start)

    @property
    def n_regions(self) -> np.ndarray:
        """The paper's "number of regions" of each frame, shape (N,).

        The greater of the rising and falling edge counts, with the image's left border counted
        as a rising edge and its right border as a falling one (as an object starts at a rising
        edge and ends at a falling one): ``1 + max(n_rising, n_falling)``. A flat frame has one
        region; a ball in front of a wall, or a goal between two walls, two.
        """
        return 1 + np.maximum(self.n_rising, self.n_falling)


def find_regions(
    scanlines: np.ndarray,
    edge_threshold: float = DEFAULT_EDGE_THRESHOLD,
    backend: str = "auto",
    camera: LineCameraSpec = K213,
) -> Regions:
    """Edges, then the regions between them and their statistics.

    The masks span the K213's angle on any camera (:func:`mask_half_width`), scaled so that a
    step of height h peaks at 2h; the thresholds are fractions of the grey range.

    Parameters
    ----------
    scanlines : numpy.ndarray of float, shape (N, camera.n_pixels)
        Validated pixels on [0, 1] (see :func:`linescan.validation.as_scanlines`).
    edge_threshold : float
        Least peak height of a filter response accepted as an edge.
    backend : {"auto", "numba", "python"}
        Whether the kernel runs compiled or interpreted (:data:`~linescan.jit.BACKENDS`).
    camera : LineCameraSpec
        The camera of the frames (default the K213).

    Returns
    -------
    Regions
    """
    x = np.asarray(scanlines, dtype=np.float64)
    n = camera.n_pixels
    if x.ndim != 2 or x.shape[1] != n:
        raise InputError(
            f"scanlines must have shape (N, {n}) for camera {camera.describe()}; got {x.shape}"
        )
    regions = kernel(_regions_kernel, backend)
    threshold = _check_threshold(edge_threshold)
    found = regions(np.ascontiguousarray(x), threshold, mask_half_width(camera))
    return Regions(*found, camera=camera)


def paint_regions(regions: Regions, region_labels: np.ndarray) -> np.ndarray:
    """Per-pixel labels from one label per region.

    Parameters
    ----------
    regions : Regions
        The regions of N frames.
    region_labels : numpy.ndarray of int, shape (R,)
        Label code of each region.

    Returns
    -------
    numpy.ndarray of int8, shape (N, n_pixels)
    """
    return regions.paint(np.asarray(region_labels, dtype=np.int8))


def per_frame(ufunc: np.ufunc, values: np.ndarray, regions: Regions) -> np.ndarray:
    """Reduce a per-region array over each frame's regions with ``ufunc`` (e.g. ``np.add``).

    Parameters
    ----------
    ufunc : numpy.ufunc
        A binary ufunc with ``reduceat`` (``np.add``, ``np.maximum``, ...).
    values : numpy.ndarray, shape (R,)
        One value per region.
    regions : Regions
        The regions; every frame has at least one, so no reduction is empty.

    Returns
    -------
    numpy.ndarray, shape (N,)
    """
    return ufunc.reduceat(values, regions.frame_start[:-1])


class RegionRecogniser(Recogniser):
    """A recogniser that labels the regions between edges, then paints them onto the pixels.

    Subclasses implement :meth:`label_regions`, which gives one label code per region.

    Parameters
    ----------
    edge_threshold : float
        Least peak height of a filter response accepted as an edge.
    backend : {"auto", "numba", "python"}
        Whether the kernels run compiled or interpreted (:data:`~linescan.jit.BACKENDS`).
    """

    def __init__(
        self, edge_threshold: float = DEFAULT_EDGE_THRESHOLD, backend: str = "auto"
    ) -> None:
        self.edge_threshold = edge_threshold
        self.backend = backend

    def check_params(self) -> None:
        """Check the edge threshold and the backend (subclasses add their own)."""
        _check_threshold(self.edge_threshold, self.name)
        resolve_backend(self.backend)

    def regions(self, scanlines: object, camera: object = None) -> Regions:
        """The regions that :meth:`predict` labels, for validated or raw scanlines of
        ``camera`` (default :attr:`camera`)."""
        camera = self.camera if camera is None else as_camera(camera)
        x = as_scanlines(scanlines, camera=camera)
        return find_regions(x, self.edge_threshold, self.backend, camera)

    def label_regions(self, regions: Regions) -> np.ndarray:
        """One label code per region, shape (R,) (implemented by subclasses)."""
        raise NotImplementedError

    def _predict(self, scanlines: np.ndarray, camera: LineCameraSpec) -> Percept:
        regions = find_regions(scanlines, self.edge_threshold, self.backend, camera)
        return Percept.from_labels(
            paint_regions(regions, self.label_regions(regions)), camera=camera
        )
